"""The spaces a demonstration file can hold: their JSON description and the checks of actions against a space."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces


def describe_space(space: spaces.Space) -> dict[str, Any]:
    """JSON description of a space (enough to check compatibility).

    Box, Discrete, MultiDiscrete, MultiBinary, or a Dict of them.

    :param space: the space
    :return: a JSON-serialisable mapping
    """
    if isinstance(space, spaces.Dict):
        return {"type": "Dict", "spaces": {key: describe_space(sub) for key, sub in space.spaces.items()}}
    if isinstance(space, spaces.Box):
        return {"type": "Box", "shape": list(space.shape), "dtype": str(space.dtype)}
    if isinstance(space, spaces.Discrete):
        return {"type": "Discrete", "n": int(space.n), "start": int(space.start), "dtype": str(space.dtype)}
    if isinstance(space, spaces.MultiDiscrete):
        return {"type": "MultiDiscrete", "nvec": np.asarray(space.nvec).tolist(), "dtype": str(space.dtype)}
    if isinstance(space, spaces.MultiBinary):
        return {"type": "MultiBinary", "shape": list(space.shape), "dtype": str(space.dtype)}
    raise TypeError(f"demonstrations support Box, Discrete, MultiDiscrete, MultiBinary and Dict spaces, got {space}")


def describe_action_space(space: spaces.Space) -> dict[str, Any]:
    """:func:`describe_space` of an action space, with a Box's bounds (executed actions are checked against them).

    :param space: the action space
    :return: a JSON-serialisable mapping
    """
    if isinstance(space, spaces.Box):
        return {**describe_space(space), "low": space.low.tolist(), "high": space.high.tolist()}
    return describe_space(space)


def check_actions_fit(actions: np.ndarray, action_space: spaces.Space) -> None:
    """``ValueError`` naming the difference if demonstration actions do not fit ``action_space``.

    :param actions: one action per transition
    :param action_space: Box (executed actions, within the bounds), Discrete, MultiDiscrete or MultiBinary
    """
    if not isinstance(action_space, (spaces.Box, spaces.Discrete, spaces.MultiDiscrete, spaces.MultiBinary)):
        raise TypeError(f"demonstrations need a Box, Discrete, MultiDiscrete or MultiBinary action space, got {action_space}")
    if actions.shape[1:] != action_space.shape:
        raise ValueError(
            f"demonstration actions have shape {actions.shape[1:]}, the env's {action_space.shape} ({action_space})"
        )
    if isinstance(action_space, spaces.Box):
        if (actions < action_space.low - 1e-6).any() or (actions > action_space.high + 1e-6).any():
            raise ValueError(
                "demonstration actions lie outside the env's action bounds "
                f"[{action_space.low.min()}, {action_space.high.max()}]: they must be the executed (clipped) actions"
            )
        return
    if not np.issubdtype(actions.dtype, np.integer) and not np.array_equal(actions, np.round(actions)):
        raise ValueError(f"demonstration actions are not integers ({actions.dtype}), the env's action space is {action_space}")
    low: Any
    high: Any
    if isinstance(action_space, spaces.Discrete):
        low, high = np.int64(action_space.start), np.int64(action_space.start + action_space.n - 1)
    elif isinstance(action_space, spaces.MultiDiscrete):
        low, high = np.asarray(action_space.start), np.asarray(action_space.start) + np.asarray(action_space.nvec) - 1
    else:
        low, high = np.int64(0), np.int64(1)
    if (actions < low).any() or (actions > high).any():
        raise ValueError(f"demonstration actions lie outside the env's {action_space}")
