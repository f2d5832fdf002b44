"""Demonstration datasets: the ``.npz`` file format and its validation.

File format (``numpy.savez_compressed``, loaded with ``allow_pickle=False``):

=====================  =====================================================================
key                    content
=====================  =====================================================================
``observations``       ``(N, *obs_shape)`` raw observations (Dict observations: one key
                       ``observations/<name>`` per sub-space, likewise for next observations)
``actions``            ``(N, *action_shape)`` executed actions in env units (noise included)
``rewards``            ``(N,)`` float32
``next_observations``  ``(N, *obs_shape)`` the true next observation, also at episode ends
``terminated``         ``(N,)`` bool, the MDP ended
``truncated``          ``(N,)`` bool, time limit (values bootstrap across it)
``episode_ids``        ``(N,)`` int64, 0-based, non-decreasing
``metadata``           0-d unicode string: JSON with ``format_version``, ``env_id``,
                       ``env_kwargs``, ``expert``, ``noise_std``, ``seed``, ``n_episodes``,
                       ``observation_space``, ``action_space``, ``versions``, ``summary``
=====================  =====================================================================
"""

from __future__ import annotations

import json
import os
import tempfile
import zipfile
import zlib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

import numpy as np
from gymnasium import spaces

from sb3_demos.data.demo_spaces import check_actions_fit

FORMAT_VERSION = 1
Observations = np.ndarray | dict[str, np.ndarray]


