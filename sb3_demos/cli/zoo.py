"""Build an SB3 model from an rl_zoo3 hyperparameter file with rl_zoo3's own code, outside ``rl_zoo3.train``.

``sb3-demos bc`` needs the model ``rl_zoo3.train`` would build (policy class and kwargs,
``lin_`` schedules, action noise, ``env_wrapper``, ``normalize``), without training it. This
module hands the YAML entry to an :class:`rl_zoo3.exp_manager.ExperimentManager` and uses its
reading and preprocessing steps and its ``create_envs``, so a YAML means the same thing here and
in ``rl_zoo3.train``. Where the file has no entry for the env (and no ``default`` entry), the
algorithm's SB3 defaults are used, with ``MultiInputPolicy`` for Dict observations and ``CnnPolicy``
for images (SB3's ``is_image_space``: uint8, channel-first or channel-last).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import tempfile
from pathlib import Path
from typing import Any

from gymnasium import spaces
from stable_baselines3.common.preprocessing import is_image_space
from stable_baselines3.common.base_class import BaseAlgorithm

from sb3_demos.cli.env_ids import import_env_packages
from sb3_demos.hyperparams import get_path

__all__ = ["default_conf_file", "import_env_packages", "make_zoo_model"]


#: the action space of the algorithms that take only one kind (PPO and A2C take every kind)
ACTION_SPACES: dict[str, type[spaces.Space]] = {
    "dqn": spaces.Discrete,
    "qrdqn": spaces.Discrete,
    **{algo: spaces.Box for algo in ("ddpg", "td3", "sac", "tqc", "crossq")},
}


def default_conf_file(algo: str) -> Path | None:
    """The shipped ``{algo}.yml``, or ``None`` if this package ships none for ``algo``.

    :param algo: rl_zoo3 algorithm name
    :return: the installed path, or ``None``
    """
    try:
        return get_path(algo)
    except ValueError:
        return None


def default_policy(observation_space: spaces.Space) -> str:
    """The SB3 policy for an observation space when a YAML has no entry: Dict, image or anything else."""
    if isinstance(observation_space, spaces.Dict):
        return "MultiInputPolicy"
    return "CnnPolicy" if is_image_space(observation_space, check_channels=False) else "MlpPolicy"


def make_zoo_model(
    algo: str,
    env_id: str,
    conf_file: str | Path | None = None,
    env_kwargs: dict[str, Any] | None = None,
    seed: int = 0,
    device: str = "auto",
    verbose: int = 1,
) -> BaseAlgorithm:
    """The untrained model ``python -m rl_zoo3.train --algo ALGO --env ENV_ID --conf-file CONF`` would train.

    :param algo: an rl_zoo3 algorithm name (``td3``, ``sac``, ``tqc``, ``ppo``, ...)
    :param env_id: a registered env id (import its package first, see :func:`import_env_packages`)
    :param conf_file: an rl_zoo3 hyperparameter file (``.yml``, ``.py`` or a module name);
        ``None``: this package's ``{algo}.yml``, or SB3's defaults if it ships none
    :param env_kwargs: keyword arguments of the env (as rl_zoo3's ``--env-kwargs``)
    :param seed: seed of the model and its env
    :param device: PyTorch device
    :param verbose: 1 prints one line saying where the hyperparameters came from
    :return: the model, with its (vectorised, possibly normalised and wrapped) env
    """
    from rl_zoo3 import ALGOS  # imported here: rl_zoo3's experiment manager imports optuna (~1 s)
    from rl_zoo3.exp_manager import ExperimentManager

    if algo not in ALGOS:
        raise ValueError(f"unknown algorithm {algo!r}; rl_zoo3 knows {', '.join(ALGOS)}")
    import_env_packages((), env_id)
    if conf_file is not None:
        text = str(conf_file)
        if text.endswith((".yml", ".yaml", ".py")) and not Path(text).is_file():
            raise ValueError(f"the hyperparameter file {text} does not exist")
        config: str | None = text
    else:
        shipped = default_conf_file(algo)
        config = None if shipped is None else str(shipped)
    with tempfile.TemporaryDirectory() as log_folder:
        manager = ExperimentManager(
            argparse.Namespace(),
            algo,
            env_id,
            log_folder,
            n_timesteps=1,  # never trained; keeps rl_zoo3 from requiring `n_timesteps`
            env_kwargs=env_kwargs,
            seed=seed,
            config=config or "",
            device=device,
            verbose=0,
        )
        entry = None
        if config is not None:
            quiet = io.StringIO()
            try:
                with contextlib.redirect_stdout(quiet):
                    entry, _ = manager.read_hyperparameters()
            except ValueError as error:
                if "Hyperparameters not found" not in str(error):
                    raise
        if entry is None:
            probe = manager.create_envs(1, no_log=True)
            policy = default_policy(probe.observation_space)
            probe.close()
            entry = {"policy": policy, "n_timesteps": 0}
            missing = f"no entry for {env_id} in {config}" if config else f"no shipped {algo}.yml"
            source = f"{missing}: {algo.upper()} with SB3's defaults and {policy}"
        else:
            source = f"hyperparameters of {env_id} from {config}"
        hyperparams, manager.env_wrapper, _, manager.vec_env_wrapper = manager._preprocess_hyperparams(entry)
        env = manager.create_envs(manager.n_envs, no_log=True)
        accepted = ACTION_SPACES.get(algo)
        if accepted is not None and not isinstance(env.action_space, accepted):
            env.close()
            raise ValueError(
                f"--algo {algo}: {algo.upper()} takes {accepted.__name__} actions; {env_id} has {env.action_space}"
            )
        hyperparams = manager._preprocess_action_noise(hyperparams, {}, env)
    if verbose:
        print(source)
    return ALGOS[algo](env=env, seed=seed, device=device, verbose=0, **hyperparams)
