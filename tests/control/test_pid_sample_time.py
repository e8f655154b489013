"""A PID runs at a positive, finite sample time: 0, a negative and a non-finite h are
refused with the value and what is expected; a very short one is accepted."""

from __future__ import annotations

import math
import re

import pytest

from petrel_ctrl.control.pid import PID, PIDGains, PIDLimits
from petrel_ctrl.errors import InputError


@pytest.mark.parametrize("h", [0.0, -0.1, math.inf, math.nan, "0.1", True])
def test_a_non_positive_or_non_finite_sample_time_is_refused(h):
    unit = " s" if isinstance(h, float) else ""  # a non-number is not one of seconds
    with pytest.raises(InputError, match="^" + re.escape(f"PID sample time h = {h!r}{unit}: expected a value > 0 s") + "$"):
        PID(PIDGains(kp=1.0), PIDLimits(), h)


def test_a_short_sample_time_is_accepted():
    assert PID(PIDGains(kp=1.0), PIDLimits(), 1e-6).step(1.0, 0.0) == pytest.approx(1.0)
