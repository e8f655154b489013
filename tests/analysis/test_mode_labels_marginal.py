"""Mode labels on the stability boundary itself, and the modes of a trim point, which are
those of its linearisation without the four ignorable states."""

from __future__ import annotations

import control
import numpy as np
import pytest

from petrel_ctrl import trim
from petrel_ctrl.analysis.modal import modes
from petrel_ctrl.linearization import linearize

# a rotation by 90 deg: eigenvalues +-i exactly (continuous: an undamped oscillator) and,
# as a discrete matrix, z = +-i on the unit circle, |z| = 1 to the last bit
_ROT = np.array([[0.0, -1.0], [1.0, 0.0]])


@pytest.mark.parametrize("dt", [0.0, 0.5])
def test_an_undamped_oscillation_is_not_stable_and_its_label_says_so(dt):
    # not asymptotically stable (re = 0, or |z| = 1): the label must agree with .stable
    sys = control.ss(_ROT, np.zeros((2, 1)), np.eye(2), np.zeros((2, 1)), dt,
                     states=["theta", "q"])
    (m,) = modes(sys)
    assert m.eigenvalue.real == 0.0
    assert not m.stable and not m.integrator
    assert m.label.startswith("UNSTABLE "), m.label
    if dt:
        # ln(i) / dt = i pi / (2 dt)
        assert m.eigenvalue.imag == pytest.approx(np.pi / (2 * dt))


def test_a_damped_oscillation_just_inside_is_not_labelled_unstable():
    A = np.array([[-1e-6, -1.0], [1.0, -1e-6]])
    sys = control.ss(A, np.zeros((2, 1)), np.eye(2), np.zeros((2, 1)), states=["theta", "q"])
    (m,) = modes(sys)
    assert m.stable and not m.label.startswith("UNSTABLE")


def test_the_modes_of_a_trim_point_are_those_without_the_ignorable_states(r1):
    tp = trim.trim_cruise(r1, speed=1.5)
    got = modes(tp)
    ref = modes(linearize(tp, drop=("x", "y", "z", "psi")))
    # 8 states (u v w p q r phi theta): no zero eigenvalue of x, y, z or psi
    assert sorted(np.round([m.eigenvalue for m in got], 10), key=lambda c: (c.real, c.imag)) == \
        sorted(np.round([m.eigenvalue for m in ref], 10), key=lambda c: (c.real, c.imag))
    assert not any(m.integrator for m in got)
    for m in got:
        assert set(m.participation) == {"u", "v", "w", "p", "q", "r", "phi", "theta"}


def test_modes_come_slowest_first_with_their_time_constants_and_periods():
    # block diagonal: -3, -0.5 +- 2j, -0.1, and -0.5 +- 1j (ties on |re| broken by wn)
    A = np.zeros((6, 6))
    A[0, 0] = -3.0
    A[1:3, 1:3] = [[-0.5, 2.0], [-2.0, -0.5]]
    A[3, 3] = -0.1
    A[4:6, 4:6] = [[-0.5, 1.0], [-1.0, -0.5]]
    sys = control.ss(A, np.zeros((6, 1)), np.eye(6), np.zeros((6, 1)),
                     states=["u", "w", "q", "v", "p", "r"])
    ms = modes(sys)
    assert [m.eigenvalue for m in ms] == pytest.approx([-0.1, -0.5 + 1j, -0.5 + 2j, -3.0])
    assert [m.time_constant for m in ms] == pytest.approx([10.0, 2.0, 2.0, 1 / 3])
    assert ms[0].period is None and ms[3].period is None
    assert ms[1].period == pytest.approx(2 * np.pi) and ms[2].period == pytest.approx(np.pi)
    assert ms[2].wn == pytest.approx(np.hypot(0.5, 2.0))
    assert ms[2].zeta == pytest.approx(0.5 / np.hypot(0.5, 2.0))
