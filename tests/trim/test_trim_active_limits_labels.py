"""The trim's active limits: a control at either end of its Table 3 range is listed with
that end, one inside it is not, and a control without a range (limits [0, 0]: a vehicle
without a roll mass) is listed at its min on every trim, whatever round-off the solver
leaves on it (it came back as 3e-24 rad on a glide, which is past a max of 0)."""

from __future__ import annotations

import math

import pytest

from petrel_ctrl import trim


@pytest.mark.parametrize("path_deg", [-30.0, 30.0])
def test_a_control_without_range_is_at_its_min(r1, with_control_range, path_deg):
    v = with_control_range(r1, "gamma_r", 0.0, 0.0)
    tp = trim.trim_glide(v, math.radians(path_deg), 0.5)
    assert tp.active_limits == ("gamma_r=min",)
    assert trim.trim_glide(r1, math.radians(path_deg), 0.5).active_limits == ()


@pytest.mark.parametrize("end", ["min", "max"])
def test_a_glide_at_a_ballast_limit_lists_that_end(r1, end):
    lo, hi = r1.limits.bounds("m0")
    m0, path = (lo, math.radians(25.0)) if end == "min" else (hi, math.radians(-25.0))
    tp = trim.trim_glide(r1, path, m0=m0)
    assert tp.u_named["m0"] == m0 and tp.active_limits == (f"m0={end}",)
