"""PID.step refuses a set point, measurement or rate that is not finite, and a refused
sample leaves the controller's state as it was (the next good sample gives what it would
have given)."""

from __future__ import annotations

import math
import re

import pytest

from petrel_ctrl.control.pid import PID, PIDGains, PIDLimits
from petrel_ctrl.errors import InputError


def _pid():
    return PID(PIDGains(kp=2.0, ki=0.5, kd=1.0, t_f=0.2), PIDLimits(u_min=-1.0, u_max=1.0, rate_max=2.0), 0.1)


@pytest.mark.parametrize("args, shown", [
    ((math.nan, 0.0, None), "r = nan, y = 0.0, y_rate = None"),
    ((0.0, math.inf, None), "r = 0.0, y = inf, y_rate = None"),
    ((0.0, 0.0, -math.inf), "r = 0.0, y = 0.0, y_rate = -inf"),
    ((0.0, 0.1, math.nan), "r = 0.0, y = 0.1, y_rate = nan"),
])
def test_a_non_finite_sample_is_named_and_changes_nothing(args, shown):
    good, hit = _pid(), _pid()
    for p in (good, hit):
        p.step(0.5, 0.1)
    with pytest.raises(InputError, match="^" + re.escape(f"PID.step: {shown}: expected finite numbers")):
        hit.step(*args)
    assert hit.step(0.5, 0.12, 0.3) == good.step(0.5, 0.12, 0.3)
    assert hit.integral == good.integral and math.isfinite(hit.integral)
