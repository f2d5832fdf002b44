"""Tuning the demonstration methods with rl_zoo3's Optuna optimisation (``sb3-demos tune``).

:class:`DemoExperimentManager` is rl_zoo3's ``ExperimentManager`` whose ``objective`` first
samples the knobs of the demonstration methods the YAML entry actually uses, writes them into a
per-trial copy of its hyperparameters and callback list, and then runs rl_zoo3's own objective
(which samples the algorithm's hyperparameters with rl_zoo3's sampler, trains with its pruner
and evaluation callback, and reports). Nothing of rl_zoo3 is patched: stock ``rl_zoo3.train
-optimize`` keeps working unchanged. Storage, study names, samplers, pruners and several
workers on one study (``--storage`` an SQLite file, a PostgreSQL URL, or an Optuna journal file
``*.log`` on a shared disk) are rl_zoo3's.

The knobs (name, where it lives, default range):

=========================  ==============================================  ====================
knob                       applies when the YAML entry has                 default range
=========================  ==============================================  ====================
``demo_ratio``             a demo buffer with a numeric ``demo_ratio``     uniform [0.1, 0.9]
``bc_alpha``               ``BCRegularizerCallback`` (its ``alpha``)       log-uniform [0.5, 10]
``bc_q_filter``            ``BCRegularizerCallback`` (its ``q_filter``)    {false, true}
``preheat_steps``          ``PreheatCallback`` (its ``n_steps``)           int [0, 2000]
``preheat_noise_scale``    ``PreheatCallback`` (its ``noise_scale``)       uniform [1, 5]
``actor_learning_rate``    ``ActorLearningRateCallback``                   log-uniform [1e-5, 1e-3]
``actor_warmup_steps``     ``ActorLearningRateCallback``                   int [0, 3000]
``residual_scale``         ``ResidualActionWrapper`` in ``env_wrapper``     log-uniform [0.05, 1]
=========================  ==============================================  ====================

A knob is fixed (``name=value``), given another range (``name=low:high``) or switched off
(``name=off``: the YAML's value stays) with ``--knob`` on the command line or a
``demo_search_space`` mapping in the YAML entry (``{demo_ratio: [0.2, 0.6], bc_q_filter: true,
preheat_steps: off}``; removed before rl_zoo3 sees the entry). Unknown knobs, ranges outside a
knob's domain and knobs the entry cannot use are errors before any trial starts.
"""

from __future__ import annotations

import contextlib
import copy
import io
import math
import sys
import threading
from dataclasses import dataclass
from typing import Any

from rl_zoo3.exp_manager import ExperimentManager

DEMO_BUFFERS = ("DemoReplayBuffer", "DemoHerReplayBuffer")


@dataclass(frozen=True)
class Knob:
    """One tunable setting of a demonstration method.

    :param target: ``"buffer"`` (``replay_buffer_kwargs``), the callback class name it belongs to, or
        ``"ResidualActionWrapper"`` (an entry of ``env_wrapper``)
    :param key: the keyword argument it sets
    :param kind: ``"float"``, ``"log"``, ``"int"`` or ``"bool"``
    :param low: default lower bound (floats and ints)
    :param high: default upper bound
    :param domain: the values a range may span, ``(min, max)``
    """

    target: str
    key: str
    kind: str
    low: float = 0.0
    high: float = 1.0
    domain: tuple[float, float] = (0.0, math.inf)


KNOBS: dict[str, Knob] = {
    "demo_ratio": Knob("buffer", "demo_ratio", "float", 0.1, 0.9, (0.0, 1.0)),
    "bc_alpha": Knob("BCRegularizerCallback", "alpha", "log", 0.5, 10.0, (1e-6, math.inf)),
    "bc_q_filter": Knob("BCRegularizerCallback", "q_filter", "bool"),
    "preheat_steps": Knob("PreheatCallback", "n_steps", "int", 0, 2000, (0, math.inf)),
    "preheat_noise_scale": Knob("PreheatCallback", "noise_scale", "float", 1.0, 5.0, (0.0, math.inf)),
    "actor_learning_rate": Knob("ActorLearningRateCallback", "learning_rate", "log", 1e-5, 1e-3, (1e-12, math.inf)),
    "actor_warmup_steps": Knob("ActorLearningRateCallback", "warmup_steps", "int", 0, 3000, (0, math.inf)),
    "residual_scale": Knob("ResidualActionWrapper", "residual_scale", "log", 0.05, 1.0, (1e-6, math.inf)),
}


def parse_knob(text: str) -> tuple[str, Any]:
    """``name=value``, ``name=low:high`` or ``name=off`` from the command line.

    :param text: the argument
    :return: the knob name and its setting (a value, a ``[low, high]`` list, or ``"off"``)
    """
    name, sep, value = text.partition("=")
    if not sep or not value:
        raise ValueError(f"a knob is given as name=value, name=low:high or name=off, got {text!r}")
    if value == "off":
        return name, "off"
    if value.lower() in ("true", "false"):
        return name, value.lower() == "true"
    parts = value.split(":")
    try:
        numbers = [float(part) for part in parts]
    except ValueError as error:
        raise ValueError(f"knob {name!r}: {value!r} is not a number, a low:high range, true/false or off") from error
    if len(numbers) == 1:
        return name, numbers[0]
    if len(numbers) != 2:
        raise ValueError(f"knob {name!r}: a range is low:high, got {value!r}")
    return name, numbers


