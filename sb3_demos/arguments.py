"""The checks of numeric arguments that every part of the package shares.

A bad value is a ``ValueError`` naming the argument; a bool is never taken for a number (``True``
is not a noise scale of 1.0), and NaN or infinity never passes.
"""

import math
from typing import Any


def check_number(name: str, value: Any, low: float = 0.0, *, strict: bool = False) -> float:
    """A finite number ``>= low`` (``> low`` with ``strict``) as a float, or ``ValueError`` naming it.

    :param name: the argument's name, as the user wrote it
    :param value: its value
    :param low: the smallest value allowed
    :param strict: whether ``low`` itself is refused
    :return: the value as a float
    """
    bound = f"> {low:g}" if strict else f">= {low:g}"
    number = not isinstance(value, bool) and isinstance(value, (int, float)) and math.isfinite(value)
    if not number or value < low or (strict and value == low):
        raise ValueError(f"`{name}` must be a finite number {bound}, got {value!r}")
    return float(value)


def check_ratio(name: str, value: Any) -> float:
    """A ratio argument (``demo_ratio``, ...) as a float in [0, 1], or ``ValueError`` naming it.

    :param name: the argument's name
    :param value: its value
    :return: the value as a float
    """
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 <= value <= 1:
        raise ValueError(f"`{name}` must be a number in [0, 1], got {value!r}")
    return float(value)
