"""The MPC's soft output bounds are absolute values, turned into deviations about each
output's own trim value: a bank-angle bound in a steady turn, a speed bound about the trim
speed (not only depth and pitch)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from petrel_ctrl import trim
from petrel_ctrl.control import mpc
from petrel_ctrl.errors import InputError

INPUTS, TRACKED = ("delta_h", "delta_v", "n"), ("z", "psi", "u")


def test_bounds_on_bank_surge_and_speed_in_a_turn_are_taken_about_the_trim(r1):
    tp = trim.trim_turn(r1, n=13.3, radius=60.0)
    x = tp.x_named
    # the bounds' trim values read independently: the trim's state and the speed |v_b|
    speed = math.sqrt(x["u"] ** 2 + x["v"] ** 2 + x["w"] ** 2)
    assert abs(x["phi"]) > 1e-3  # a turn banks: a bound read as a deviation would be off
    bounds = {"phi": (-0.3, 0.25), "u": (1.0, 2.0), "speed": (1.2, 1.9), "theta": (-0.5, 0.5)}
    m = mpc.mpc_model(tp, 0.1, INPUTS, TRACKED, bounds)
    trim_of = {"phi": x["phi"], "u": x["u"], "speed": speed, "theta": x["theta"]}
    np.testing.assert_allclose(m.y_lo, [bounds[n][0] - trim_of[n] for n in m.constrained], atol=1e-9)
    np.testing.assert_allclose(m.y_hi, [bounds[n][1] - trim_of[n] for n in m.constrained], atol=1e-9)
    assert m.constrained == tuple(bounds)


def test_an_output_the_model_does_not_have_is_named_in_the_error(r1):
    tp = trim.trim_cruise(r1, 1.5)
    with pytest.raises(InputError, match=r"constrained: \['roll'\] not among"):
        mpc.mpc_model(tp, 0.1, INPUTS, TRACKED, {"roll": (-0.3, 0.3)})
    with pytest.raises(InputError, match=r"tracked: \['depth'\] not among"):
        mpc.mpc_model(tp, 0.1, INPUTS, ("depth", "psi", "u"), {})