def _callback_names(callbacks: Any) -> dict[str, int]:
    """The callback class names of an rl_zoo3 ``callback`` spec, by position."""
    if callbacks is None:
        return {}
    entries = callbacks if isinstance(callbacks, list) else [callbacks]
    names = {}
    for index, entry in enumerate(entries):
        name = next(iter(entry)) if isinstance(entry, dict) else str(entry)
        names[name.rsplit(".", 1)[-1]] = index
    return names


def applicable_knobs(hyperparams: dict[str, Any]) -> list[str]:
    """The knobs a YAML entry's methods use (no demo buffer: no ``demo_ratio``; no BC term: no ``bc_*``; ...).

    :param hyperparams: the entry, as read from the YAML
    :return: knob names, in :data:`KNOBS` order
    """
    names = {**_callback_names(hyperparams.get("callback")), **_callback_names(hyperparams.get("env_wrapper"))}
    buffer = str(hyperparams.get("replay_buffer_class", ""))
    kwargs = hyperparams.get("replay_buffer_kwargs")
    has_ratio = isinstance(kwargs, dict) and isinstance(kwargs.get("demo_ratio", 0.5), (int, float))
    found = []
    for name, knob in KNOBS.items():
        if knob.target == "buffer":
            if any(cls in buffer for cls in DEMO_BUFFERS) and has_ratio:
                found.append(name)
        elif knob.target in names:
            found.append(name)
    return found


def resolve_search_space(hyperparams: dict[str, Any], overrides: dict[str, Any]) -> dict[str, Any]:
    """The knobs to sample (``[low, high]`` or ``"bool"``) and to fix (a value), checked before any trial.

    :param hyperparams: the YAML entry
    :param overrides: ``--knob`` settings and the entry's ``demo_search_space``
    :return: knob name -> ``("sample", low, high)`` / ``("sample_bool",)`` / ``("fix", value)``
    """
    usable = applicable_knobs(hyperparams)
    for name in overrides:
        if name not in KNOBS:
            raise ValueError(f"unknown knob {name!r}; the knobs are {', '.join(KNOBS)}")
        if name not in usable:
            raise ValueError(f"knob {name!r} does not apply to this entry (it uses: {', '.join(usable) or 'none'})")
    space: dict[str, Any] = {}
    for name in usable:
        knob, setting = KNOBS[name], overrides.get(name)
        if setting == "off":
            continue
        if knob.kind == "bool":
            if setting is None:
                space[name] = ("sample_bool",)
            elif isinstance(setting, bool):
                space[name] = ("fix", setting)
            else:
                raise ValueError(f"knob {name!r} is true or false, got {setting!r}")
            continue
        if isinstance(setting, bool):
            raise ValueError(f"knob {name!r} is a number, got {setting!r}")
        low, high = (
            (knob.low, knob.high) if setting is None else (setting if isinstance(setting, list) else (setting, setting))
        )
        low, high = float(low), float(high)
        if not (knob.domain[0] <= low <= high <= knob.domain[1]):
            raise ValueError(
                f"knob {name!r}: range [{low}, {high}] is outside its domain [{knob.domain[0]}, {knob.domain[1]}]"
            )
        space[name] = ("fix", int(low) if knob.kind == "int" else low) if low == high else ("sample", low, high)
    return space


def apply_knobs(
    trial: Any, space: dict[str, Any], hyperparams: dict[str, Any], callbacks: Any, wrappers: Any = None
) -> dict[str, Any]:
    """Sample the knobs of one trial and write them into the trial's copies (edited in place).

    :param trial: the Optuna trial
    :param space: from :func:`resolve_search_space`
    :param hyperparams: the trial's copy of the processed hyperparameters
    :param callbacks: the trial's copy of rl_zoo3's ``specified_callbacks``
    :param wrappers: the trial's copy of the entry's ``env_wrapper`` list (for ``residual_scale``)
    :return: the values used, by knob name
    """
    values: dict[str, Any] = {}
    for name, rule in space.items():
        knob = KNOBS[name]
        if rule[0] == "fix":
            value = rule[1]
        elif rule[0] == "sample_bool":
            value = trial.suggest_categorical(name, [False, True])
        elif knob.kind == "int":
            value = trial.suggest_int(name, int(rule[1]), int(rule[2]))
        else:
            value = trial.suggest_float(name, rule[1], rule[2], log=knob.kind == "log")
        values[name] = value
        if knob.target == "buffer":
            hyperparams["replay_buffer_kwargs"] = {**hyperparams["replay_buffer_kwargs"], knob.key: value}
        else:
            _set_keyword(wrappers if knob.target == "ResidualActionWrapper" else callbacks, knob.target, knob.key, value)
    return values


def _set_keyword(entries: list[Any], class_name: str, key: str, value: Any) -> None:
    """Set ``key`` in the kwargs of the entry of ``class_name`` in an rl_zoo3 ``callback`` / ``env_wrapper`` list."""
    index = _callback_names(entries)[class_name]
    entry = entries[index]
    name_in_yaml = next(iter(entry)) if isinstance(entry, dict) else str(entry)
    kwargs = dict(entry[name_in_yaml] or {}) if isinstance(entry, dict) else {}
    entries[index] = {name_in_yaml: {**kwargs, key: value}}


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
        overrides = {name: _from_yaml(name, value) for name, value in in_yaml.items()}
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


def _from_yaml(name: str, value: Any) -> Any:
    """A ``demo_search_space`` value: YAML 1.1 reads ``off`` as ``false``, which switches a numeric knob off."""
    knob = KNOBS.get(name)
    if value is False and knob is not None and knob.kind != "bool":
        return "off"
    return value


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
