"""The ``sb3-demos`` command: its arguments, checked before any work, and one line for every error.

::

    sb3-demos quickstart                                        # the main job (what `make quickstart` runs)
    sb3-demos collect --env ReacherPenaltySparse-v0 --expert ik --episodes 1000 \\
        --noise-std 0.1 --seed 0 --output demos/reacher_sparse_1000.npz [--n-envs 2] [--only-successful]
    sb3-demos collect ... --output minari:reacher/ik-1000-v0     # a local Minari dataset
    sb3-demos convert demos/reacher_sparse_1000.npz minari:reacher/ik-1000-v0   # either way
    sb3-demos info demos/reacher_sparse_1000.npz                # or minari:<dataset_id>
    sb3-demos bc --algo td3 --env ReacherPenaltySparse-v0 --demos demos/reacher_sparse_1000.npz \\
        --output bc_td3.zip [--conf-file hyperparams/td3.yml]
    sb3-demos dagger --algo td3 --env ReacherPenaltyRandomSparse-v0 --expert ik --demos d50.npz \\
        --output dagger_td3.zip
    sb3-demos tune --algo td3 --env ReacherPenaltySparse-v0 --conf-file hyperparams/td3_ddpgfd.yml
    sb3-demos hyperparams td3_ddpgfd      # prints the installed path of a shipped YAML

``bc`` builds the model ``rl_zoo3.train`` would build from an rl_zoo3 hyperparameter file (this
package's ``{algo}.yml`` by default, the entry of ``--env``; SB3's defaults where there is no
entry, said in one line; see :mod:`sb3_demos.cli.zoo`), clones its actor and saves a normal SB3
model file, which ``python -m rl_zoo3.train -i bc_td3.zip`` continues from; ``dagger`` builds
the same model and trains its actor with DAgger (:mod:`sb3_demos.methods.dagger`). Wherever a file of
demonstrations is read or written, ``minari:<dataset_id>`` names a local Minari dataset
(:mod:`sb3_demos.data.minari_datasets`). ``--gym-packages`` imports the modules that register other
envs' ids, as in rl_zoo3.

This module imports neither torch nor Stable-Baselines3 nor rl_zoo3 (``--help`` answers at once);
the commands (:mod:`sb3_demos.cli.commands`) import them when they run. Bad input (an unknown env id
or keyword, a missing or foreign demonstration file, an existing destination, a value out of
range) ends in one line ``sb3-demos <command>: error: ...`` with exit code 2, before any model is
built; Ctrl-C ends in ``sb3-demos <command>: interrupted`` with exit code 130, leaving no partial
file. ``SB3_DEMOS_DEBUG=1`` shows the traceback instead.
"""

from __future__ import annotations

import argparse
import ast
import json
import os
import sys
from typing import Any, NoReturn

from sb3_demos import __version__

#: the algorithms ``bc`` and ``dagger`` build (rl_zoo3 names)
ALGOS = ("ddpg", "td3", "sac", "tqc", "ppo", "a2c", "dqn")
EXPERTS = (
    "'ik', 'fetch', 'metaworld', 'module:attr' (a class, factory or object with SB3's predict) or a saved SB3 model (.zip)"
)


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors that point to ``--help``."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


class _Formatter(argparse.RawDescriptionHelpFormatter):
    """Every optional flag's help ends with its default (not for switches, required flags or a default of None)."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        text = action.help or ""
        if action.required or action.default in (None, False, argparse.SUPPRESS) or not action.option_strings:
            return text
        return f"{text} (default: %(default)s)"


def _int_at_least(minimum: int) -> Any:
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be an integer >= {minimum}, got {text!r}") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"must be an integer >= {minimum}, got {value}")
        return value

    return parse


def _float_in(low: float, high: float = float("inf")) -> Any:
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be a number in [{low:g}, {high:g}], got {text!r}") from None
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"must be a number in [{low:g}, {high:g}], got {value:g}")
        return value

    return parse


def _json_object(text: str) -> dict[str, Any]:
    try:
        value = json.loads(text)
    except json.JSONDecodeError as error:
        raise argparse.ArgumentTypeError(f"not valid JSON: {error}") from None
    if not isinstance(value, dict):
        raise argparse.ArgumentTypeError("must be a JSON object, e.g. '{\"target\": null}'")
    return value


def _literal(key: str, text: str) -> Any:
    for parse in (json.loads, ast.literal_eval):
        try:
            return parse(text)
        except (ValueError, SyntaxError):
            pass
    raise argparse.ArgumentTypeError(
        f'{key}:{text}: the value is not a Python or JSON literal (quote strings: {key}:"{text}")'
    )


class _EnvKwargs(argparse.Action):
    """``--env-kwargs`` as a JSON object or rl_zoo3's ``key:value`` pairs (values are literals: ``n_substeps:4``)."""

    def __call__(
        self, parser: argparse.ArgumentParser, namespace: argparse.Namespace, values: Any, option: Any = None
    ) -> None:
        merged: dict[str, Any] = {}
        for text in values:
            try:
                if text.lstrip().startswith("{"):
                    merged.update(_json_object(text))
                    continue
                key, sep, value = text.partition(":")
                if not sep or not key:
                    raise argparse.ArgumentTypeError(f"{text!r} is neither a JSON object nor key:value")
                merged[key] = _literal(key, value)
            except argparse.ArgumentTypeError as error:
                parser.error(f"argument {option}: {error}")
        setattr(namespace, self.dest, merged)


