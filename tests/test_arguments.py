"""The shared numeric argument checks, and that every argument routed through them refuses a bool."""

import math

import pytest

from sb3_demos import PreheatCallback, collect_demos
from sb3_demos.arguments import check_number, check_ratio
from sb3_demos.buffers.priorities import check_priority_settings


@pytest.mark.parametrize("value", [0, 0.0, 2, 1e-9, 3.5])
def test_check_number_returns_the_value_as_a_float(value: float) -> None:
    result = check_number("x", value)
    assert type(result) is float
    assert result == value


@pytest.mark.parametrize("value", [True, False, "1", None, math.nan, math.inf, -math.inf, -1e-9, [1.0]])
def test_check_number_refuses_naming_the_argument(value: object) -> None:
    with pytest.raises(ValueError, match=r"^`my_arg` must be a finite number >= 0, got "):
        check_number("my_arg", value)


def test_check_number_bounds() -> None:
    assert check_number("x", 1, low=1) == 1.0
    with pytest.raises(ValueError, match=r"`x` must be a finite number >= 1, got 0\.5"):
        check_number("x", 0.5, low=1)
    with pytest.raises(ValueError, match=r"`x` must be a finite number > 0, got 0"):
        check_number("x", 0, strict=True)
    assert check_number("x", 1e-12, strict=True) == 1e-12


def test_check_ratio() -> None:
    assert check_ratio("r", 1) == 1.0
    for value in (True, -0.1, 1.1, math.nan, "0.5"):
        with pytest.raises(ValueError, match=r"`r` must be a number in \[0, 1\]"):
            check_ratio("r", value)


def test_a_bool_is_not_a_noise_scale_or_a_noise_std() -> None:
    # both had taken ``True`` for 1.0
    with pytest.raises(ValueError, match="`noise_scale` must be a finite number >= 0, got True"):
        PreheatCallback(noise_scale=True)
    with pytest.raises(ValueError, match="`noise_std` must be a finite number >= 0, got True"):
        collect_demos("ReacherPenaltySparse-v0", n_episodes=1, noise_std=True)


def test_priority_settings_name_the_setting() -> None:
    with pytest.raises(ValueError, match="`priority_eps` must be a finite number > 0, got 0"):
        check_priority_settings(0.6, 0, 1.0)
    with pytest.raises(ValueError, match="`priority_alpha` must be a finite number >= 0, got -1"):
        check_priority_settings(-1, 1e-6, 1.0)
    with pytest.raises(ValueError, match="`priority_eps_demo` must be a finite number >= 0, got nan"):
        check_priority_settings(0.6, 1e-6, math.nan)
