"""A PID reset without a measurement starts from y = 0: the first sample at y = 0 has no
derivative kick (and no low-pass transient), and a bumpless reset to u0 with the default
measurement gives u0 at (r, y) = (0, 0)."""

from __future__ import annotations

import pytest

from petrel_ctrl.control.pid import PID, PIDGains, PIDLimits

GAINS = PIDGains(kp=2.0, ki=0.5, kd=3.0, t_f=0.2, t_y=0.3)


def _pid():
    return PID(GAINS, PIDLimits(u_min=-10.0, u_max=10.0), h=0.1, u_ff=0.4)


def test_a_reset_without_y_has_no_derivative_kick_at_y_zero():
    pid = _pid()
    pid.step(1.0, 5.0)  # leave state behind
    pid.reset()
    assert pid.step(0.0, 0.0) == pytest.approx(0.4, abs=1e-15)  # u_ff alone


def test_a_bumpless_reset_without_y_gives_u0_at_the_origin():
    pid = _pid()
    pid.step(1.0, 5.0)
    pid.reset(u0=-1.3)
    assert pid.step(0.0, 0.0) == pytest.approx(-1.3, abs=1e-12)
