"""The RL Zoo YAMLs of sb3-demos, installed with the package as ``sb3_demos.hyperparams``.

In the repository they are the top-level ``hyperparams/`` folder; the wheel carries them (as
rl_zoo3 carries ``rl_zoo3/hyperparams``), so a pip-installed package finds them too::

    python -m rl_zoo3.train --algo td3 --env ReacherPenaltySparse-v0 --gym-packages sb3_demos_envs \\
        --conf-file "$(sb3-demos hyperparams td3_ddpgfd)"

>>> from sb3_demos.hyperparams import get_path
>>> get_path("td3_ddpgfd").name
'td3_ddpgfd.yml'
"""

from __future__ import annotations

from pathlib import Path

_FOLDER = Path(__file__).resolve().parent


def names() -> list[str]:
    """The names of the shipped YAMLs (``td3``, ``td3_ddpgfd``, ...), sorted.

    :return: the file names without ``.yml``
    """
    return sorted(path.stem for path in _FOLDER.glob("*.yml"))


def get_path(name: str) -> Path:
    """The installed path of a shipped YAML.

    :param name: its name, with or without ``.yml`` (see :func:`names`)
    :return: the absolute path of the file
    """
    stem = name[: -len(".yml")] if name.endswith(".yml") else name
    path = _FOLDER / f"{stem}.yml"
    if not path.is_file():
        raise ValueError(f"no shipped hyperparameter file {name!r}; shipped: {', '.join(names())}")
    return path
