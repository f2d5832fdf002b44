"""The ``sb3-demos`` command.

    sb3-demos collect --env ReacherPenaltySparse-v0 --expert ik --episodes 1000 \\
        --noise-std 0.1 --seed 0 --output demos/reacher_sparse_1000.npz [--n-envs 2] [--only-successful]
    sb3-demos collect ... --output minari:reacher/ik-1000-v0     # a local Minari dataset
    sb3-demos convert demos/reacher_sparse_1000.npz minari:reacher/ik-1000-v0   # either way
    sb3-demos info demos/reacher_sparse_1000.npz                # or minari:<dataset_id>
    sb3-demos bc --algo td3 --env ReacherPenaltySparse-v0 --demos demos/reacher_sparse_1000.npz \\
        --output bc_td3.zip [--conf-file hyperparams/td3.yml]
    sb3-demos dagger --algo td3 --env ReacherPenaltyRandomSparse-v0 --expert ik --demos d50.npz \\
        --output dagger_td3.zip
    sb3-demos hyperparams td3_ddpgfd      # prints the installed path of a shipped YAML

``bc`` builds the model ``rl_zoo3.train`` would build from an rl_zoo3 hyperparameter file (this
package's ``{algo}.yml`` by default, the entry of ``--env``; SB3's defaults where there is no
entry, said in one line; see :mod:`sb3_demos.zoo`), clones its actor and saves a normal SB3
model file, which ``python -m rl_zoo3.train -i bc_td3.zip`` continues from; ``dagger`` builds
the same model and trains its actor with DAgger (:mod:`sb3_demos.dagger`). Wherever a file of
demonstrations is read or written, ``minari:<dataset_id>`` names a local Minari dataset
(:mod:`sb3_demos.minari_datasets`). ``--gym-packages``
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
    collect.add_argument("--expert-kwargs", type=_json_object, default={}, help="JSON object for the expert's class")
    collect.add_argument("--only-successful", action="store_true", help="keep only episodes that end in success")
    collect.add_argument("--n-envs", type=int, default=1, help="collection processes, one env each")
    collect.add_argument("--output", required=True, help="the .npz file to write, or minari:<dataset_id>")
    collect.add_argument("--gym-packages", nargs="+", default=[], help="modules that register env ids (as rl_zoo3)")
    collect.add_argument("--no-progress-bar", action="store_true")

    convert = commands.add_parser("convert", help="convert demonstrations between a .npz file and minari:<dataset_id>")
    convert.add_argument("source", help="a .npz file or minari:<dataset_id>")
    convert.add_argument("destination", help="a .npz file or minari:<dataset_id> (must not exist)")
    convert.add_argument("--gym-packages", nargs="+", default=[], help="modules that register env ids (as rl_zoo3)")

    info = commands.add_parser("info", help="describe a demonstration file or minari:<dataset_id>")
    info.add_argument("demos", help="a .npz file or minari:<dataset_id>")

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

    dagger = commands.add_parser("dagger", help="train the actor of a new SB3 model with DAgger and save it")
    dagger.add_argument("--algo", required=True, choices=ALGOS, help="rl_zoo3 algorithm name")
    dagger.add_argument("--env", required=True, help="Gymnasium env id")
    dagger.add_argument("--expert", default="ik", help="'ik', 'fetch', 'module:attr' or a saved SB3 model (.zip)")
    dagger.add_argument("--expert-kwargs", type=_json_object, default={}, help="JSON object for the expert's class")
    dagger.add_argument("--demos", default=None, help="initial demonstrations (.npz or minari:<id>); default: expert episodes")
    dagger.add_argument("--output", required=True, help="path of the SB3 model file to write (.zip)")
    dagger.add_argument("--dataset-output", default=None, help="where to save the aggregated dataset (.npz or minari:<id>)")
    dagger.add_argument("--rounds", type=int, default=6, help="rounds after the initial cloning")
    dagger.add_argument("--episodes-per-round", type=int, default=25)
    dagger.add_argument("--beta", type=float, default=0.5, help="probability of executing the expert's action")
    dagger.add_argument("--noise-std", type=float, default=0.1, help="noise on the executed actions, normalised units")
    dagger.add_argument("--relabel-demos", action="store_true", help="replace the initial demos' actions by expert labels")
    dagger.add_argument("--epochs", type=int, default=200, help="BC epochs per round (at most)")
    dagger.add_argument("--patience", type=int, default=20, help="BC early-stopping patience")
    dagger.add_argument(
        "--conf-file", default=None, help="rl_zoo3 hyperparameter file (.yml, .py or module); default: the shipped {algo}.yml"
    )
    dagger.add_argument("--seed", type=int, default=0)
    dagger.add_argument("--env-kwargs", type=_json_object, default={}, help="JSON object passed to gym.make")
    dagger.add_argument("--gym-packages", nargs="+", default=[], help="modules that register env ids (as rl_zoo3)")
    dagger.add_argument("--no-progress-bar", action="store_true")

    tune = commands.add_parser("tune", help="rl_zoo3's Optuna optimisation with the demonstration knobs added")
    tune.add_argument("--algo", required=True, help="rl_zoo3 algorithm name")
    tune.add_argument("--env", required=True, help="Gymnasium env id")
    tune.add_argument("--conf-file", default=None, help="rl_zoo3 hyperparameter file; default: the shipped {algo}.yml")
    tune.add_argument("-n", "--n-timesteps", type=int, default=0, help="steps per trial (0: the YAML's n_timesteps)")
    tune.add_argument("--n-trials", type=int, default=10, help="trials of this worker")
    tune.add_argument("--max-total-trials", type=int, default=None, help="stop when the study has this many (all workers)")
    tune.add_argument("--n-jobs", type=int, default=1, help="trials run in parallel threads by this worker")
    tune.add_argument("--sampler", choices=["random", "tpe", "auto"], default="tpe", help="rl_zoo3's (auto: optunahub)")
    tune.add_argument("--pruner", choices=["halving", "median", "none"], default="median")
    tune.add_argument("--n-startup-trials", type=int, default=0)
    tune.add_argument("--n-evaluations", type=int, default=2, help="evaluations per trial (for the pruner)")
    tune.add_argument("--eval-episodes", type=int, default=5)
    tune.add_argument("--storage", default=None, help="sqlite:///study.db, postgresql://..., or a journal file *.log")
    tune.add_argument("--study-name", default=None, help="needed with --storage: workers sharing it share the trials")
    tune.add_argument("--knob", nargs="*", default=[], help="name=value | name=low:high | name=off (sb3_demos.tuning)")
    tune.add_argument(
        "--fix", nargs="*", default=[], help="name=value: an rl_zoo3 sampler parameter held fixed (e.g. one_minus_gamma=0.1)"
    )
    tune.add_argument("--log-folder", default="logs")
    tune.add_argument("--seed", type=int, default=0)
    tune.add_argument("--gym-packages", nargs="+", default=[], help="modules that register env ids (as rl_zoo3)")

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
        elif args.command == "convert":
            _convert(args)
        elif args.command == "info":
            _info(args)
        elif args.command == "dagger":
            _dagger(args)
        elif args.command == "tune":
            _tune(args)
        elif args.command == "hyperparams":
            _hyperparams(args)
    except (ValueError, FileNotFoundError) as error:
        parser.exit(2, f"sb3-demos {args.command}: error: {error}\n")


def _collect(args: argparse.Namespace) -> None:
    from sb3_demos.collection import collect_demos
    from sb3_demos.recipes import save_demos

    _check_destination(args.output)
    dataset = collect_demos(
        args.env,
        expert=args.expert,
        n_episodes=args.episodes,
        noise_std=args.noise_std,
        seed=args.seed,
        env_kwargs=args.env_kwargs,
        expert_kwargs=args.expert_kwargs or None,
        only_successful=args.only_successful,
        n_envs=args.n_envs,
        gym_packages=args.gym_packages,
        progress_bar=not args.no_progress_bar,
    )
    print(f"saved {len(dataset)} transitions to {save_demos(dataset, args.output)}")


def _check_destination(destination: str) -> None:
    """A bad destination fails before any work: a .npz path, or a Minari id that does not exist yet."""
    from sb3_demos import minari_datasets

    if minari_datasets.is_minari(destination):
        from minari.dataset.minari_dataset import parse_dataset_id

        dataset_id = minari_datasets.dataset_id_of(destination)
        parse_dataset_id(dataset_id)
        if minari_datasets.dataset_path(dataset_id).exists():
            raise ValueError(f"Minari dataset {dataset_id!r} already exists at {minari_datasets.dataset_path(dataset_id)}")
    elif not destination.endswith(".npz"):
        raise ValueError(f"the destination must end with .npz or be minari:<dataset_id>, got {destination}")


def _convert(args: argparse.Namespace) -> None:
    from sb3_demos.recipes import load_demos, save_demos
    from sb3_demos.zoo import import_env_packages

    _check_destination(args.destination)
    dataset = load_demos(args.source)
    import_env_packages(args.gym_packages, dataset.metadata.get("env_id"))
    print(f"converted {dataset.n_episodes} episodes ({len(dataset)} transitions) to {save_demos(dataset, args.destination)}")


def _info(args: argparse.Namespace) -> None:
    from sb3_demos.info import describe
    from sb3_demos.recipes import load_demos

    print(describe(load_demos(args.demos), args.demos))


def _dagger(args: argparse.Namespace) -> None:
    from sb3_demos.dagger import dagger
    from sb3_demos.zoo import import_env_packages, make_zoo_model

    if not args.output.endswith(".zip"):
        raise ValueError(f"--output must end with .zip, got {args.output}")
    if args.dataset_output is not None:
        _check_destination(args.dataset_output)
    import_env_packages(args.gym_packages, args.env)
    model = make_zoo_model(args.algo, args.env, args.conf_file, env_kwargs=args.env_kwargs, seed=args.seed)
    result = dagger(
        model,
        args.expert,
        demos=args.demos,
        n_rounds=args.rounds,
        n_episodes_per_round=args.episodes_per_round,
        beta=args.beta,
        noise_std=args.noise_std,
        expert_kwargs=args.expert_kwargs or None,
        relabel_demos=args.relabel_demos,
        bc_kwargs={"n_epochs": args.epochs, "patience": args.patience},
        dataset_path=args.dataset_output,
        seed=args.seed,
        progress_bar=not args.no_progress_bar,
    )
    model.save(args.output)
    print(f"saved the DAgger-trained {args.algo} model ({result.n_expert_episodes} expert-labelled episodes) to {args.output}")
    _save_vec_normalize(model, args.output, args.env)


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
    _save_vec_normalize(model, args.output, args.env)


def _save_vec_normalize(model: Any, output: str, env_id: str) -> None:
    vec_normalize = model.get_vec_normalize_env()
    if vec_normalize is not None:  # where `rl_zoo3.train -i` and `enjoy` look for it
        path = Path(output).parent / env_id.split(":")[-1] / "vecnormalize.pkl"
        path.parent.mkdir(parents=True, exist_ok=True)
        vec_normalize.save(str(path))
        print(f"saved its VecNormalize statistics (initialised from the demonstrations) to {path}")


def _tune(args: argparse.Namespace) -> None:
    from sb3_demos.tuning import DemoExperimentManager, check_storage, parse_fixed_param, parse_knob
    from sb3_demos.zoo import default_conf_file, import_env_packages

    knobs = dict(parse_knob(text) for text in args.knob)
    fixed = dict(parse_fixed_param(text) for text in args.fix)
    if args.storage is not None:
        if args.study_name is None:
            raise ValueError("--storage needs --study-name (the workers that share it share the study)")
        check_storage(args.storage)
    import_env_packages(args.gym_packages, args.env)
    config = args.conf_file if args.conf_file is not None else default_conf_file(args.algo)
    if config is None:
        raise ValueError(f"no shipped {args.algo}.yml: give --conf-file")
    if str(config).endswith((".yml", ".yaml")) and not Path(config).is_file():
        raise ValueError(f"the hyperparameter file {config} does not exist")
    manager = DemoExperimentManager(
        args,
        args.algo,
        args.env,
        args.log_folder,
        n_timesteps=args.n_timesteps,
        n_eval_episodes=args.eval_episodes,
        optimize_hyperparameters=True,
        storage=args.storage,
        study_name=args.study_name,
        n_trials=args.n_trials,
        max_total_trials=args.max_total_trials,
        n_jobs=args.n_jobs,
        sampler=args.sampler,
        pruner=args.pruner,
        n_startup_trials=args.n_startup_trials,
        n_evaluations=args.n_evaluations,
        seed=args.seed,
        config=str(config),
        no_optim_plots=True,
        knobs=knobs,
        fixed_params=fixed,
    )
    manager.setup_experiment()  # reads the YAML and checks the knobs; no model when optimising
    manager.check_fixed_params()
    if manager.fixed_params:
        print(f"fixed sampler parameters: {manager.fixed_params}")
    print(f"demonstration knobs: {manager.search_space or 'none (the entry uses no demonstration method)'}")
    manager.hyperparameters_optimization()


def _hyperparams(args: argparse.Namespace) -> None:
    from sb3_demos.hyperparams import get_path, names

    if args.name is None:
        print("\n".join(names()))
    else:
        print(get_path(args.name))


if __name__ == "__main__":
    main()
