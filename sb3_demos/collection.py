"""Collect demonstrations from an expert, and the recipes that cache them as files.

Noise: Gaussian with std ``noise_std`` is added to the expert's action *in normalised units*
(the action box mapped to [-1, 1], as SB3 scales actions), the result is clipped to [-1, 1] and
mapped back; the executed noisy action is what is stored. Episodes are seeded once (the first
reset gets ``seed``, later resets continue the env's generator) and the noise has its own
generator from ``seed``, so the same arguments give identical files.
"""

from __future__ import annotations

import platform
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from filelock import FileLock
from gymnasium import spaces
from tqdm.auto import tqdm

from sb3_demos.demos import DemoDataset, bare_env_id, concatenate_observations, describe_space, scale_actions, unscale_actions
from sb3_demos.experts import load_expert
from sb3_demos.zoo import import_env_packages


def _versions() -> dict[str, str]:
    import stable_baselines3

    import sb3_demos

    return {
        "sb3_demos": sb3_demos.__version__,
        "gymnasium": gym.__version__,
        "numpy": np.__version__,
        "stable_baselines3": stable_baselines3.__version__,
        "python": platform.python_version(),
    }


def collect_demos(
    env_id: str,
    expert: Any = "ik",
    n_episodes: int = 50,
    noise_std: float = 0.0,
    seed: int = 0,
    env_kwargs: dict[str, Any] | None = None,
    progress_bar: bool = True,
    verbose: int = 1,
) -> DemoDataset:
    """Run ``expert`` (see :func:`sb3_demos.experts.load_expert`) for ``n_episodes`` and record them.

    :param env_id: a registered Gymnasium id with a Box action space (``module:EnvId`` imports
        ``module`` first); the file records the id without the module prefix
    :param expert: expert specification or object with ``predict``
    :param n_episodes: number of episodes
    :param noise_std: std of the Gaussian action noise, in normalised action units
    :param seed: seeds the first reset and the noise
    :param env_kwargs: keyword arguments for ``gym.make``
    :param progress_bar: show a progress bar over episodes
    :param verbose: 1 prints a summary when done
    :return: the demonstrations, with their metadata
    """
    if not isinstance(n_episodes, int) or isinstance(n_episodes, bool) or n_episodes < 1:
        raise ValueError(f"`n_episodes` must be an integer >= 1, got {n_episodes!r}")
    if not isinstance(noise_std, (int, float)) or not np.isfinite(noise_std) or noise_std < 0:
        raise ValueError(f"`noise_std` must be a finite number >= 0, got {noise_std!r}")
    import_env_packages((), env_id)
    env_kwargs = dict(env_kwargs or {})
    env = gym.make(env_id, **env_kwargs)
    action_space = env.action_space
    if not isinstance(action_space, spaces.Box) or not (
        np.isfinite(action_space.low).all() and np.isfinite(action_space.high).all()
    ):
        raise ValueError(f"demonstrations need a bounded Box action space, {env_id} has {action_space}")
    predictor = load_expert(expert, env)
    rng = np.random.default_rng(seed)
    low, high = action_space.low.astype(np.float64), action_space.high.astype(np.float64)

    observations, next_observations, actions = [], [], []
    rewards, terminated, truncated, episode_ids = [], [], [], []
    successes, penalty_episodes = [], []
    has_zones = False  # the summary mentions penalty zones only for envs that report them
    obs, _ = env.reset(seed=seed)
    for episode in tqdm(range(n_episodes), desc=f"collecting {env_id}", disable=not progress_bar, unit="episode"):
        done, touched, info = False, False, dict[str, Any]()
        while not done:
            action, _ = predictor.predict(obs, deterministic=True)
            scaled = scale_actions(action, low, high)
            if noise_std > 0:
                scaled = scaled + rng.normal(0.0, noise_std, size=scaled.shape)
            executed = unscale_actions(np.clip(scaled, -1.0, 1.0), low, high).astype(action_space.dtype)
            next_obs, reward, term, trunc, info = env.step(executed)
            observations.append(obs)
            next_observations.append(next_obs)
            actions.append(executed)
            rewards.append(reward)
            terminated.append(term)
            truncated.append(trunc and not term)
            episode_ids.append(episode)
            has_zones |= "in_penalty_zone" in info
            touched |= bool(info.get("in_penalty_zone", False))
            done = term or trunc
            obs = next_obs
        successes.append(bool(info.get("is_success", False)))
        penalty_episodes.append(touched)
        obs, _ = env.reset()
    env.close()

    returns = np.bincount(episode_ids, weights=np.asarray(rewards, dtype=np.float64))
    summary = {
        "episodes": n_episodes,
        "transitions": len(actions),
        "success_rate": float(np.mean(successes)),
        "mean_return": float(np.mean(returns)),
        "std_return": float(np.std(returns)),
    }
    if has_zones:
        summary["penalty_episodes"] = int(np.sum(penalty_episodes))
    dataset = DemoDataset(
        observations=concatenate_observations(observations),
        actions=np.asarray(actions, dtype=action_space.dtype),
        rewards=np.asarray(rewards, dtype=np.float32),
        next_observations=concatenate_observations(next_observations),
        terminated=np.asarray(terminated, dtype=bool),
        truncated=np.asarray(truncated, dtype=bool),
        episode_ids=np.asarray(episode_ids, dtype=np.int64),
        metadata={
            "env_id": env.spec.id if env.spec is not None else bare_env_id(env_id),
            "env_kwargs": env_kwargs,
            "expert": str(expert),
            "noise_std": float(noise_std),
            "seed": seed,
            "n_episodes": n_episodes,
            "observation_space": describe_space(env.observation_space),
            "action_space": {**describe_space(action_space), "low": low.tolist(), "high": high.tolist()},
            "versions": _versions(),
            "summary": summary,
        },
    )
    if verbose:
        print(
            f"{env_id}: {summary['episodes']} episodes, {summary['transitions']} transitions, "
            f"success rate {summary['success_rate']:.1%}, mean return {summary['mean_return']:.1f} "
            f"+/- {summary['std_return']:.1f}"
            + (f", {summary['penalty_episodes']} episodes entering a penalty zone" if has_zones else "")
        )
    return dataset


