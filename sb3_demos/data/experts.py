"""Resolve an expert specification to an object with SB3's ``predict`` protocol.

A specification is one of

* ``"ik"``: the env's inverse-kinematics expert (:class:`sb3_demos_envs.IKExpert`); on an env
  that observes images and offers ``state_observation()`` (the pixel ids) it acts from that state
  (:class:`~sb3_demos.data.privileged.PrivilegedExpert`);
* ``"fetch"``: the scripted expert of the gymnasium-robotics Fetch env (Reach, Push,
  PickAndPlace; :mod:`sb3_demos_envs.fetch_experts`), chosen by the env's id;
* ``"metaworld"``: Meta-World's own scripted policy of a ``MetaWorld-<task>`` env
  (:mod:`sb3_demos_envs.metaworld_experts`), chosen by the env's id;
* ``"module:attr"``: an object with ``predict``, or a class / factory called with the env that
  returns one (``attr`` may be dotted), or a function ``attr(env, observation) -> action`` (two
  required positional parameters: the form of Gymnasium's
  ``gymnasium.envs.box2d.lunar_lander:heuristic``), wrapped in a :class:`FunctionExpert`;
* a path to a saved SB3 model (``.zip``), optionally prefixed with its rl_zoo3 algorithm name
  (``"tqc:logs/tqc/FetchPush-v4_1/FetchPush-v4.zip"``). Without the prefix the algorithm is the
  one rl_zoo3 recorded beside the file (``<run>/<env>/args.yml``), else the one whose package
  defines the saved policy class (``sb3_contrib.tqc.policies`` -> TQC; any algorithm rl_zoo3
  knows, so TQC and CrossQ files work), else an error asks for the prefix. A
  ``vecnormalize.pkl`` saved beside it is loaded with ``VecNormalize.load`` and applied to the
  observations first: in the file's folder, in the folder named after the file (rl_zoo3's
  ``<run>/<env>.zip`` and ``<run>/<env>/``), or in the folder named after the env's id (where
  ``rl_zoo3.train -i`` looks, so a run's checkpoints and ``best_model.zip``, and
  ``sb3-demos bc``'s output, find theirs);
* any object that already has ``predict`` (returned unchanged).
"""

from __future__ import annotations

import importlib
from pathlib import Path
from typing import Any, Protocol

import gymnasium as gym
import numpy as np
import yaml
from rl_zoo3 import ALGOS
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.save_util import load_from_zip_file
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from sb3_demos.data.privileged import PrivilegedExpert, has_state


#: experts chosen by the env's id: spec -> (module, factory taking the id), imported when used
BY_ENV_ID = {
    "fetch": ("sb3_demos_envs.fetch_experts", "make_fetch_expert"),
    "metaworld": ("sb3_demos_envs.metaworld_experts", "make_metaworld_expert"),
}


class Predictor(Protocol):
    def predict(
        self,
        observation: Any,
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]: ...


