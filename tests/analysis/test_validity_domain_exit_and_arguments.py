"""A step that drives the vehicle out of the model's domain (pitch past 85 deg) is past the
validity threshold, not left out of the limit; and linear_validity's arguments are checked
with an error that names the argument, its value and what was expected."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from petrel_ctrl import trim
from petrel_ctrl.analysis import linear_validity
from petrel_ctrl.errors import InputError
from petrel_ctrl.signals import CONTROL_NAMES


@pytest.fixture(scope="module")
def dive(r1):
    return trim.trim_glide(r1, path_angle=math.radians(-30.0), m0=0.5)


@pytest.fixture(scope="module")
def exit_step(dive):
    """An lp step to 99 % of the room below the dive trim: the nose pitches past 85 deg."""
    lo, _ = dive.vehicle.limits.bounds("lp")
    return 0.99 * (lo - dive.u[CONTROL_NAMES.index("lp")])


def test_a_step_out_of_the_domain_bounds_the_limit_by_the_last_step_below(dive, exit_step):
    v = linear_validity(dive, "lp", ["theta"], [-0.01, -0.03, exit_step], duration=60.0)
    assert np.all(v.errors[:2] < v.threshold) and math.isinf(v.errors[2])
    assert v.responses[2] is None
    # the crossing lies somewhere between 0.03 and the exit step: the limit is the last
    # amplitude known to hold, not "never passes"
    assert v.limit == 0.03


def test_a_first_step_out_of_the_domain_is_itself_the_limit(dive, exit_step):
    v = linear_validity(dive, "lp", ["theta"], [exit_step], duration=60.0)
    assert math.isinf(v.errors[0]) and v.limit == abs(exit_step)


@pytest.mark.parametrize("kwargs, message", [
    (dict(inp="dh"), "input 'dh' is not an input of the model; expected one of "
                     "['m0', 'lp', 'gamma_r', 'n', 'delta_h', 'delta_v']"),
    (dict(outputs=["thet", "theta"]), "outputs ['thet'] are not outputs of the model"),
    (dict(outputs=[]), "outputs = []; expected a non-empty sequence of output names"),
    (dict(outputs="theta"), "outputs = 'theta'; expected a non-empty sequence of output names"),
    (dict(amplitudes=[]), "amplitudes = []; expected a non-empty sequence of finite step sizes"),
    (dict(amplitudes=[0.1, math.nan]), "amplitudes = [0.1, nan]; expected a non-empty sequence"),
    (dict(amplitudes=[math.inf]), "amplitudes = [inf]; expected"),
    (dict(duration=-1.0), "duration = -1.0; expected a finite number > 0"),
    (dict(duration=math.inf), "duration = inf; expected a finite number > 0"),
    (dict(dt=0.0), "dt = 0.0; expected a finite number > 0"),
    (dict(dt=math.nan), "dt = nan; expected a finite number > 0"),
    (dict(threshold=-0.1), "threshold = -0.1; expected a finite number > 0"),
    (dict(threshold=0.0), "threshold = 0.0; expected a finite number > 0"),
    (dict(dt=2.0, duration=1.0), "dt = 2.0 s is longer than duration = 1.0 s; expected 0 < dt <= duration"),
])
def test_bad_arguments_are_named(r1, kwargs, message):
    tp = trim.trim_cruise(r1, speed=1.5)
    args = dict(inp="delta_h", outputs=["theta"], amplitudes=[0.05]) | kwargs
    with pytest.raises(InputError, match=re.escape("linear_validity: " + message)):
        linear_validity(tp, **args)


def test_dt_equal_to_the_duration_is_accepted(r1):
    tp = trim.trim_cruise(r1, speed=1.5)
    v = linear_validity(tp, "delta_h", ["theta"], [0.05], duration=1.0, dt=1.0)
    assert list(v.t) == [0.0, 1.0] and np.isfinite(v.errors[0])
