"""Resolve an expert specification to an object with SB3's ``predict`` protocol.

A specification is one of

* ``"ik"``: the env's inverse-kinematics expert (:class:`sb3_demos_envs.IKExpert`);
* ``"module:attr"``: an object with ``predict``, or a class / factory called with the env that
  returns one (``attr`` may be dotted);
* a path to a saved SB3 model (``.zip``); the algorithm is read from the file, and a
  ``vecnormalize.pkl`` saved beside it by rl_zoo3 is applied to the observations first;
* any object that already has ``predict`` (returned unchanged).
"""

from __future__ import annotations

import importlib
import pickle
from pathlib import Path
from typing import Any, Protocol

import gymnasium as gym
import numpy as np
from stable_baselines3 import PPO, SAC, TD3
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.save_util import load_from_zip_file
from stable_baselines3.common.vec_env import VecNormalize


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
    def algorithm_class(path: Path) -> type[BaseAlgorithm]:
        """The class able to load the model: TD3 also loads DDPG files (same policy), PPO loads A2C."""
        data, _, _ = load_from_zip_file(path, load_data=True, print_system_info=False)
        if data is None or "policy_class" not in data:
            raise ValueError(f"{path} is not a saved SB3 model (no policy class inside)")
        policy_class = data["policy_class"]
        module = getattr(policy_class, "__module__", "")
        if ".sac." in module:
            return SAC
        if ".td3." in module:
            return TD3
        if isinstance(policy_class, type) and issubclass(policy_class, ActorCriticPolicy):
            return PPO
        raise ValueError(f"cannot tell the algorithm of {path} from its policy class {policy_class}")

    @classmethod
    def load(cls, path: str | Path, device: str = "cpu") -> ModelExpert:
        path = Path(path)
        if not path.is_file():
            raise FileNotFoundError(f"no saved model at {path}")
        model = cls.algorithm_class(path).load(path, device=device)
        vec_normalize = None
        for candidate in (path.parent / "vecnormalize.pkl", path.with_suffix("") / "vecnormalize.pkl"):
            if candidate.is_file():
                with candidate.open("rb") as file:
                    vec_normalize = pickle.load(file)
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


def load_expert(spec: Any, env: gym.Env) -> Predictor:
    """Resolve ``spec`` (see the module docstring) for ``env``."""
    if not isinstance(spec, (str, Path)):
        if hasattr(spec, "predict"):
            return spec
        raise TypeError(f"an expert must be a string spec or have `predict`, got {type(spec).__name__}")
    text = str(spec)
    if text == "ik":
        from sb3_demos_envs import IKExpert

        return IKExpert(env)
    if text.endswith(".zip") or Path(text).is_file():
        return ModelExpert.load(text)
    if ":" in text:
        module_name, attr = text.split(":", 1)
        try:
            obj: Any = importlib.import_module(module_name)
            for part in attr.split("."):
                obj = getattr(obj, part)
        except (ImportError, AttributeError) as error:
            raise ValueError(f"cannot import expert {text!r}: {error}") from error
        if isinstance(obj, type) or (callable(obj) and not hasattr(obj, "predict")):
            obj = obj(env)
        if not hasattr(obj, "predict"):
            raise TypeError(f"expert {text!r} resolved to {type(obj).__name__}, which has no `predict`")
        return obj
    raise ValueError(f"unknown expert {text!r}: use 'ik', 'module:attr' or the path of a saved model (.zip)")
