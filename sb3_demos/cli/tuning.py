"""Tuning the demonstration methods with rl_zoo3's Optuna optimisation (``sb3-demos tune``).

:class:`DemoExperimentManager` is rl_zoo3's ``ExperimentManager`` whose ``objective`` first
samples the knobs of the demonstration methods the YAML entry actually uses, writes them into a
per-trial copy of its hyperparameters and callback list, and then runs rl_zoo3's own objective
(which samples the algorithm's hyperparameters with rl_zoo3's sampler, trains with its pruner
and evaluation callback, and reports). Nothing of rl_zoo3 is patched: stock ``rl_zoo3.train
-optimize`` keeps working unchanged. Storage, study names, samplers, pruners and several
workers on one study (``--storage`` an SQLite file, a PostgreSQL URL, or an Optuna journal file
``*.log`` on a shared disk) are rl_zoo3's.

The knobs, their table and the rules for ``--knob`` / ``demo_search_space``: :mod:`sb3_demos.cli.knobs`.
"""

from __future__ import annotations

import contextlib
import copy
import io
import sys
import threading
from typing import Any

from rl_zoo3.exp_manager import ExperimentManager

from sb3_demos.cli.knobs import apply_knobs, knob_from_yaml, resolve_search_space


class _TrialLocal:
    """An attribute of :class:`DemoExperimentManager` whose value inside a trial belongs to that trial's thread.

    Optuna runs ``objective`` in threads when ``n_jobs > 1``; rl_zoo3's objective reads the
    hyperparameters, the callback list and the env wrapper from ``self``. Inside a trial (between
    :meth:`DemoExperimentManager.objective`'s start and end) reads and writes go to the trial's own
    copy; outside, to the manager's value.
    """

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    def __get__(self, manager: Any, owner: type | None = None) -> Any:
        if manager is None:
            return self
        trial_values = getattr(manager._trial_state, "values", None)
        if trial_values is not None and self.name in trial_values:
            return trial_values[self.name]
        return manager.__dict__[self.name]

    def __set__(self, manager: Any, value: Any) -> None:
        trial_values = getattr(manager.__dict__.get("_trial_state"), "values", None)
        if trial_values is not None:
            trial_values[self.name] = value
        else:
            manager.__dict__[self.name] = value