def _umask() -> int:
    """The process's umask (read by setting it and putting it back)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def bare_env_id(env_id: str) -> str:
    """An env id without its ``module:`` prefix (``gym.make("module:EnvId")`` imports ``module``).

    :param env_id: an env id, possibly ``module:EnvId``
    :return: ``EnvId``
    """
    return env_id.rsplit(":", 1)[-1]


def scale_actions(actions: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """Actions in env units mapped to [-1, 1], as SB3's ``policy.scale_action`` maps them.

    :param actions: actions in env units
    :param low: the action space's lower bounds
    :param high: the action space's upper bounds
    :return: float64 actions in [-1, 1]
    """
    return 2.0 * (np.asarray(actions, dtype=np.float64) - low) / (high - low) - 1.0


def unscale_actions(scaled: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """The inverse of :func:`scale_actions`.

    :param scaled: actions in [-1, 1]
    :param low: the action space's lower bounds
    :param high: the action space's upper bounds
    :return: float64 actions in env units
    """
    return low + (np.asarray(scaled, dtype=np.float64) + 1.0) * 0.5 * (high - low)


def _obs_keys(observations: Observations, prefix: str) -> dict[str, np.ndarray]:
    if isinstance(observations, dict):
        return {f"{prefix}/{key}": value for key, value in observations.items()}
    return {prefix: observations}


def _length(observations: Observations) -> int:
    if isinstance(observations, dict):
        return len(next(iter(observations.values())))
    return len(observations)


@dataclass
class DemoDataset:
    """Transitions of demonstration episodes, in env units, with their metadata.

    :param observations: raw observations, an array or a dict of arrays (Dict spaces)
    :param actions: executed actions in env units
    :param rewards: rewards
    :param next_observations: true next observations (also at episode ends)
    :param terminated: episode ended by the MDP
    :param truncated: episode ended by the time limit
    :param episode_ids: episode index of each transition
    :param metadata: JSON-serialisable description (env id, expert, noise, seed, spaces, ...)
    """

    observations: Observations
    actions: np.ndarray
    rewards: np.ndarray
    next_observations: Observations
    terminated: np.ndarray
    truncated: np.ndarray
    episode_ids: np.ndarray
    metadata: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.validate()

    def __len__(self) -> int:
        return len(self.actions)

    @property
    def n_episodes(self) -> int:
        return int(self.episode_ids[-1]) + 1 if len(self) else 0

    @classmethod
    def from_steps(cls, steps: Mapping[str, list[Any]], action_dtype: Any, metadata: dict[str, Any]) -> DemoDataset:
        """A dataset from per-step lists (one entry per transition, keyed by this class's field names).

        :param steps: ``observations``, ``actions``, ``rewards``, ``next_observations``, ``terminated``,
            ``truncated`` and ``episode_ids``, each a list with one entry per step (observations: arrays
            or dicts of arrays)
        :param action_dtype: the action space's dtype
        :param metadata: the metadata
        :return: the dataset (rewards float32, ends bool, episode ids int64)
        """
        return cls(
            observations=concatenate_observations(steps["observations"]),
            actions=np.asarray(steps["actions"], dtype=action_dtype),
            rewards=np.asarray(steps["rewards"], dtype=np.float32),
            next_observations=concatenate_observations(steps["next_observations"]),
            terminated=np.asarray(steps["terminated"], dtype=bool),
            truncated=np.asarray(steps["truncated"], dtype=bool),
            episode_ids=np.asarray(steps["episode_ids"], dtype=np.int64),
            metadata=metadata,
        )

    # -- validation --------------------------------------------------------------------------
    def validate(self) -> None:
        """Check dtypes, lengths, finiteness and episode structure; raise ``ValueError`` if off."""
        n = len(self.actions)
        if n == 0:
            raise ValueError("demonstrations are empty")
        arrays: dict[str, np.ndarray] = {
            "actions": self.actions,
            "rewards": self.rewards,
            "terminated": self.terminated,
            "truncated": self.truncated,
            "episode_ids": self.episode_ids,
            **_obs_keys(self.observations, "observations"),
            **_obs_keys(self.next_observations, "next_observations"),
        }
        for name, array in arrays.items():
            if not isinstance(array, np.ndarray):
                raise TypeError(f"demonstration `{name}` must be a numpy array, got {type(array).__name__}")
            if len(array) != n:
                raise ValueError(f"demonstration `{name}` has {len(array)} rows, `actions` has {n}")
            if array.dtype.kind in "fc" and not np.isfinite(array).all():
                raise ValueError(f"demonstration `{name}` contains NaN or infinite values")
        for name in ("terminated", "truncated"):
            if arrays[name].dtype != np.bool_ or arrays[name].shape != (n,):
                raise ValueError(f"demonstration `{name}` must be a bool array of shape ({n},)")
        if self.rewards.shape != (n,) or self.rewards.dtype.kind != "f":
            raise ValueError(f"demonstration `rewards` must be a float array of shape ({n},), got {self.rewards.shape}")
        if self.episode_ids.shape != (n,) or self.episode_ids.dtype.kind not in "iu":
            raise ValueError(f"demonstration `episode_ids` must be an integer array of shape ({n},)")
        increments = np.diff(self.episode_ids)
        if self.episode_ids[0] != 0 or ((increments != 0) & (increments != 1)).any():
            raise ValueError("demonstration `episode_ids` must start at 0 and increase by 0 or 1")
        ends = np.flatnonzero(increments)  # last transition of every episode but the final one
        episode_end = self.terminated | self.truncated
        if not episode_end[ends].all() or not episode_end[-1]:
            raise ValueError("every demonstration episode must end with a terminated or truncated transition")

    def check_spaces(self, observation_space: spaces.Space, action_space: spaces.Space) -> None:
        """Raise ``ValueError`` naming the difference if the data does not fit these spaces."""
        if isinstance(observation_space, spaces.Dict) != isinstance(self.observations, dict):
            raise ValueError(
                f"demonstrations have {'Dict' if isinstance(self.observations, dict) else 'Box'} observations, "
                f"the env has {type(observation_space).__name__} observations"
            )
        if isinstance(observation_space, spaces.Dict):
            parts = cast(dict[str, np.ndarray], self.observations)  # Dict on both sides: checked just above
            if set(observation_space.spaces) != set(parts):
                raise ValueError(
                    f"demonstration observation keys {sorted(parts)} differ from the env's {sorted(observation_space.spaces)}"
                )
            for key, sub in observation_space.spaces.items():
                if parts[key].shape[1:] != sub.shape:
                    raise ValueError(
                        f"demonstration observations[{key!r}] have shape {parts[key].shape[1:]}, the env's {sub.shape}"
                    )
        else:
            array = cast(np.ndarray, self.observations)
            if array.shape[1:] != observation_space.shape:
                raise ValueError(
                    f"demonstration observations have shape {array.shape[1:]}, the env's {observation_space.shape}"
                )
        check_actions_fit(self.actions, action_space)

    def check_env_id(self, env_id: str, source: Any = None) -> None:
        """Raise ``ValueError`` if the file was collected on another env id.

        Ids are compared without a ``module:`` prefix (``gymnasium_robotics:FetchReach-v4`` is
        ``FetchReach-v4``).

        :param env_id: the id of the env the demonstrations are used on
        :param source: where the demonstrations come from (a path or ``minari:<id>``), named in the message
        """
        recorded = self.metadata.get("env_id")
        if recorded is not None and bare_env_id(recorded) != bare_env_id(env_id):
            where = f"{source}: " if isinstance(source, (str, os.PathLike)) else ""
            raise ValueError(f"{where}these demonstrations were collected on {recorded!r}, not on {env_id!r}")

    # -- statistics --------------------------------------------------------------------------
    def episode_returns(self) -> np.ndarray:
        """The undiscounted return of every episode.

        :return: float64 array of length ``n_episodes``
        """
        return np.bincount(self.episode_ids, weights=self.rewards).astype(np.float64)

    # -- files -------------------------------------------------------------------------------
    def save(self, path: str | Path) -> Path:
        """Write the dataset as a compressed ``.npz`` file (parent folders created).

        The write is atomic: the data go to a temporary file in the same folder, which then
        replaces ``path``, so a reader never sees a half-written file and an interrupted write
        leaves no file behind.

        :param path: destination, ending with ``.npz``
        :return: the path written
        """
        path = Path(path)
        if path.suffix != ".npz":
            raise ValueError(f"demonstration files end with .npz, got {path}")
        path.parent.mkdir(parents=True, exist_ok=True)
        arrays = {
            "actions": self.actions,
            "rewards": self.rewards,
            "terminated": self.terminated,
            "truncated": self.truncated,
            "episode_ids": self.episode_ids,
            **_obs_keys(self.observations, "observations"),
            **_obs_keys(self.next_observations, "next_observations"),
        }
        metadata = {"format_version": FORMAT_VERSION, **self.metadata}
        arrays["metadata"] = np.array(json.dumps(metadata, sort_keys=True))
        handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        try:
            with os.fdopen(handle, "wb") as file:
                np.savez_compressed(file, **arrays)  # type: ignore[arg-type]
            os.chmod(temporary, 0o666 & ~_umask())  # mkstemp makes it private: follow the umask like any file
            os.replace(temporary, path)
        except BaseException:
            Path(temporary).unlink(missing_ok=True)
            raise
        return path

    @classmethod
    def load(cls, path: str | Path) -> DemoDataset:
        """Read and validate a file written by :meth:`save` (no pickle).

        :param path: a ``.npz`` file
        :return: the dataset
        """
        path = Path(path)
        if not path.exists():
            raise FileNotFoundError(f"no demonstration file at {path}; create one with `sb3-demos collect` or give a recipe")
        try:
            with np.load(path, allow_pickle=False) as data:
                contents = {key: data[key] for key in data.files}
        except ValueError:  # object arrays need pickle: never in a file of ours
            raise ValueError(
                f"{path} is not a demonstration file: it holds Python objects, which demonstration files never do "
                "(make one with `sb3-demos collect` or `sb3-demos convert`)"
            ) from None
        except (zipfile.BadZipFile, EOFError, OSError, KeyError, zlib.error) as error:  # truncated or corrupt
            raise ValueError(
                f"{path} is truncated or corrupt ({type(error).__name__}: {error}); delete it and collect it again"
            ) from error
        required = {"actions", "rewards", "terminated", "truncated", "episode_ids", "metadata"}
        missing = required - set(contents)
        if missing:
            raise ValueError(f"{path} is not a demonstration file: missing {sorted(missing)}")
        try:
            metadata = json.loads(str(contents.pop("metadata")))
        except json.JSONDecodeError as error:
            raise ValueError(f"{path} is not a demonstration file: its metadata is not JSON ({error})") from error
        if metadata.get("format_version") != FORMAT_VERSION:
            raise ValueError(f"{path} has format version {metadata.get('format_version')}, expected {FORMAT_VERSION}")

        def observations(prefix: str) -> Observations:
            if prefix in contents:
                return contents[prefix]
            parts = {key.split("/", 1)[1]: value for key, value in contents.items() if key.startswith(prefix + "/")}
            if not parts:
                raise ValueError(f"{path} is not a demonstration file: missing `{prefix}`")
            return parts

        return cls(
            observations=observations("observations"),
            actions=contents["actions"],
            rewards=contents["rewards"],
            next_observations=observations("next_observations"),
            terminated=contents["terminated"],
            truncated=contents["truncated"],
            episode_ids=contents["episode_ids"],
            metadata=metadata,
        )


def buffer_actions_and_timeouts(
    dataset: DemoDataset, action_space: spaces.Space, handle_timeout_termination: bool
) -> tuple[np.ndarray, np.ndarray]:
    """Demonstration actions and episode ends as SB3's replay buffers store them.

    :param dataset: the demonstrations
    :param action_space: the buffer's action space
    :param handle_timeout_termination: the buffer's flag; ``False`` makes time-limit ends terminal, as SB3 does
    :return: the actions, shape ``(N, action_dim)`` (Box: scaled to [-1, 1] as ``policy.scale_action``
        does; Discrete, MultiDiscrete, MultiBinary: unchanged, as SB3 stores them), and the timeouts
        (time-limit ends that bootstrap)
    """
    if isinstance(action_space, spaces.Box):
        # scaled with the bounds of the action space's own shape, then flattened as SB3's buffers store actions
        actions = scale_actions(dataset.actions, action_space.low, action_space.high).reshape(len(dataset), -1)
    else:
        actions = dataset.actions.reshape(len(dataset), -1)
    timeouts = dataset.truncated & ~dataset.terminated
    if not handle_timeout_termination:
        timeouts = np.zeros_like(timeouts)
    return actions, timeouts


def concatenate_observations(parts: list[Any]) -> Observations:
    """Stack a list of observations (arrays or dicts of arrays) along a new first axis."""
    if isinstance(parts[0], Mapping):
        return {key: np.stack([p[key] for p in parts]) for key in parts[0]}
    return np.stack(parts)


def take_rows(observations: Any, rows: Any) -> Any:
    """Rows of an array / tensor, or of every entry of a dict of them (Dict observations)."""
    if isinstance(observations, dict):
        return {key: value[rows] for key, value in observations.items()}
    return observations[rows]


def join_observations(parts: list[Observations]) -> Observations:
    """Concatenate batches of observations (arrays, or dicts of arrays with the same keys) along the first axis.

    :param parts: the batches, in order
    :return: one batch
    """
    if isinstance(parts[0], dict):
        return {key: np.concatenate([cast(dict[str, np.ndarray], part)[key] for part in parts]) for key in parts[0]}
    return np.concatenate(cast(list[np.ndarray], parts))