def _common(command: argparse.ArgumentParser, env_kwargs: bool = True) -> None:
    if env_kwargs:
        command.add_argument(
            "--env-kwargs", nargs="+", action=_EnvKwargs, default={}, metavar="KWARGS",
            help="keywords for gym.make: a JSON object ('{\"n_substeps\": 4}') or rl_zoo3's key:value pairs",
        )  # fmt: skip
    command.add_argument("--gym-packages", nargs="+", default=[], help="modules that register env ids (as rl_zoo3)")


def _add_collect(commands: Any) -> None:
    collect = commands.add_parser(
        "collect", help="record demonstrations of an expert into a .npz file", formatter_class=_Formatter
    )
    collect.add_argument("--env", required=True, help="Gymnasium env id")
    collect.add_argument("--expert", default="ik", help=EXPERTS)
    collect.add_argument("--episodes", type=_int_at_least(1), default=50, help="episodes to record")
    collect.add_argument("--noise-std", type=_float_in(0.0), default=0.0, help="Gaussian action noise std, normalised units")
    collect.add_argument("--seed", type=int, default=0, help="seeds the first reset and the noise")
    collect.add_argument("--expert-kwargs", type=_json_object, default={}, help="JSON object for the expert's class")
    collect.add_argument("--only-successful", action="store_true", help="keep only episodes that end in success")
    collect.add_argument("--n-envs", type=_int_at_least(1), default=1, help="collection processes, one env each")
    collect.add_argument("--output", required=True, help="the .npz file to write, or minari:<dataset_id>")
    collect.add_argument("--force", action="store_true", help="replace an existing --output")
    collect.add_argument("--no-progress-bar", action="store_true", help="no progress bar (there is none in a log file anyway)")
    _common(collect)


def _add_model_commands(commands: Any) -> None:
    conf = "rl_zoo3 hyperparameter file (.yml, .py or module); default: the shipped {algo}.yml"
    bc = commands.add_parser("bc", help="behaviour-clone the actor of a new SB3 model and save it", formatter_class=_Formatter)
    bc.add_argument("--algo", required=True, choices=ALGOS, help="rl_zoo3 algorithm name")
    bc.add_argument("--env", required=True, help="Gymnasium env id")
    bc.add_argument("--demos", required=True, help="a .npz file from `sb3-demos collect`, or minari:<dataset_id>")
    bc.add_argument("--output", required=True, help="path of the SB3 model file to write (.zip)")
    bc.add_argument("--conf-file", default=None, help=conf)
    bc.add_argument("--epochs", type=_int_at_least(1), default=200, help="BC epochs (at most: early stopping)")
    bc.add_argument("--seed", type=int, default=0, help="seeds the model, its env and the cloning")
    bc.add_argument("--no-progress-bar", action="store_true", help="no progress bar (there is none in a log file anyway)")
    _common(bc)

    dagger = commands.add_parser(
        "dagger", help="train the actor of a new SB3 model with DAgger and save it", formatter_class=_Formatter
    )
    dagger.add_argument("--algo", required=True, choices=ALGOS, help="rl_zoo3 algorithm name")
    dagger.add_argument("--env", required=True, help="Gymnasium env id")
    dagger.add_argument("--expert", default="ik", help=EXPERTS)
    dagger.add_argument("--expert-kwargs", type=_json_object, default={}, help="JSON object for the expert's class")
    dagger.add_argument("--demos", default=None, help="initial demonstrations (.npz or minari:<id>); default: expert episodes")
    dagger.add_argument("--output", required=True, help="path of the SB3 model file to write (.zip)")
    dagger.add_argument("--dataset-output", default=None, help="where to save the aggregated dataset (.npz or minari:<id>)")
    dagger.add_argument("--rounds", type=_int_at_least(0), default=6, help="rounds after the initial cloning")
    dagger.add_argument("--episodes-per-round", type=_int_at_least(1), default=25, help="episodes run and labelled per round")
    dagger.add_argument("--beta", type=_float_in(0.0, 1.0), default=0.5, help="probability of executing the expert's action")
    dagger.add_argument(
        "--noise-std",
        type=_float_in(0.0),
        default=None,
        help="Gaussian noise on the executed actions, normalised units (default: 0.1 on Box actions, none on discrete ones)",
    )
    dagger.add_argument("--relabel-demos", action="store_true", help="replace the initial demos' actions by expert labels")
    dagger.add_argument("--epochs", type=_int_at_least(1), default=200, help="BC epochs per round (at most)")
    dagger.add_argument("--patience", type=_int_at_least(1), default=20, help="BC early-stopping patience")
    dagger.add_argument("--conf-file", default=None, help=conf)
    dagger.add_argument("--seed", type=int, default=0, help="seeds the model, the rollouts and the cloning")
    dagger.add_argument("--no-progress-bar", action="store_true", help="no progress bar (there is none in a log file anyway)")
    _common(dagger)