class ModelExpert:
    """A saved SB3 model used as an expert, with the observation normalisation it was trained with.

    :param model: the loaded model
    :param vec_normalize: the ``VecNormalize`` statistics of its training env, if any
    """

    def __init__(self, model: BaseAlgorithm, vec_normalize: VecNormalize | None = None) -> None:
        self.model = model
        self.vec_normalize = vec_normalize
        if vec_normalize is not None:
            vec_normalize.training = False

    @staticmethod
    def algorithm_class(path: Path, algo: str | None = None) -> type[BaseAlgorithm]:
        """The class that loads the model file (see the module docstring for the order of the clues).

        :param path: the ``.zip`` file
        :param algo: an rl_zoo3 algorithm name, if known
        :return: the algorithm class
        """
        if algo is None:
            algo = _recorded_algo(path) or _policy_algo(path)
        if algo is None:
            raise ValueError(f"cannot tell the algorithm of {path}: name it as '<algo>:{path}' (one of {', '.join(ALGOS)})")
        if algo not in ALGOS:
            raise ValueError(f"unknown algorithm {algo!r} for {path}; rl_zoo3 knows {', '.join(ALGOS)}")
        return ALGOS[algo]

    @classmethod
    def load(cls, path: str | Path, env: gym.Env | None = None, algo: str | None = None, device: str = "cpu") -> ModelExpert:
        """Load a saved model and the ``VecNormalize`` statistics rl_zoo3 saved beside it.

        :param path: the ``.zip`` file
        :param env: an env with the model's spaces, needed to load ``VecNormalize`` statistics
        :param algo: the rl_zoo3 algorithm name (default: found as the module docstring says)
        :param device: PyTorch device
        :return: the expert
        """
        path = Path(path)
        if not path.is_file():
            raise FileNotFoundError(f"no saved model at {path}")
        # only the policy acts: an off-policy model gets a one-transition plain buffer instead of
        # the one it trained with (HER's needs an env, a demo buffer would load its demonstrations)
        no_buffer: dict[str, Any] = {"replay_buffer_class": None, "replay_buffer_kwargs": {}, "buffer_size": 1}
        model = cls.algorithm_class(path, algo).load(path, device=device, custom_objects=no_buffer)
        vec_normalize = None
        candidates = [path.parent / "vecnormalize.pkl", path.with_suffix("") / "vecnormalize.pkl"]
        if env is not None and env.spec is not None:  # rl_zoo3's `-i` place: a run's checkpoints, `sb3-demos bc`'s output
            candidates.append(path.parent / env.spec.id / "vecnormalize.pkl")
        for candidate in candidates:
            if candidate.is_file():
                if env is None:
                    raise ValueError(f"{candidate} holds the model's observation statistics: pass `env` to load them")
                vec_normalize = VecNormalize.load(str(candidate), DummyVecEnv([lambda: env]))
                break
        return cls(model, vec_normalize)

    def predict(
        self,
        observation: Any,
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        if self.vec_normalize is not None:
            observation = self.vec_normalize.normalize_obs(observation)
        return self.model.predict(observation, state, episode_start, deterministic)


def load_expert(spec: Any, env: gym.Env, expert_kwargs: dict[str, Any] | None = None) -> Predictor:
    """Resolve ``spec`` (see the module docstring) for ``env``.

    :param spec: ``"ik"``, ``"fetch"``, ``"metaworld"``, ``"module:attr"``, a model path (optionally
        ``"algo:path"``) or an object with ``predict``
    :param env: the env the expert acts in (its geometry, spaces and ``VecNormalize`` statistics)
    :param expert_kwargs: keyword arguments of the expert's class (``IKExpert``, the Fetch experts, or the
        class / factory of ``module:attr``), e.g. ``{"max_cartesian_step": 20}``; a model file or an
        object takes none
    :return: an object with SB3's ``predict`` protocol
    """
    if expert_kwargs is not None and not isinstance(expert_kwargs, dict):
        raise TypeError(f"`expert_kwargs` must be a dict, got {type(expert_kwargs).__name__}")
    kwargs = dict(expert_kwargs or {})
    if not isinstance(spec, (str, Path)):
        if hasattr(spec, "predict"):
            _no_kwargs(kwargs, "an expert object")
            return spec
        raise TypeError(f"an expert must be a string spec or have `predict`, got {type(spec).__name__}")
    text = str(spec)
    if text == "ik":
        from sb3_demos_envs import IKExpert

        expert = _build(IKExpert, kwargs, text, env)
        # on an env that observes images (the pixel ids) the IK expert acts from the simulator's state
        return PrivilegedExpert(expert, env) if has_state(env) else expert
    if text in BY_ENV_ID:  # a scripted expert chosen by the env's id
        if env.spec is None:
            raise ValueError(f"the {text!r} expert is chosen by the env's id, and this env has no spec")
        module, factory = BY_ENV_ID[text]
        return _build(getattr(importlib.import_module(module), factory), kwargs, text, env.spec.id)
    prefix, _, rest = text.partition(":")
    if (prefix in ALGOS and rest) or text.endswith(".zip") or Path(text).is_file():
        _no_kwargs(kwargs, "a saved model")
        return ModelExpert.load(rest, env=env, algo=prefix) if prefix in ALGOS and rest else ModelExpert.load(text, env=env)
    if ":" in text:
        return _import_expert(text, env, kwargs)
    raise ValueError(
        f"unknown expert {text!r}: use 'ik', 'fetch', 'metaworld', 'module:attr' or the path of a saved model (.zip)"
    )


def _no_kwargs(kwargs: dict[str, Any], kind: str) -> None:
    if kwargs:
        raise ValueError(f"expert_kwargs {sorted(kwargs)} given, but {kind} takes no keyword arguments")


def _build(factory: Any, kwargs: dict[str, Any], spec: str, *args: Any) -> Any:
    try:
        return factory(*args, **kwargs)
    except TypeError as error:
        if kwargs:
            raise ValueError(f"invalid expert_kwargs (--expert-kwargs) {kwargs} for expert {spec!r}: {error}") from error
        raise


class FunctionExpert:
    """An expert of the ``function(env, observation) -> action`` form behind SB3's ``predict`` protocol.

    The function gets the env's unwrapped env (Gymnasium's wrappers do not forward attributes such
    as LunarLander's ``continuous``) and one observation at a time; a batch is answered row by row.

    :param function: the expert, e.g. ``gymnasium.envs.box2d.lunar_lander.heuristic``
    :param env: the env it acts in
    :param kwargs: keyword arguments passed to every call
    """

    def __init__(self, function: Any, env: gym.Env, **kwargs: Any) -> None:
        self.function = function
        self.env = env.unwrapped
        self.kwargs = kwargs
        self.observation_space = env.observation_space
        self.action_space = env.action_space

    def predict(
        self,
        observation: Any,
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        shape = self.observation_space.shape
        array = np.asarray(observation)
        if shape is None or isinstance(observation, dict):
            raise TypeError("FunctionExpert answers Box observations (one array per observation)")
        if array.shape == shape:
            return np.asarray(self.function(self.env, array, **self.kwargs)), state
        actions = [np.asarray(self.function(self.env, row, **self.kwargs)) for row in array]
        return np.stack(actions), state


def _is_env_observation_function(obj: Any) -> bool:
    """A plain function with exactly two required positional parameters, ``(env, observation)``."""
    import inspect

    if isinstance(obj, type) or not callable(obj):
        return False
    try:
        parameters = inspect.signature(obj).parameters.values()
    except (TypeError, ValueError):
        return False
    kinds = (inspect.Parameter.POSITIONAL_ONLY, inspect.Parameter.POSITIONAL_OR_KEYWORD)
    return sum(p.kind in kinds and p.default is inspect.Parameter.empty for p in parameters) == 2


def _import_expert(text: str, env: gym.Env, kwargs: dict[str, Any]) -> Predictor:
    """``module:attr``: an object with ``predict``, or a class / factory called with the env (and ``kwargs``)."""
    module_name, attr = text.split(":", 1)
    try:
        obj: Any = importlib.import_module(module_name)
        for part in attr.split("."):
            obj = getattr(obj, part)
    except (ImportError, AttributeError) as error:
        raise ValueError(f"cannot import expert {text!r}: {error}") from error
    if not hasattr(obj, "predict") and _is_env_observation_function(obj):
        return FunctionExpert(obj, env, **kwargs)
    if isinstance(obj, type) or (callable(obj) and not hasattr(obj, "predict")):
        obj = _build(obj, kwargs, text, env)
    else:
        _no_kwargs(kwargs, f"the object {text!r}")
    if not hasattr(obj, "predict"):
        raise TypeError(f"expert {text!r} resolved to {type(obj).__name__}, which has no `predict`")
    return obj


class _RlZooArgsLoader(yaml.SafeLoader):
    """Reads rl_zoo3's ``args.yml`` (an ``OrderedDict`` dump) without unsafe YAML tags."""


_RlZooArgsLoader.add_constructor(
    "tag:yaml.org,2002:python/object/apply:collections.OrderedDict",
    lambda loader, node: dict(loader.construct_sequence(node.value[0], deep=True)),  # type: ignore[attr-defined]
)


def _recorded_algo(path: Path) -> str | None:
    """The ``algo`` of the rl_zoo3 run the file belongs to (``<run>/<env>.zip`` or ``<run>/best_model.zip``)."""
    candidates = [path.with_suffix("") / "args.yml", *sorted(path.parent.glob("*/args.yml"))]
    for candidate in candidates:
        if candidate.is_file():
            try:
                args = yaml.load(candidate.read_text(), Loader=_RlZooArgsLoader)
            except yaml.YAMLError:
                return None
            algo = args.get("algo") if isinstance(args, dict) else None
            return str(algo) if algo is not None else None
    return None


def _policy_algo(path: Path) -> str | None:
    """The rl_zoo3 name of the algorithm whose package defines the saved policy class (or a base of it)."""
    data, _, _ = load_from_zip_file(path, load_data=True, print_system_info=False)
    if data is None or "policy_class" not in data:
        raise ValueError(f"{path} is not a saved SB3 model (no policy class inside)")
    policy_class = data["policy_class"]
    for klass in getattr(policy_class, "__mro__", (policy_class,)):
        parts = getattr(klass, "__module__", "").split(".")
        for name in parts:
            if name in ALGOS and name != "ddpg":  # DDPG files hold TD3 policies; TD3 loads them
                return name
        if parts[:3] == ["stable_baselines3", "common", "policies"] and klass.__name__ == "ActorCriticPolicy":
            return "ppo"  # PPO and A2C share the policy; PPO's predict serves both
    return None
