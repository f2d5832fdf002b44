"""Demonstration recipes: how to make a demonstration file when it is missing, and :func:`load_demos`.

A YAML's ``demos:`` mapping is a :class:`DemoRecipe`: the first run collects the file (a ``.npz``
path, or ``minari:<dataset_id>`` for a local Minari dataset), later runs check that the cached
file was made from the same recipe and load it.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from sb3_demos.data import minari_datasets
from sb3_demos.data.demos import DemoDataset
from sb3_demos.data.locks import exclusive


#: The action noise of a recipe on Box actions when it names none (normalised units: 3 degrees of a Reacher step).
DEFAULT_NOISE_STD = 0.1


@dataclass
class DemoRecipe:
    """How to make a demonstration file when it is missing (the cache key is the whole recipe).

    :param path: where the file is (or will be) stored, relative to the working directory, or
        ``minari:<dataset_id>`` for a local Minari dataset
    :param env_id: env the demonstrations come from
    :param expert: expert specification (see :func:`sb3_demos.load_expert`)
    :param n_episodes: number of episodes
    :param noise_std: action noise std, normalised units; ``None`` (the default): 0.1 on Box actions,
        none on discrete ones (where noise is an error), as :func:`~sb3_demos.dagger` chooses
    :param seed: collection seed
    :param env_kwargs: keyword arguments for ``gym.make``
    :param expert_kwargs: keyword arguments of the expert's class, e.g. ``{"max_cartesian_step": 20}``
    :param only_successful: keep only the episodes that end in success (see :func:`~sb3_demos.collect_demos`)
    :param n_envs: number of collection processes (part of the key: it changes the episodes' seeds)
    """

    path: str
    env_id: str
    expert: str = "ik"
    n_episodes: int = 1000
    noise_std: float | None = None
    seed: int = 0
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    expert_kwargs: dict[str, Any] | None = None
    only_successful: bool = False
    n_envs: int = 1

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

    def resolved_noise_std(self, discrete_actions: bool) -> float:
        """``noise_std``, or for ``None`` its default for the action space (0.1 on Box, 0 on discrete actions)."""
        if self.noise_std is not None:
            return self.noise_std
        return 0.0 if discrete_actions else DEFAULT_NOISE_STD

    def check(self, dataset: DemoDataset) -> None:
        """Raise ``ValueError`` if a cached file was made from another recipe."""
        from sb3_demos.data.collection import COLLECTION_DEFAULTS

        dataset.check_env_id(self.env_id)
        recorded = dataset.metadata
        discrete = not np.issubdtype(dataset.actions.dtype, np.floating)
        for key in ("expert", "n_episodes", "noise_std", "seed", "env_kwargs", *COLLECTION_DEFAULTS):
            value = recorded.get(key, COLLECTION_DEFAULTS.get(key))
            wanted = self.resolved_noise_std(discrete) if key == "noise_std" else getattr(self, key)
            if key == "expert_kwargs":
                wanted = wanted or None  # collect_demos records {} as None
            if value != wanted:
                raise ValueError(
                    f"{self.path} was collected with {key}={value!r}, the recipe asks for "
                    f"{key}={getattr(self, key)!r}; delete it to collect it again"
                )

    def _discrete_actions(self) -> bool:
        import gymnasium as gym
        from gymnasium import spaces

        env = gym.make(self.env_id, **self.env_kwargs)
        discrete = not isinstance(env.action_space, spaces.Box)
        env.close()
        return discrete

    def load_or_collect(self, progress_bar: bool = True) -> DemoDataset:
        """The cached file, checked against the recipe, or a new collection saved there.

        A file lock (``<path>.lock``; for Minari, beside the dataset's folder; removed when done,
        :mod:`sb3_demos.data.locks`) makes processes that need the same recipe at once wait for the
        first one's collection instead of collecting it twice; the file itself is written atomically.

        :param progress_bar: show a progress bar while collecting
        :return: the dataset
        """
        minari = minari_datasets.is_minari(self.path)
        if minari:
            dataset_id = minari_datasets.dataset_id_of(self.path)
            lock, present = minari_datasets.dataset_path(dataset_id), lambda: minari_datasets.exists(dataset_id)
        else:
            lock, present = Path(self.path), Path(self.path).exists
        lock.parent.mkdir(parents=True, exist_ok=True)
        with exclusive(f"{lock}.lock"):
            if present():
                dataset = load_demos(self.path)
                self.check(dataset)
                return dataset
            settings = {k: v for k, v in asdict(self).items() if k != "path"}
            from sb3_demos.data.collection import collect_demos  # imports SB3: only when collecting

            if self.noise_std is None:
                settings["noise_std"] = self.resolved_noise_std(self._discrete_actions())
            dataset = collect_demos(progress_bar=progress_bar, **settings)
            save_demos(dataset, self.path)
        print(f"saved demonstrations to {self.path}")
        return dataset


def load_demos(spec: str | Path | dict[str, Any] | DemoDataset) -> DemoDataset:
    """A dataset from a path, ``minari:<dataset_id>``, a recipe mapping (collected and cached if missing), or a dataset.

    :param spec: a ``.npz`` path, ``"minari:<dataset_id>"``, a :class:`DemoRecipe` mapping or a
        :class:`~sb3_demos.DemoDataset`
    :return: the dataset
    """
    if isinstance(spec, DemoDataset):
        return spec
    if minari_datasets.is_minari(spec):
        return minari_datasets.load_minari(minari_datasets.dataset_id_of(str(spec)))
    if isinstance(spec, (str, Path)):
        return DemoDataset.load(spec)
    if isinstance(spec, dict):
        return DemoRecipe.from_spec(spec).load_or_collect()
    raise TypeError(f"demonstrations must be a path, a recipe dict or a DemoDataset, got {type(spec).__name__}")


def save_demos(dataset: DemoDataset, destination: str | Path) -> str:
    """Write ``dataset`` to a ``.npz`` path or as the Minari dataset ``minari:<dataset_id>``.

    :param dataset: the demonstrations
    :param destination: a path ending with ``.npz``, or ``"minari:<dataset_id>"`` (which must not exist)
    :return: where it was written
    """
    if minari_datasets.is_minari(destination):
        return minari_datasets.save_minari(dataset, minari_datasets.dataset_id_of(str(destination)))
    return str(dataset.save(destination))
