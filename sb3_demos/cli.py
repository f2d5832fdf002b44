"""The ``sb3-demos`` command.

    sb3-demos collect --env ReacherPenaltySparse-v0 --expert ik --episodes 1000 \\
        --noise-std 0.1 --seed 0 --output demos/reacher_sparse_1000.npz
    sb3-demos bc --algo td3 --env ReacherPenaltySparse-v0 --demos demos/reacher_sparse_1000.npz \\
        --output bc_td3.zip [--conf-file hyperparams/td3.yml]

``bc`` builds the model with the hyperparameters of an rl_zoo3 YAML (``hyperparams/{algo}.yml``
by default, the entry of ``--env``), clones its actor and saves a normal SB3 model file, which
``python -m rl_zoo3.train -i bc_td3.zip`` continues from.
"""

from __future__ import annotations

import argparse
import json
from typing import Any

from sb3_demos.collection import collect_demos

ALGOS = ("ddpg", "td3", "sac", "ppo", "a2c")


def _json_object(text: str) -> dict[str, Any]:
    try:
        value = json.loads(text)
    except json.JSONDecodeError as error:
        raise argparse.ArgumentTypeError(f"not valid JSON: {error}") from error
    if not isinstance(value, dict):
        raise argparse.ArgumentTypeError("must be a JSON object, e.g. '{\"target\": null}'")
    return value


def _build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="sb3-demos", description="Learning from demonstrations for Stable-Baselines3")
    commands = parser.add_subparsers(dest="command", required=True)
    collect = commands.add_parser("collect", help="record demonstrations of an expert into a .npz file")
    collect.add_argument("--env", required=True, help="Gymnasium env id")
    collect.add_argument("--expert", default="ik", help="'ik', 'module:attr' or a saved SB3 model (.zip)")
    collect.add_argument("--episodes", type=int, default=50)
    collect.add_argument("--noise-std", type=float, default=0.0, help="Gaussian action noise std, normalised units")
    collect.add_argument("--seed", type=int, default=0)
    collect.add_argument("--env-kwargs", type=_json_object, default={}, help="JSON object passed to gym.make")
    collect.add_argument("--output", required=True, help="path of the .npz file to write")
    collect.add_argument("--no-progress-bar", action="store_true")

    bc = commands.add_parser("bc", help="behaviour-clone the actor of a new SB3 model and save it")
    bc.add_argument("--algo", required=True, choices=ALGOS)
    bc.add_argument("--env", required=True, help="Gymnasium env id")
    bc.add_argument("--demos", required=True, help="a .npz file from `sb3-demos collect`")
    bc.add_argument("--output", required=True, help="path of the SB3 model file to write (.zip)")
    bc.add_argument("--conf-file", default=None, help="rl_zoo3 YAML with the model's hyperparameters")
    bc.add_argument("--epochs", type=int, default=200)
    bc.add_argument("--seed", type=int, default=0)
    bc.add_argument("--env-kwargs", type=_json_object, default={}, help="JSON object passed to gym.make")
    bc.add_argument("--no-progress-bar", action="store_true")
    return parser


def _model_kwargs(algo: str, env_id: str, conf_file: str | None) -> dict[str, Any]:
    """Constructor arguments from an rl_zoo3 YAML entry (only those the algorithm's constructor takes)."""
    from pathlib import Path

    import yaml
    from rl_zoo3.utils import get_class_by_name  # noqa: F401  (used by eval'd strings)
    from torch import nn  # noqa: F401  (used by eval'd policy_kwargs strings)

    path = Path(conf_file) if conf_file else Path(__file__).resolve().parents[1] / "hyperparams" / f"{algo}.yml"
    if not path.is_file():
        return {"policy": "MlpPolicy"}
    entries = yaml.safe_load(path.read_text())
    if env_id not in entries:
        raise SystemExit(f"sb3-demos bc: {path} has no entry for {env_id}")
    zoo_only = {"n_timesteps", "normalize", "noise_type", "noise_std", "env_wrapper", "callback", "frame_stack", "n_envs"}
    unsupported = zoo_only & set(entries[env_id]) - {"n_timesteps", "noise_type", "noise_std"}
    if unsupported:
        raise SystemExit(f"sb3-demos bc: {sorted(unsupported)} in {path} need rl_zoo3; clone inside a run with BCCallback")
    kwargs = {k: v for k, v in entries[env_id].items() if k not in zoo_only}
    for key in ("policy_kwargs", "replay_buffer_class", "replay_buffer_kwargs"):
        if isinstance(kwargs.get(key), str):
            kwargs[key] = eval(kwargs[key])  # same convention as rl_zoo3's exp_manager
    return kwargs


def main(argv: list[str] | None = None) -> None:
    args = _build_parser().parse_args(argv)
    if args.command == "collect":
        if not args.output.endswith(".npz"):
            raise SystemExit(f"sb3-demos collect: --output must end with .npz, got {args.output}")
        dataset = collect_demos(
            args.env,
            expert=args.expert,
            n_episodes=args.episodes,
            noise_std=args.noise_std,
            seed=args.seed,
            env_kwargs=args.env_kwargs,
            progress_bar=not args.no_progress_bar,
        )
        print(f"saved {len(dataset)} transitions to {dataset.save(args.output)}")
    elif args.command == "bc":
        _bc(args)


def _bc(args: argparse.Namespace) -> None:
    import gymnasium as gym
    from rl_zoo3 import ALGOS as ZOO_ALGOS

    from sb3_demos.bc import behaviour_clone
    from sb3_demos.collection import _import_env_packages

    if not args.output.endswith(".zip"):
        raise SystemExit(f"sb3-demos bc: --output must end with .zip, got {args.output}")
    _import_env_packages(args.env)
    kwargs = _model_kwargs(args.algo, args.env, args.conf_file)
    policy = kwargs.pop("policy", "MlpPolicy")
    model = ZOO_ALGOS[args.algo](policy, gym.make(args.env, **args.env_kwargs), seed=args.seed, **kwargs)
    behaviour_clone(model, args.demos, n_epochs=args.epochs, seed=args.seed, progress_bar=not args.no_progress_bar)
    model.save(args.output)
    print(f"saved the behaviour-cloned {args.algo} model to {args.output}")


if __name__ == "__main__":
    main()
