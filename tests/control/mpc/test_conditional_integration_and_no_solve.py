"""Three small contracts with written-out answers: the conditional anti-windup integrates
while saturated when the error drives the command back out of the limit (and only then);
a QP step on non-finite data does no solve (no iterations, no time, path 'none'); and a
discrete model's frequency response stops at its Nyquist frequency pi / dt."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

from petrel_ctrl import trim
from petrel_ctrl.analysis import frequency_response
from petrel_ctrl.control import mpc
from petrel_ctrl.control.pid import PID, PIDGains, PIDLimits
from petrel_ctrl.errors import InputError


@pytest.mark.parametrize("y, integral_after", [
    (0.5, 1.5 + 0.1 * -0.5),  # e = -0.5 pulls v = 1.5 back under u_max = 1: integrate
    (-0.5, 1.5),              # e = +0.5 would push further into the limit: hold
])
def test_conditional_anti_windup_integrates_only_out_of_the_limit(y, integral_after):
    pid = PID(PIDGains(kp=0.0, ki=1.0), PIDLimits(u_min=-1.0, u_max=1.0, anti_windup="conditional"), h=0.1)
    pid.reset(u0=None)
    pid.integral = 1.5  # v = 1.5, past u_max
    assert pid.step(0.0, y) == 1.0 and pid.saturated
    assert pid.integral == pytest.approx(integral_after, abs=1e-15)


def test_a_step_on_non_finite_data_does_no_solve(r1):
    tp = trim.trim_cruise(r1, 1.5, depth=50.0)
    m = mpc.mpc_model(tp, 0.1, ("delta_h", "delta_v", "n"), ("z", "psi", "u"), {"z": (40.0, 60.0)})
    qp = mpc.LinearMPC(m, mpc.MPCWeights(horizon=10))
    x0 = np.zeros(qp.nx)
    x0[0] = np.nan
    res = qp.solve(x0, np.zeros(qp.nu), np.zeros(qp.nd), np.zeros(3))
    assert res.status is mpc.SolveStatus.NON_FINITE_DATA and res.plan is None
    assert (res.iterations, res.solve_time_s, res.path) == (0, 0.0, "none")


def test_a_discrete_response_stops_at_nyquist():
    dt = 0.5
    sys = control.sample_system(control.tf([1.0], [1.0, 1.0]), dt)
    nyq = math.pi / dt
    assert np.isfinite(frequency_response(sys, np.array([0.1, nyq]))).all()
    with pytest.raises(InputError, match="past the Nyquist frequency pi/dt = 6.283 rad/s"):
        frequency_response(sys, np.array([1.5 * nyq]))