def _add_tune(commands: Any) -> None:
    tune = commands.add_parser(
        "tune", help="rl_zoo3's Optuna optimisation with the demonstration knobs added", formatter_class=_Formatter
    )
    tune.add_argument("--algo", required=True, help="rl_zoo3 algorithm name")
    tune.add_argument("--env", required=True, help="Gymnasium env id")
    tune.add_argument("--conf-file", default=None, help="rl_zoo3 hyperparameter file; default: the shipped {algo}.yml")
    tune.add_argument(
        "-n", "--n-timesteps", type=_int_at_least(0), default=0, help="steps per trial (0: the YAML's n_timesteps)"
    )
    tune.add_argument("--n-trials", type=_int_at_least(1), default=10, help="trials of this worker")
    tune.add_argument(
        "--max-total-trials", type=_int_at_least(1), default=None, help="stop when the study has this many (all workers)"
    )
    tune.add_argument("--n-jobs", type=_int_at_least(1), default=1, help="trials run in parallel threads by this worker")
    tune.add_argument("--sampler", choices=["random", "tpe", "auto"], default="tpe", help="rl_zoo3's (auto: optunahub)")
    tune.add_argument("--pruner", choices=["halving", "median", "none"], default="median", help="rl_zoo3's pruner")
    tune.add_argument("--n-startup-trials", type=_int_at_least(0), default=0, help="trials before the sampler and pruner act")
    tune.add_argument("--n-evaluations", type=_int_at_least(1), default=2, help="evaluations per trial (for the pruner)")
    tune.add_argument("--eval-episodes", type=_int_at_least(1), default=5, help="episodes per evaluation")
    tune.add_argument("--storage", default=None, help="sqlite:///study.db, postgresql://..., or a journal file *.log")
    tune.add_argument("--study-name", default=None, help="needed with --storage: workers sharing it share the trials")
    tune.add_argument("--knob", nargs="*", default=[], help="name=value | name=low:high | name=off (sb3_demos.cli.tuning)")
    tune.add_argument(
        "--fix", nargs="*", default=[], help="name=value: an rl_zoo3 sampler parameter held fixed (e.g. one_minus_gamma=0.1)"
    )
    tune.add_argument("--log-folder", default="logs", help="rl_zoo3's log folder")
    tune.add_argument("--seed", type=int, default=0, help="seeds the sampler")
    _common(tune, env_kwargs=False)


def build_parser() -> argparse.ArgumentParser:
    """The ``sb3-demos`` parser with all its commands."""
    parser = _Parser(prog="sb3-demos", description="Learning from demonstrations for Stable-Baselines3")
    parser.add_argument("--version", action="version", version=f"sb3-demos {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    quickstart = commands.add_parser(
        "quickstart", help="the main job: TD3 + demo buffer on ReacherPenaltySparse-v0 against the IK expert", add_help=False
    )
    quickstart.add_argument("arguments", nargs=argparse.REMAINDER, help="see sb3-demos quickstart --help")
    _add_collect(commands)
    convert = commands.add_parser(
        "convert", help="convert demonstrations between .npz and minari:<dataset_id>", formatter_class=_Formatter
    )
    convert.add_argument("source", help="a .npz file or minari:<dataset_id>")
    convert.add_argument("destination", help="a .npz file or minari:<dataset_id> (must not exist, unless --force for a .npz)")
    convert.add_argument("--force", action="store_true", help="replace an existing .npz destination")
    _common(convert, env_kwargs=False)
    info = commands.add_parser("info", help="describe a demonstration file or minari:<dataset_id>", formatter_class=_Formatter)
    info.add_argument("demos", help="a .npz file or minari:<dataset_id>")
    _add_model_commands(commands)
    _add_tune(commands)
    shipped = commands.add_parser("hyperparams", help="print the installed path of a shipped rl_zoo3 YAML (or list them)")
    shipped.add_argument("name", nargs="?", help="e.g. td3_ddpgfd; without it, list the shipped names")
    return parser


def main(argv: list[str] | None = None) -> None:
    parser = build_parser()
    arguments = sys.argv[1:] if argv is None else argv
    if arguments[:1] == ["quickstart"]:  # its own parser: everything after the name is its
        args = argparse.Namespace(command="quickstart", arguments=arguments[1:])
    else:
        args = parser.parse_args(arguments)
    from sb3_demos.cli import commands

    try:
        getattr(commands, args.command)(args)
    except KeyboardInterrupt:
        sys.stderr.write(f"sb3-demos {args.command}: interrupted\n")
        raise SystemExit(130) from None
    except (ValueError, TypeError, FileNotFoundError, FileExistsError) as error:
        if os.environ.get("SB3_DEMOS_DEBUG"):
            raise
        parser.exit(2, f"sb3-demos {args.command}: error: {error}\n")


if __name__ == "__main__":
    main()
