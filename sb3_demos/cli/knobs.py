"""The demonstration knobs ``sb3-demos tune`` searches: the table, ``--knob`` parsing, the checks, and writing
one trial's values into its copies of an rl_zoo3 entry (:mod:`sb3_demos.cli.tuning` runs the trials).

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

import math
from dataclasses import dataclass
from typing import Any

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


def knob_from_yaml(name: str, value: Any) -> Any:
    """A ``demo_search_space`` value: YAML 1.1 reads ``off`` as ``false``, which switches a numeric knob off."""
    knob = KNOBS.get(name)
    if value is False and knob is not None and knob.kind != "bool":
        return "off"
    return value
