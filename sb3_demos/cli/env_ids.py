"""Env ids and env keywords checked before any work: which package registers an id, which keywords an env takes.

Imports Gymnasium only (no torch, no SB3), so the command line checks its input in a fraction of a
second and says what to do in one line, instead of a traceback from inside rl_zoo3 or ``gym.make``
after the model is built.
"""

from __future__ import annotations

import importlib
import importlib.util
import inspect
from collections.abc import Iterable
from typing import Any

#: id prefixes of envs registered by packages that must be imported first (``--gym-packages``)
REGISTERING_PACKAGES = {
    "Fetch": "gymnasium_robotics",
    "HandManipulate": "gymnasium_robotics",
    "HandReach": "gymnasium_robotics",
    "AdroitHand": "gymnasium_robotics",
    "AntMaze": "gymnasium_robotics",
    "PointMaze": "gymnasium_robotics",
    "FrankaKitchen": "gymnasium_robotics",
    "MiniGrid": "minigrid",
    "BabyAI": "minigrid",
    "ALE/": "ale_py",
    "Meta-World": "metaworld",
    "ReacherPenalty": "sb3_demos_envs",
}

#: keywords ``gym.make`` itself takes, whatever the env
MAKE_KEYWORDS = frozenset({"render_mode", "max_episode_steps", "autoreset", "apply_api_compatibility", "disable_env_checker"})


def import_env_packages(packages: Iterable[str] = (), env_id: str | None = None) -> None:
    """Import the modules that register env ids, as rl_zoo3's ``--gym-packages`` does.

    :param packages: module names (``gymnasium_robotics``, ``sb3_demos_envs``, ...)
    :param env_id: an env id; this package's own ``ReacherPenalty*`` ids need no package named
    """
    for name in packages:
        try:
            importlib.import_module(name)
        except ImportError as error:
            raise ValueError(f"cannot import the env package {name!r} (--gym-packages): {error}") from error
    if env_id is not None and env_id.split(":")[-1].startswith("ReacherPenalty"):
        import sb3_demos_envs  # noqa: F401


def registering_package(env_id: str) -> str | None:
    """The package known to register ``env_id`` (see :data:`REGISTERING_PACKAGES`), or ``None``.

    :param env_id: an env id, with or without a ``module:`` prefix
    :return: the module to import
    """
    name = env_id.split(":")[-1]
    for prefix, package in REGISTERING_PACKAGES.items():
        if name.startswith(prefix):
            return package
    return None


def env_spec(env_id: str, packages: Iterable[str] = ()) -> Any:
    """The registered spec of ``env_id`` after importing ``packages``; ``ValueError`` saying what to add if unknown.

    :param env_id: an env id (``module:EnvId`` imports ``module`` first, as ``gym.make`` does)
    :param packages: the ``--gym-packages`` modules
    :return: the ``gymnasium.envs.registration.EnvSpec``
    """
    import gymnasium as gym

    packages = list(packages)
    import_env_packages(packages, env_id)
    module, _, name = env_id.rpartition(":")
    if module:
        import_env_packages([module])
    try:
        return gym.spec(name)
    except gym.error.Error as error:
        package = registering_package(name)
        if package is not None and package not in packages:
            if importlib.util.find_spec(package) is not None:  # installed (found, not imported)
                hint = f"add --gym-packages {package}, which registers it"
            else:
                hint = f"it is registered by {package}, which is not installed (install it, add --gym-packages {package})"
        else:
            hint = "check the spelling, or add --gym-packages with the module that registers it"
        raise ValueError(f"unknown env id {env_id!r} ({error}): {hint}") from None


def check_env_kwargs(env_id: str, env_kwargs: dict[str, Any], packages: Iterable[str] = ()) -> None:
    """``ValueError`` naming the keywords of ``--env-kwargs`` that the env's constructor does not take.

    Envs whose constructor takes ``**kwargs`` accept any keyword and are not checked.

    :param env_id: a registered env id
    :param env_kwargs: the keywords for ``gym.make``
    :param packages: the ``--gym-packages`` modules
    """
    from gymnasium.envs.registration import load_env_creator

    spec = env_spec(env_id, packages)
    if not env_kwargs:
        return
    creator = spec.entry_point if callable(spec.entry_point) else load_env_creator(spec.entry_point)
    try:
        parameters = inspect.signature(creator).parameters.values()
    except (TypeError, ValueError):  # a builtin or C constructor: nothing to read
        return
    if any(parameter.kind is inspect.Parameter.VAR_KEYWORD for parameter in parameters):
        return
    takes = {p.name for p in parameters if p.kind in (inspect.Parameter.POSITIONAL_OR_KEYWORD, inspect.Parameter.KEYWORD_ONLY)}
    unknown = sorted(set(env_kwargs) - takes - MAKE_KEYWORDS)
    if unknown:
        raise ValueError(f"--env-kwargs: {spec.id} takes no keyword {', '.join(map(repr, unknown))}; it takes {sorted(takes)}")
