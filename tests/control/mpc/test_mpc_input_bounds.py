"""The MPC's input bounds in physical units: Table 3's range, except the propeller, which
runs forward only (reverse thrust leaves the model's domain)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from petrel_ctrl import trim
from petrel_ctrl.control import mpc
from petrel_ctrl.signals import CONTROL_NAMES


@pytest.mark.parametrize("speed", [0.8, 1.5, 2.0])
def test_the_propeller_is_bounded_below_by_zero_and_the_rudders_by_table_3(r1, speed):
    tp = trim.trim_cruise(r1, speed)
    m = mpc.mpc_model(tp, 0.1, ("delta_h", "delta_v", "n"), ("z", "psi", "u"), {"theta": (-0.5, 0.5)})
    u_trim = np.array([tp.u_named[n] for n in ("delta_h", "delta_v", "n")])
    lo, hi = u_trim + m.s_u * m.u_lo, u_trim + m.s_u * m.u_hi
    lower, upper = dict(zip(CONTROL_NAMES, r1.limits.lower)), dict(zip(CONTROL_NAMES, r1.limits.upper))
    np.testing.assert_allclose(lo, [lower["delta_h"], lower["delta_v"], 0.0], atol=1e-12)
    np.testing.assert_allclose(hi, [upper["delta_h"], upper["delta_v"], upper["n"]], atol=1e-12)
    assert lower["n"] < 0 and math.isclose(lo[2], 0.0, abs_tol=1e-12)
