"""The ``sb3-demos`` command.

    sb3-demos collect --env ReacherPenaltySparse-v0 --expert ik --episodes 1000 \\
        --noise-std 0.1 --seed 0 --output demos/reacher_sparse_1000.npz
    sb3-demos bc --algo td3 --env ReacherPenaltySparse-v0 --demos demos/reacher_sparse_1000.npz \\
        --output bc_td3.zip [--conf-file hyperparams/td3.yml]
    sb3-demos hyperparams td3_ddpgfd      # prints the installed path of a shipped YAML

``bc`` builds the model ``rl_zoo3.train`` would build from an rl_zoo3 hyperparameter file (this
package's ``{algo}.yml`` by default, the entry of ``--env``; SB3's defaults where there is no
entry, said in one line; see :mod:`sb3_demos.zoo`), clones its actor and saves a normal SB3
model file, which ``python -m rl_zoo3.train -i bc_td3.zip`` continues from. ``--gym-packages``
imports the modules that register other envs' ids, as in rl_zoo3.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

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
    collect.add_argument("--gym-packages", nargs="+", default=[], help="modules that register env ids (as rl_zoo3)")
    collect.add_argument("--no-progress-bar", action="store_true")

    bc = commands.add_parser("bc", help="behaviour-clone the actor of a new SB3 model and save it")
    bc.add_argument("--algo", required=True, choices=ALGOS, help="rl_zoo3 algorithm name")
    bc.add_argument("--env", required=True, help="Gymnasium env id")
    bc.add_argument("--demos", required=True, help="a .npz file from `sb3-demos collect`")
    bc.add_argument("--output", required=True, help="path of the SB3 model file to write (.zip)")
    bc.add_argument(
        "--conf-file", default=None, help="rl_zoo3 hyperparameter file (.yml, .py or module); default: the shipped {algo}.yml"
    )
    bc.add_argument("--epochs", type=int, default=200)
    bc.add_argument("--seed", type=int, default=0)
    bc.add_argument("--env-kwargs", type=_json_object, default={}, help="JSON object passed to gym.make")
    bc.add_argument("--gym-packages", nargs="+", default=[], help="modules that register env ids (as rl_zoo3)")
    bc.add_argument("--no-progress-bar", action="store_true")

    shipped = commands.add_parser("hyperparams", help="print the installed path of a shipped rl_zoo3 YAML (or list them)")
    shipped.add_argument("name", nargs="?", help="e.g. td3_ddpgfd; without it, list the shipped names")
    return parser


def main(argv: list[str] | None = None) -> None:
    parser = _build_parser()
    args = parser.parse_args(argv)
    try:
        if args.command == "collect":
            _collect(args)
        elif args.command == "bc":
            _bc(args)
        elif args.command == "hyperparams":
            _hyperparams(args)
    except ValueError as error:
        parser.exit(2, f"sb3-demos {args.command}: error: {error}\n")


def _collect(args: argparse.Namespace) -> None:
    from sb3_demos.collection import collect_demos
    from sb3_demos.zoo import import_env_packages

    if not args.output.endswith(".npz"):
        raise ValueError(f"--output must end with .npz, got {args.output}")
    import_env_packages(args.gym_packages, args.env)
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


def _bc(args: argparse.Namespace) -> None:
    from sb3_demos.bc import behaviour_clone
    from sb3_demos.zoo import import_env_packages, make_zoo_model

    if not args.output.endswith(".zip"):
        raise ValueError(f"--output must end with .zip, got {args.output}")
    import_env_packages(args.gym_packages, args.env)
    model = make_zoo_model(args.algo, args.env, args.conf_file, env_kwargs=args.env_kwargs, seed=args.seed)
    behaviour_clone(model, args.demos, n_epochs=args.epochs, seed=args.seed, progress_bar=not args.no_progress_bar)
    model.save(args.output)
    print(f"saved the behaviour-cloned {args.algo} model to {args.output}")
    vec_normalize = model.get_vec_normalize_env()
    if vec_normalize is not None:  # where `rl_zoo3.train -i` and `enjoy` look for it
        path = Path(args.output).parent / args.env.split(":")[-1] / "vecnormalize.pkl"
        path.parent.mkdir(parents=True, exist_ok=True)
        vec_normalize.save(str(path))
        print(f"saved its VecNormalize statistics (initialised from the demonstrations) to {path}")


def _hyperparams(args: argparse.Namespace) -> None:
    from sb3_demos.hyperparams import get_path, names

    if args.name is None:
        print("\n".join(names()))
    else:
        print(get_path(args.name))


if __name__ == "__main__":
    main()
