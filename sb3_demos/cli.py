"""The ``sb3-demos`` command.

    sb3-demos collect --env ReacherPenaltySparse-v0 --expert ik --episodes 1000 \\
        --noise-std 0.1 --seed 0 --output demos/reacher_sparse_1000.npz
"""

from __future__ import annotations

import argparse
import json
from typing import Any

from sb3_demos.collection import collect_demos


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
    return parser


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


if __name__ == "__main__":
    main()
