"""The MPC's reference governor: a depth or heading target farther than its leash from the
estimate is moved to the leash, and every step it does so is counted (the events a user
reads to see how long a large step was flown as a moving target)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from petrel_ctrl import autopilots
from petrel_ctrl.control.interface import References


@pytest.fixture(scope="module")
def cruise(r1, at_trim):
    sc, _, _, meas = at_trim("cruise_depth_step")
    a = autopilots.mpc_autopilot(r1, sc)
    return a, meas


def test_each_governed_step_is_counted_and_the_target_sits_on_the_leash(cruise):
    a, meas = cruise
    m = a.mpcs["cruise"]
    model = m.model
    x_hat = np.zeros(len(model.states))  # the estimate at the trim
    z0, psi0 = model.trim.x_named["z"], model.trim.x_named["psi"]
    leash = a.depth_leash
    assert math.isfinite(leash) and leash < 40.0
    before = dict(a.counts)
    far = References(depth=z0 + 40.0, heading=psi0, speed=model.trim.x_named["u"])
    for k in range(3):
        r = a._refs(meas, far, model, x_hat)
        assert r[model.tracked.index("z")] == pytest.approx(leash, abs=1e-9)
    assert a.counts["reference_governed"] - before["reference_governed"] == 3
    # a target within the leash is left alone and not counted
    near = References(depth=z0 + 0.5 * leash, heading=psi0, speed=far.speed)
    r = a._refs(meas, near, model, x_hat)
    assert r[model.tracked.index("z")] == pytest.approx(0.5 * leash, abs=1e-9)
    assert a.counts["reference_governed"] - before["reference_governed"] == 3


def test_a_far_heading_is_governed_and_counted_each_step(cruise):
    a, meas = cruise
    model = a.mpcs["cruise"].model
    x_hat = np.zeros(len(model.states))
    z0, psi0 = model.trim.x_named["z"], model.trim.x_named["psi"]
    before = a.counts["heading_governed"]
    leash = a._heading_leash(model, x_hat)
    refs = References(depth=z0, heading=psi0 + 3.0 * leash, speed=model.trim.x_named["u"])
    for _ in range(2):
        r = a._refs(meas, refs, model, x_hat)
        assert r[model.tracked.index("psi")] == pytest.approx(leash, abs=1e-9)
    assert a.counts["heading_governed"] - before == 2


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_a_target_back_toward_the_trim_is_leashed_from_the_estimate_toward_it(cruise, side):
    # The second step of a staircase: the vehicle is 2.2 leashes from the trim depth and the
    # target lies between the two, 0.2 leash from the trim (depth deviations, m).  The
    # governed target is one leash from the estimate, toward the target: 1.2 leashes out.
    a, meas = cruise
    model = a.mpcs["cruise"].model
    z0, j = model.trim.x_named["z"], model.states.index("z")
    leash = a.depth_leash
    x_hat = np.zeros(len(model.states))
    x_hat[j] = side * 2.2 * leash / model.s_x[j]  # scaled state: deviation / scale
    refs = References(depth=z0 + side * 0.2 * leash, heading=model.trim.x_named["psi"],
                      speed=model.trim.x_named["u"])
    r = a._refs(meas, refs, model, x_hat)
    assert r[model.tracked.index("z")] == pytest.approx(side * 1.2 * leash, abs=1e-9)