class DemoExperimentManager(ExperimentManager):
    """rl_zoo3's ``ExperimentManager`` with the demonstration knobs added to every trial (see the module docstring).

    Trials may run in parallel threads (``--n-jobs``): each trial reads its own copies of the
    hyperparameters, callbacks and env wrapper (:class:`_TrialLocal`), never another trial's.

    :param args: as for ``ExperimentManager``
    :param knobs: ``--knob`` settings, knob name -> value, ``[low, high]`` or ``"off"``
    :param fixed_params: rl_zoo3 sampler parameters held at a value in every trial (``--fix``, e.g.
        ``{"one_minus_gamma": 0.1}``), through Optuna's ``PartialFixedSampler``; checked against the
        sampler's parameter names by :meth:`check_fixed_params`
    :param kwargs: ``ExperimentManager``'s keyword arguments
    """

    _hyperparams = _TrialLocal()
    specified_callbacks = _TrialLocal()
    env_wrapper = _TrialLocal()

    def __init__(
        self, *args: Any, knobs: dict[str, Any] | None = None, fixed_params: dict[str, Any] | None = None, **kwargs: Any
    ) -> None:
        self._trial_state = threading.local()
        super().__init__(*args, **kwargs)
        self.knob_overrides = dict(knobs or {})
        self.fixed_params = dict(fixed_params or {})
        self.search_space: dict[str, Any] = {}
        self.wrapper_spec: list[Any] = []

    def read_hyperparameters(self) -> tuple[dict[str, Any], dict[str, Any]]:
        dump = io.StringIO()
        with contextlib.redirect_stdout(dump):  # rl_zoo3 prints the entry: only once the knobs are known to be valid
            hyperparams, saved = super().read_hyperparameters()
        in_yaml = hyperparams.pop("demo_search_space", None) or {}
        saved.pop("demo_search_space", None)
        if not isinstance(in_yaml, dict):
            raise ValueError(f"`demo_search_space` must be a mapping of knob names, got {in_yaml!r}")
        overrides = {name: knob_from_yaml(name, value) for name, value in in_yaml.items()}
        overrides.update(self.knob_overrides)
        self.search_space = resolve_search_space(hyperparams, overrides)
        sys.stdout.write(dump.getvalue())
        spec = hyperparams.get("env_wrapper")
        self.wrapper_spec = [] if spec is None else copy.deepcopy(spec if isinstance(spec, list) else [spec])
        return hyperparams, saved

    def sampler_distributions(self, n_samples: int = 20) -> dict[str, Any]:
        """The parameters rl_zoo3's sampler of this algorithm suggests, with their distributions.

        Found by running the sampler on ``n_samples`` throwaway trials of an in-memory study (a
        parameter of a branch, e.g. HER's, appears when the entry takes that branch).
        Call after ``setup_experiment`` (it needs the action space).
        """
        import optuna
        from rl_zoo3.hyperparams_opt import HYPERPARAMS_SAMPLER
        from stable_baselines3 import HerReplayBuffer

        verbosity = optuna.logging.get_verbosity()
        optuna.logging.set_verbosity(optuna.logging.WARNING)
        try:
            study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=0))
            extra = {
                "using_her_replay_buffer": self._hyperparams.get("replay_buffer_class") == HerReplayBuffer,
                "her_kwargs": self._hyperparams.get("replay_buffer_kwargs", {}),
            }
            distributions: dict[str, Any] = {}
            for _ in range(n_samples):
                trial = study.ask()
                HYPERPARAMS_SAMPLER[self.algo](trial, self.n_actions, 1, extra)
                study.tell(trial, 0.0)
                distributions.update(study.trials[-1].distributions)
        finally:
            optuna.logging.set_verbosity(verbosity)
        return distributions

    def check_fixed_params(self) -> None:
        """``ValueError`` before any trial for a ``--fix`` name the sampler does not suggest or a value it cannot take.

        A number outside the sampler's range is allowed (Optuna's ``PartialFixedSampler`` uses it
        and warns): that is how a setting the sampler's range misses is kept (a gamma of 0.9).
        """
        from optuna.distributions import CategoricalDistribution, IntDistribution

        if not self.fixed_params:
            return
        distributions = self.sampler_distributions()
        for name, value in self.fixed_params.items():
            if name not in distributions:
                raise ValueError(
                    f"--fix {name}: rl_zoo3's {self.algo} sampler has no parameter {name!r}; "
                    f"it samples {', '.join(sorted(distributions))}"
                )
            distribution = distributions[name]
            if isinstance(distribution, CategoricalDistribution):
                if value not in distribution.choices:
                    raise ValueError(f"--fix {name}: {value!r} is not one of {list(distribution.choices)}")
            elif isinstance(value, (bool, str)) or not isinstance(value, (int, float)):
                raise ValueError(f"--fix {name}: a number is needed, got {value!r}")
            elif isinstance(distribution, IntDistribution):
                if float(value) != int(value):
                    raise ValueError(f"--fix {name}: an integer is needed, got {value!r}")
                self.fixed_params[name] = int(value)

    def _create_sampler(self, sampler_method: str) -> Any:
        sampler = super()._create_sampler(sampler_method)
        if not self.fixed_params:
            return sampler
        import optuna

        return optuna.samplers.PartialFixedSampler(self.fixed_params, sampler)

    def objective(self, trial: Any) -> float:
        from rl_zoo3.utils import get_wrapper_class

        # this trial's copies, seen by this thread only (rl_zoo3's objective reads them from self)
        own = {
            "_hyperparams": copy.deepcopy(self._hyperparams),
            "specified_callbacks": copy.deepcopy(self.specified_callbacks),
            "env_wrapper": self.env_wrapper,
        }
        wrappers = copy.deepcopy(self.wrapper_spec)
        values = apply_knobs(trial, self.search_space, own["_hyperparams"], own["specified_callbacks"], wrappers)
        if "residual_scale" in values:  # rl_zoo3 builds env_wrapper once: rebuild it for this trial
            own["env_wrapper"] = get_wrapper_class({"env_wrapper": wrappers})
        for name, value in values.items():
            trial.set_user_attr(f"demo_knob_{name}", value)
        self._trial_state.values = own
        try:
            return float(super().objective(trial))
        finally:
            self._trial_state.values = None


def parse_fixed_param(text: str) -> tuple[str, Any]:
    """``name=value`` of ``--fix``: an int, a float, ``true``/``false``, ``none`` or a string (a categorical choice)."""
    name, sep, value = text.partition("=")
    if not sep or not name or not value:
        raise ValueError(f"--fix takes name=value (an rl_zoo3 sampler parameter), got {text!r}")
    if value.lower() in ("true", "false"):
        return name, value.lower() == "true"
    if value.lower() == "none":
        return name, None
    for kind in (int, float):
        try:
            return name, kind(value)
        except ValueError:
            pass
    return name, value


def check_storage(storage: str) -> None:
    """``ValueError`` before any trial if an Optuna storage cannot be used (after a few tries, 7.5 s in all).

    :param storage: an SQLAlchemy URL (``sqlite:///study.db``, ``postgresql://user@host/db``) or a
        journal file ending with ``.log``
    """
    if storage.endswith(".log"):
        return
    import time

    import optuna

    for attempt in range(5):
        try:
            optuna.storages.RDBStorage(storage)
            return
        except Exception as error:  # SQLAlchemy raises its own error types, one per driver
            # workers started together on a new database race to create its tables: the loser's
            # IntegrityError goes away once the winner is done
            if attempt == 4:
                raise ValueError(f"cannot use the Optuna storage {storage!r}: {type(error).__name__}: {error}") from error
            time.sleep(0.5 * (attempt + 1))
