"""Demonstrations as Farama Minari datasets (``minari:<dataset_id>``), both ways.

Minari (``pip install "sb3-demos[minari]"``: Minari 0.5 with its HDF5 storage, which needs Python
>= 3.11 and NumPy 2) is the offline-RL dataset format of the Farama ecosystem. A dataset is a
folder under ``MINARI_DATASETS_PATH`` (default ``~/.minari/datasets``) holding episodes of
``N + 1`` observations and ``N`` actions, rewards, terminations and truncations each, with the
env's spec so that ``MinariDataset.recover_environment()`` rebuilds the env.

Conversion to and from :class:`~sb3_demos.DemoDataset` is exact: observations, actions,
rewards and episode ends keep their dtypes and bits. A ``.npz`` episode's observations are its
``observations`` followed by its last ``next_observations`` row, so only files whose episodes
are contiguous (``next_observations[t] == observations[t + 1]``, true of every file this package
collects) can be written. Truncations are stored as this package stores them (``truncated`` only
where the episode did not terminate). The collection metadata (expert, noise, seed, versions,
summary) travels in the dataset's metadata under the key ``sb3_demos``; a dataset written by
other code gets metadata built from its spec and its data.

Minari is imported only when a ``minari:`` dataset is used; Minari's ``DataCollector`` (which
needs jax) is not used.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, cast

import numpy as np
from gymnasium import spaces

from sb3_demos.data.demo_spaces import describe_space
from sb3_demos.data.demos import FORMAT_VERSION, DemoDataset, Observations, bare_env_id, join_observations

PREFIX = "minari:"
METADATA_KEY = "sb3_demos"


def is_minari(spec: object) -> bool:
    """Whether ``spec`` names a Minari dataset (``"minari:<dataset_id>"``).

    :param spec: a demonstration specification
    :return: ``True`` for a string starting with ``minari:``
    """
    return isinstance(spec, str) and spec.startswith(PREFIX)


def dataset_id_of(spec: str) -> str:
    """The dataset id of a ``minari:<dataset_id>`` specification.

    :param spec: ``"minari:<dataset_id>"``
    :return: ``<dataset_id>``
    """
    if not is_minari(spec) or not spec[len(PREFIX) :]:
        raise ValueError(f"a Minari dataset is given as 'minari:<dataset_id>', got {spec!r}")
    return spec[len(PREFIX) :]


def _minari() -> Any:
    try:
        import minari
    except ImportError as error:
        raise ImportError(
            "Minari datasets need the optional extra: pip install 'sb3-demos[minari]' "
            f"(Minari 0.5 with h5py; Python >= 3.11 and NumPy 2) ({error})"
        ) from error
    return minari


def datasets_root() -> Path:
    """The folder of the local Minari datasets (``MINARI_DATASETS_PATH`` or ``~/.minari/datasets``).

    :return: the folder (created if missing, as Minari does)
    """
    from minari.storage.datasets_root_dir import get_dataset_path

    _minari()
    return Path(get_dataset_path())


def dataset_path(dataset_id: str) -> Path:
    """The folder of one local Minari dataset (it may not exist).

    :param dataset_id: a Minari dataset id such as ``reacher/ik-1000-v0``
    :return: the folder
    """
    return datasets_root() / dataset_id


def exists(dataset_id: str) -> bool:
    """Whether a local Minari dataset ``dataset_id`` exists.

    :param dataset_id: a Minari dataset id
    :return: ``True`` if its data folder is there
    """
    return (dataset_path(dataset_id) / "data").is_dir()


def load_minari(dataset_id: str) -> DemoDataset:
    """A local Minari dataset as a :class:`~sb3_demos.DemoDataset` (never downloaded).

    :param dataset_id: the Minari dataset id (without ``minari:``)
    :return: the demonstrations; metadata from the dataset's ``sb3_demos`` key if it has one,
        else built from its env spec and data
    """
    minari = _minari()
    if not exists(dataset_id):
        local = sorted(minari.list_local_datasets())
        raise FileNotFoundError(
            f"no local Minari dataset {dataset_id!r} under {datasets_root()} (set MINARI_DATASETS_PATH); "
            f"local datasets: {local or 'none'}"
        )
    dataset = minari.load_dataset(dataset_id)
    if not isinstance(dataset.action_space, spaces.Box):
        raise TypeError(f"Minari dataset {dataset_id!r} has a {dataset.action_space} action space; demonstrations need a Box")
    observations, next_observations, columns = [], [], dict[str, list[np.ndarray]](a=[], r=[], term=[], trunc=[], ids=[])
    for index, episode in enumerate(dataset.iterate_episodes()):
        length = len(episode)
        if length == 0:
            raise ValueError(f"Minari dataset {dataset_id!r}: episode {episode.id} has no steps")
        terminations = np.asarray(episode.terminations, dtype=bool)
        truncations = np.asarray(episode.truncations, dtype=bool)
        if not (terminations[-1] or truncations[-1]):
            raise ValueError(
                f"Minari dataset {dataset_id!r}: episode {episode.id} ends with neither a termination nor a "
                "truncation; demonstrations need complete episodes"
            )
        observations.append(_rows(episode.observations, slice(0, length), dataset_id, episode.id, length + 1))
        next_observations.append(_rows(episode.observations, slice(1, length + 1), dataset_id, episode.id, length + 1))
        columns["a"].append(np.asarray(episode.actions))
        columns["r"].append(np.asarray(episode.rewards))
        columns["term"].append(terminations)
        columns["trunc"].append(truncations & ~terminations)
        columns["ids"].append(np.full(length, index, dtype=np.int64))
    raw = dataset.storage.metadata
    metadata: dict[str, Any]
    if METADATA_KEY in raw:
        metadata = json.loads(raw[METADATA_KEY])
    else:
        spec = dataset.env_spec
        metadata = {
            "env_id": bare_env_id(spec.id) if spec is not None else None,
            "expert": raw.get("algorithm_name"),
            "observation_space": describe_space(dataset.observation_space),
            "action_space": describe_space(dataset.action_space),
        }
    metadata = {
        **metadata,
        "format_version": FORMAT_VERSION,
        "minari": {"dataset_id": dataset_id, "minari_version": raw.get("minari_version")},
    }
    result = DemoDataset(
        observations=join_observations(observations),
        actions=np.concatenate(columns["a"]),
        rewards=np.concatenate(columns["r"]),
        next_observations=join_observations(next_observations),
        terminated=np.concatenate(columns["term"]),
        truncated=np.concatenate(columns["trunc"]),
        episode_ids=np.concatenate(columns["ids"]),
        metadata=metadata,
    )
    result.check_spaces(dataset.observation_space, dataset.action_space)
    return result


def _rows(observations: Any, rows: slice, dataset_id: str, episode_id: int, expected: int) -> Observations:
    if isinstance(observations, dict):
        return {
            key: cast(np.ndarray, _rows(value, rows, dataset_id, episode_id, expected)) for key, value in observations.items()
        }
    array = np.asarray(observations)
    if len(array) != expected:
        raise ValueError(
            f"Minari dataset {dataset_id!r}: episode {episode_id} has {len(array)} observations, expected {expected} "
            "(one more than its steps)"
        )
    return array[rows]


def _episode_observations(dataset: DemoDataset, rows: np.ndarray, episode: int) -> Observations:
    """The ``N + 1`` observations of one episode; ``ValueError`` if its transitions are not contiguous."""

    def one(observations: np.ndarray, next_observations: np.ndarray, name: str) -> np.ndarray:
        current, following = observations[rows], next_observations[rows]
        if not np.array_equal(current[1:], following[:-1]):
            step = int(np.flatnonzero((current[1:] != following[:-1]).reshape(len(rows) - 1, -1).any(axis=1))[0])
            raise ValueError(
                f"episode {episode}: next_observations{name}[{step}] differs from observations{name}[{step + 1}]; "
                "a Minari episode stores N + 1 observations, so its transitions must be contiguous"
            )
        return np.concatenate([current, following[-1:]])

    if isinstance(dataset.observations, dict):
        nxt = cast(dict[str, np.ndarray], dataset.next_observations)
        return {key: one(value, nxt[key], f"[{key!r}]") for key, value in dataset.observations.items()}
    return one(dataset.observations, cast(np.ndarray, dataset.next_observations), "")


@contextmanager
def _datasets_path(path: Path) -> Iterator[None]:
    previous = os.environ.get("MINARI_DATASETS_PATH")
    os.environ["MINARI_DATASETS_PATH"] = str(path)
    try:
        yield
    finally:
        if previous is None:
            del os.environ["MINARI_DATASETS_PATH"]
        else:
            os.environ["MINARI_DATASETS_PATH"] = previous


def save_minari(dataset: DemoDataset, dataset_id: str) -> str:
    """Write ``dataset`` as the local Minari dataset ``dataset_id`` (which must not exist yet).

    The env is rebuilt from the metadata's ``env_id`` and ``env_kwargs`` for its spec (import the
    modules that register the id first, e.g. with ``--gym-packages``). The dataset is written in a
    hidden staging folder of the datasets root and moved into place when complete, so an
    interrupted or failed write leaves nothing behind.

    :param dataset: the demonstrations (contiguous episodes, see the module docstring)
    :param dataset_id: the Minari dataset id, ``(namespace/)name-v<version>``
    :return: ``"minari:<dataset_id>"``
    """
    import gymnasium as gym

    minari = _minari()
    from minari.data_collector import EpisodeBuffer
    from minari.dataset.minari_dataset import parse_dataset_id
    from minari.namespace import create_namespace, list_local_namespaces

    namespace = parse_dataset_id(dataset_id)[0]  # ValueError on a malformed id
    if exists(dataset_id) or dataset_path(dataset_id).exists():
        raise ValueError(f"Minari dataset {dataset_id!r} already exists at {dataset_path(dataset_id)}; delete it first")
    env_id = dataset.metadata.get("env_id")
    if not env_id:
        raise ValueError("the demonstrations record no env_id; a Minari dataset needs the env's spec")
    episodes = np.split(np.arange(len(dataset)), np.flatnonzero(np.diff(dataset.episode_ids)) + 1)
    seed = dataset.metadata.get("seed")
    buffers = [
        EpisodeBuffer(
            id=index,
            seed=seed if index == 0 and isinstance(seed, int) else None,  # only the first reset is seeded
            observations=_episode_observations(dataset, rows, index),
            actions=dataset.actions[rows],
            rewards=dataset.rewards[rows],
            terminations=dataset.terminated[rows],
            truncations=dataset.truncated[rows],
        )
        for index, rows in enumerate(episodes)
    ]
    try:
        env = gym.make(env_id, **dict(dataset.metadata.get("env_kwargs") or {}))
    except gym.error.Error as error:
        raise ValueError(f"cannot make {env_id!r} for the Minari dataset's env spec ({error}); pass --gym-packages") from error
    dataset.check_spaces(env.observation_space, env.action_space)
    root = datasets_root()
    staging = Path(tempfile.mkdtemp(prefix=".sb3_demos-", dir=root))  # hidden: Minari does not list it
    try:
        with _datasets_path(staging), warnings.catch_warnings():
            warnings.filterwarnings("ignore", message=r"`(code_permalink|author|author_email|eval_env)` is set to None")
            written = minari.create_dataset_from_buffers(
                dataset_id,
                buffers,
                env=env,
                algorithm_name=str(dataset.metadata.get("expert", "unknown")),
                description=f"Demonstrations written by sb3-demos from {env_id}",
            )
            written.storage.update_metadata({METADATA_KEY: json.dumps(dataset.metadata, sort_keys=True)})
        if namespace is not None and namespace not in list_local_namespaces():
            create_namespace(namespace)
        target = dataset_path(dataset_id)
        target.parent.mkdir(parents=True, exist_ok=True)
        os.rename(staging / dataset_id, target)  # fails if another process wrote it meanwhile
    finally:
        env.close()
        shutil.rmtree(staging, ignore_errors=True)
    return PREFIX + dataset_id
