"""What each ``sb3-demos`` command does (:mod:`sb3_demos.cli` parses the arguments and reports the errors).

Every command checks its input before it builds anything (env ids and keywords with
:mod:`sb3_demos.cli.env_ids`, demonstration files by loading them, destinations by looking), so a
bad argument costs a fraction of a second and leaves nothing behind.
"""

from __future__ import annotations

import argparse
import contextlib
import shutil
import signal
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from sb3_demos.cli.env_ids import check_env_kwargs, env_spec


def quickstart(args: argparse.Namespace) -> None:
    from sb3_demos.cli.quickstart import main

    main(args.arguments)


def check_destination(destination: str, force: bool = False, flag: str = "--output") -> None:
    """A bad destination fails before any work: a new ``.npz`` path (or ``force``), or a Minari id not taken yet.

    :param destination: where the demonstrations go
    :param force: an existing ``.npz`` may be replaced
    :param flag: the argument's name, for the message
    """
    from sb3_demos.data import minari_datasets

    if minari_datasets.is_minari(destination):
        from minari.dataset.minari_dataset import parse_dataset_id

        dataset_id = minari_datasets.dataset_id_of(destination)
        parse_dataset_id(dataset_id)
        if minari_datasets.dataset_path(dataset_id).exists():
            raise ValueError(
                f"{flag}: Minari dataset {dataset_id!r} already exists at {minari_datasets.dataset_path(dataset_id)}"
            )
    elif not destination.endswith(".npz"):
        raise ValueError(f"{flag} must end with .npz or be minari:<dataset_id>, got {destination}")
    elif Path(destination).exists() and not force:
        raise FileExistsError(f"{flag}: {destination} already exists; add --force to replace it")


def _check_model_output(output: str) -> None:
    if not output.endswith(".zip"):
        raise ValueError(f"--output must end with .zip, got {output}")


def _read_demos(spec: str, env_id: str | None = None) -> Any:
    """The demonstrations of ``--demos``, loaded (and checked against ``env_id``) before any model is built."""
    from sb3_demos.data import minari_datasets
    from sb3_demos.data.recipes import load_demos  # numpy and gymnasium only: a bad file costs no torch import

    if not minari_datasets.is_minari(spec) and not Path(spec).is_file():
        raise FileNotFoundError(f"--demos: no demonstration file at {spec}; make one with `sb3-demos collect`")
    dataset = load_demos(spec)
    if env_id is not None:
        dataset.check_env_id(env_id, spec)
    return dataset


def collect(args: argparse.Namespace) -> None:
    from sb3_demos.data.collection import collect_demos
    from sb3_demos.data.recipes import save_demos

    check_destination(args.output, args.force)
    check_env_kwargs(args.env, args.env_kwargs, args.gym_packages)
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


def convert(args: argparse.Namespace) -> None:
    from sb3_demos.cli.env_ids import import_env_packages
    from sb3_demos.data.recipes import load_demos, save_demos

    check_destination(args.destination, args.force, flag="the destination")
    dataset = load_demos(args.source)
    import_env_packages(args.gym_packages, dataset.metadata.get("env_id"))
    print(f"converted {dataset.n_episodes} episodes ({len(dataset)} transitions) to {save_demos(dataset, args.destination)}")


def info(args: argparse.Namespace) -> None:
    from sb3_demos.data.info import describe
    from sb3_demos.data.recipes import load_demos

    print(describe(load_demos(args.demos), args.demos))


def bc(args: argparse.Namespace) -> None:
    _check_model_output(args.output)
    check_env_kwargs(args.env, args.env_kwargs, args.gym_packages)
    dataset = _read_demos(args.demos, args.env)
    from sb3_demos.methods.bc import behaviour_clone
    from sb3_demos.cli.zoo import make_zoo_model

    model = make_zoo_model(args.algo, args.env, args.conf_file, env_kwargs=args.env_kwargs, seed=args.seed)
    behaviour_clone(model, dataset, n_epochs=args.epochs, seed=args.seed, progress_bar=not args.no_progress_bar)
    model.save(args.output)
    print(f"saved the behaviour-cloned {args.algo} model to {args.output}")
    _save_vec_normalize(model, args.output, args.env)


