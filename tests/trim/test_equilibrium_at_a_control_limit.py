"""A control exactly at its limit is inside the vehicle's range (the limits are closed):
the forward problem trims full buoyancy (m0 at its lower limit) into a climb; a hair past
the limit is refused with the control, its value and the range."""

from __future__ import annotations

import math

import pytest

from petrel_ctrl import trim
from petrel_ctrl.errors import TrimError


def test_full_buoyancy_at_its_limit_trims_a_climb(r1):
    lo, hi = r1.limits.bounds("m0")
    tp = trim.equilibrium(r1, {"m0": lo})
    assert tp.residual < trim.RESIDUAL_TOL and tp.u_named["m0"] == lo
    x = tp.x_named
    # z is down: a climb has z_dot = -u sin(theta) + w cos(theta) < 0 (wings level, phi = 0)
    assert abs(x["phi"]) < 1e-9
    assert -x["u"] * math.sin(x["theta"]) + x["w"] * math.cos(x["theta"]) < 0.0
    with pytest.raises(TrimError) as err:
        trim.equilibrium(r1, {"m0": lo - 1e-6})
    assert str(err.value) == f"equilibrium trim: m0 = {lo - 1e-6:.6g} kg is outside [{lo:.6g}, {hi:.6g}] kg"