@dataclass
class DemoRecipe:
    """How to make a demonstration file when it is missing (the cache key is the whole recipe).

    :param path: where the file is (or will be) stored, relative to the working directory
    :param env_id: env the demonstrations come from
    :param expert: expert specification (see :func:`sb3_demos.experts.load_expert`)
    :param n_episodes: number of episodes
    :param noise_std: action noise std, normalised units
    :param seed: collection seed
    :param env_kwargs: keyword arguments for ``gym.make``
    """

    path: str
    env_id: str
    expert: str = "ik"
    n_episodes: int = 1000
    noise_std: float = 0.1
    seed: int = 0
    env_kwargs: dict[str, Any] = field(default_factory=dict)

    @classmethod
    def from_spec(cls, spec: dict[str, Any]) -> DemoRecipe:
        """A recipe from a YAML mapping; unknown or missing keys raise ``ValueError``.

        :param spec: the mapping (``path`` and ``env_id`` required)
        :return: the recipe
        """
        known = set(cls.__dataclass_fields__)
        unknown = set(spec) - known
        if unknown:
            raise ValueError(f"unknown demonstration recipe keys {sorted(unknown)}; known: {sorted(known)}")
        missing = {"path", "env_id"} - set(spec)
        if missing:
            raise ValueError(f"a demonstration recipe needs {sorted(missing)}")
        return cls(**spec)

    def check(self, dataset: DemoDataset) -> None:
        """Raise ``ValueError`` if a cached file was made from another recipe."""
        dataset.check_env_id(self.env_id)
        recorded = dataset.metadata
        for key in ("expert", "n_episodes", "noise_std", "seed", "env_kwargs"):
            if recorded.get(key) != getattr(self, key):
                raise ValueError(
                    f"{self.path} was collected with {key}={recorded.get(key)!r}, the recipe asks for "
                    f"{key}={getattr(self, key)!r}; delete the file to collect it again"
                )

    def load_or_collect(self, progress_bar: bool = True) -> DemoDataset:
        """The cached file, checked against the recipe, or a new collection saved there.

        A file lock (``<path>.lock``) makes processes that need the same recipe at once wait for
        the first one's collection instead of collecting it twice; the file itself is written
        atomically (:meth:`DemoDataset.save`).

        :param progress_bar: show a progress bar while collecting
        :return: the dataset
        """
        path = Path(self.path)
        path.parent.mkdir(parents=True, exist_ok=True)
        with FileLock(f"{path}.lock"):
            if path.exists():
                dataset = DemoDataset.load(path)
                self.check(dataset)
                return dataset
            settings = {k: v for k, v in asdict(self).items() if k != "path"}
            dataset = collect_demos(progress_bar=progress_bar, **settings)
            dataset.save(path)
        print(f"saved demonstrations to {path}")
        return dataset


def load_demos(spec: str | Path | dict[str, Any] | DemoDataset) -> DemoDataset:
    """A dataset from a path, a recipe mapping (collected and cached if missing), or a dataset.

    :param spec: a ``.npz`` path, a :class:`DemoRecipe` mapping or a :class:`~sb3_demos.demos.DemoDataset`
    :return: the dataset
    """
    if isinstance(spec, DemoDataset):
        return spec
    if isinstance(spec, (str, Path)):
        return DemoDataset.load(spec)
    if isinstance(spec, dict):
        return DemoRecipe.from_spec(spec).load_or_collect()
    raise TypeError(f"demonstrations must be a path, a recipe dict or a DemoDataset, got {type(spec).__name__}")
