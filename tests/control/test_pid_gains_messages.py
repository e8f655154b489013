"""PID gains that are not numbers, not finite, or a set-point weight outside [0, 1] are
refused with the gain's name, its value and what is expected."""

from __future__ import annotations

import math
import re

import pytest

from petrel_ctrl.control.pid import PIDGains
from petrel_ctrl.errors import InputError


@pytest.mark.parametrize("name", ["kp", "ki", "kd", "t_f", "b", "t_y"])
@pytest.mark.parametrize("value", [math.nan, math.inf, "1.0", True])
def test_a_gain_that_is_no_finite_number_is_named(name, value):
    with pytest.raises(InputError, match="^" + re.escape(f"PID gain {name} = {value!r}: expected a finite number") + "$"):
        PIDGains(**{"kp": 1.0, name: value})


@pytest.mark.parametrize("b", [-0.1, 1.5])
def test_a_set_point_weight_outside_0_1_is_named(b):
    with pytest.raises(InputError, match="^" + re.escape(f"PID set-point weight b = {b!r}: expected a value in [0, 1]") + "$"):
        PIDGains(kp=1.0, b=b)
    assert PIDGains(kp=1.0, b=0.0).b == 0.0 and PIDGains(kp=1.0, b=1.0).b == 1.0
