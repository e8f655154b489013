"""An integrating plant with a lightly damped mode, G = (s + 0.2) / (s (s^2 + 0.1 s + 1)):
rate feedback leaves the integrator where it is (the derivative's s cancels its 1/s) and
damps the mode, so the tuner's damping derivative exists, and the PID built around it is
checked on the loop written out as polynomials: closed-loop roots, their damping and the
phase margin from a dense scan of L(j w), none of it through python-control.  With two
integrators the second must move: rate feedback that leaves it in the right half-plane is
no damping design."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

from petrel_ctrl.control.tuning import LoopTarget, tune_pid
from petrel_ctrl.control.tuning.design import _damping_derivative

OSC = [1.0, 0.1, 1.0]  # the lightly damped mode, s^2 + 0.1 s + 1
NUM = np.array([1.0, 0.2])
DEN = np.polymul([1.0, 0.0], OSC)


def _plant():
    return control.tf(NUM, DEN)


def _least_damping(roots):
    osc = [p for p in roots if p.imag > 1e-9]
    return min((-p.real / abs(p) for p in osc), default=1.0)


def test_rate_feedback_damps_the_mode_and_leaves_the_integrator():
    target = LoopTarget()
    kd, t_f, zeta_r, w_r, zeta_in = _damping_derivative(_plant(), 0.0, target)
    assert w_r == pytest.approx(1.0) and zeta_r == pytest.approx(0.05)
    # 1 + kd s / (t_f s + 1) G = 0  <=>  s [(t_f s + 1)(s^2 + 0.1 s + 1) + kd (s + 0.2)] = 0
    inner = np.polyadd(np.polymul([t_f, 1.0], OSC), kd * NUM)
    roots = np.roots(inner)
    assert np.all(roots.real < 0)
    assert zeta_in == pytest.approx(_least_damping(roots), abs=1e-9)
    assert zeta_in > 5 * zeta_r
    k_gm = 10 ** (target.gain_margin_db / 20)  # stable with the gain margin's extra gain too
    assert np.all(np.roots(np.polyadd(np.polymul([t_f, 1.0], OSC), k_gm * kd * NUM)).real < 0)


def test_the_pid_around_it_meets_the_target_on_the_written_out_loop():
    target = LoopTarget(phase_margin_deg=60.0, min_damping=0.25)
    loop = tune_pid(_plant(), target)
    assert loop.explanation.startswith("PID with the derivative chosen first for damping")
    g = loop.gains
    # C = [kp s (t_f s + 1) + ki (t_f s + 1) + kd s^2] / [s (t_f s + 1)]
    c_num = np.polyadd(np.polyadd(g.kp * np.polymul([1.0, 0.0], [g.t_f, 1.0]), g.ki * np.array([g.t_f, 1.0])),
                       [g.kd, 0.0, 0.0])
    c_den = np.polymul([1.0, 0.0], [g.t_f, 1.0])
    char = np.polyadd(np.polymul(c_den, DEN), np.polymul(c_num, NUM))
    roots = np.roots(char)
    assert np.all(roots.real < 0)
    assert _least_damping(roots) >= 0.25 - 1e-9
    w = np.geomspace(1e-3, 1e3, 200001)
    s = 1j * w
    L = np.polyval(c_num, s) * np.polyval(NUM, s) / (np.polyval(c_den, s) * np.polyval(DEN, s))
    i = np.flatnonzero(np.diff(np.sign(np.abs(L) - 1.0)))
    assert len(i) >= 1
    pm = min(180.0 + math.degrees(np.angle(L[k])) for k in i)
    assert pm >= 60.0 - 1.0


def test_a_second_integrator_must_move_under_rate_feedback():
    """Two integrators: the derivative's s cancels one, the other stays in the inner loop
    1 + kd s / (t_f s + 1) G, whose roots are then 0 and those of
    p(s) = (t_f s + 1) s (s^2 + 0.1 s + 1) + kd N(s).  With N = (s + 0.2)^2 rate feedback
    moves the second integrator's root into the left half-plane and damps the mode; with
    N = (s + 0.2)(s - 0.05), p(0) = -0.01 kd < 0 < p(+inf): a real root in the right
    half-plane for every kd > 0, so there is no damping derivative to propose."""
    target = LoopTarget()
    den = np.polymul([1.0, 0.0], DEN)  # s^2 (s^2 + 0.1 s + 1)
    num = np.polymul([1.0, 0.2], [1.0, 0.2])
    kd, t_f, zeta_r, w_r, zeta_in = _damping_derivative(control.tf(num, den), 0.0, target)
    assert w_r == pytest.approx(1.0) and zeta_r == pytest.approx(0.05)
    roots = np.roots(np.polyadd(np.polymul([t_f, 1.0], DEN), kd * num))
    assert np.all(roots.real < 0)
    assert zeta_in == pytest.approx(_least_damping(roots), abs=1e-9) and zeta_in > zeta_r
    nmp = np.polymul([1.0, 0.2], [1.0, -0.05])
    for h in (0.0, 0.5):
        assert _damping_derivative(control.tf(nmp, den), h, target) is None