def dagger(args: argparse.Namespace) -> None:
    _check_model_output(args.output)
    if args.dataset_output is not None:
        check_destination(args.dataset_output, flag="--dataset-output")
    check_env_kwargs(args.env, args.env_kwargs, args.gym_packages)
    demos = _read_demos(args.demos, args.env) if args.demos is not None else None
    from sb3_demos.methods.dagger import dagger as run_dagger
    from sb3_demos.cli.zoo import make_zoo_model

    model = make_zoo_model(args.algo, args.env, args.conf_file, env_kwargs=args.env_kwargs, seed=args.seed)
    result = run_dagger(
        model,
        args.expert,
        demos=demos,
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


def _save_vec_normalize(model: Any, output: str, env_id: str) -> None:
    vec_normalize = model.get_vec_normalize_env()
    if vec_normalize is not None:  # where `rl_zoo3.train -i` and `enjoy` look for it
        path = Path(output).parent / env_id.split(":")[-1] / "vecnormalize.pkl"
        path.parent.mkdir(parents=True, exist_ok=True)
        vec_normalize.save(str(path))
        print(f"saved its VecNormalize statistics (initialised from the demonstrations) to {path}")


@contextlib.contextmanager
def _removed_on_error(folders: list[Path]) -> Iterator[None]:
    """Folders that do not exist yet are removed again if the block fails (nothing left behind by a rejected run)."""
    new = [folder for folder in folders if not folder.exists()]
    try:
        yield
    except BaseException:
        for folder in new:
            shutil.rmtree(folder, ignore_errors=True)
        raise


def tune(args: argparse.Namespace) -> None:
    from rl_zoo3 import ALGOS

    from sb3_demos.cli.knobs import parse_knob
    from sb3_demos.cli.tuning import DemoExperimentManager, check_storage, parse_fixed_param
    from sb3_demos.cli.zoo import default_conf_file

    if args.algo not in ALGOS:
        raise ValueError(f"--algo: unknown algorithm {args.algo!r}; rl_zoo3 knows {', '.join(ALGOS)}")
    knobs = dict(parse_knob(text) for text in args.knob)
    fixed = dict(parse_fixed_param(text) for text in args.fix)
    if args.storage is not None and args.study_name is None:
        raise ValueError("--storage needs --study-name (the workers that share it share the study)")
    env_spec(args.env, args.gym_packages)
    config = args.conf_file if args.conf_file is not None else default_conf_file(args.algo)
    if config is None:
        raise ValueError(f"no shipped {args.algo}.yml: give --conf-file")
    if str(config).endswith((".yml", ".yaml")) and not Path(config).is_file():
        raise ValueError(f"--conf-file: the hyperparameter file {config} does not exist")
    log_folder = Path(args.log_folder)
    with _removed_on_error([log_folder, log_folder / args.algo]):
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
        if args.storage is not None:
            check_storage(args.storage)  # after every other check: a rejected run creates no database
    if manager.fixed_params:
        print(f"fixed sampler parameters: {manager.fixed_params}")
    print(f"demonstration knobs: {manager.search_space or 'none (the entry uses no demonstration method)'}")
    interrupted: list[bool] = []
    previous = signal.getsignal(signal.SIGINT)

    def on_interrupt(number: int, frame: Any) -> None:
        import optuna

        interrupted.append(True)
        optuna.logging.set_verbosity(optuna.logging.ERROR)  # no "Trial failed" traceback for an interrupt
        signal.default_int_handler(number, frame)

    in_main_thread = threading.current_thread() is threading.main_thread()
    if in_main_thread:
        signal.signal(signal.SIGINT, on_interrupt)
    try:
        manager.hyperparameters_optimization()  # rl_zoo3 stops the study on Ctrl-C and writes its report
    except Exception:
        if not interrupted:
            raise  # its report fails when no trial completed: the interrupt is what the user did
    finally:
        if in_main_thread:
            signal.signal(signal.SIGINT, previous)
    if interrupted:
        raise KeyboardInterrupt


def hyperparams(args: argparse.Namespace) -> None:
    from sb3_demos.hyperparams import get_path, names

    if args.name is None:
        print("\n".join(names()))
    else:
        print(get_path(args.name))
