"""Modal analysis (analysis.modal): mode labels on marginal and coupled systems, integrator
names, defective matrices, python-control's unspecified timebase, and the arguments refused."""

from __future__ import annotations

import re

import control
import numpy as np
import pytest

from petrel_ctrl import trim
from petrel_ctrl.analysis.modal import modes
from petrel_ctrl.errors import InputError
from petrel_ctrl.linearization import linearize


# --- test_mode_labels_marginal ----------------------------------------------------
# Mode labels on the stability boundary itself, and the modes of a trim point, which are
# those of its linearisation without the four ignorable states.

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


# --- test_mode_labels_coupled -----------------------------------------------------
# Mode labels of a mode shared between the longitudinal and lateral groups, on a model
# whose participation factors are known in closed form, and lateral oscillations named by
# whether roll or sway + yaw moves more.

def test_a_heave_sway_mode_is_labelled_by_its_larger_share_and_coupled():
    # symmetric A: the left and right eigenvectors coincide, so participation is v_k^2.
    # A = [[-1, 0.6], [0.6, -1.5]] (states w, v): eigenvalues -0.6 and -1.9; for -0.6,
    # v = (3, 2) / sqrt(13): heave 9/13, sway 4/13 (both > 0.25: coupled)
    A = np.array([[-1.0, 0.6], [0.6, -1.5]])
    sys = control.ss(A, np.zeros((2, 1)), np.eye(2), np.zeros((2, 1)), states=["w", "v"])
    slow, fast = modes(sys)
    assert slow.eigenvalue == pytest.approx(-0.6) and fast.eigenvalue == pytest.approx(-1.9)
    assert slow.participation["w"] == pytest.approx(9 / 13) and slow.participation["v"] == pytest.approx(4 / 13)
    # heave outweighs sway: a longitudinal, aperiodic mode whose surge share (0) is not the
    # largest: heave-pitch; and the other way round for the fast mode
    assert slow.label == "heave-pitch, coupled"
    assert fast.label == "sway-yaw, coupled"


def _lateral_oscillation(A):
    """(eigenvalue, roll, sway, yaw shares, the mode modes() reports) of the oscillatory pair
    of a phi, v, r model; the shares from numpy's right eigenvectors and their inverse, not
    the left eigenvectors modes() uses."""
    lam, V = np.linalg.eig(A)
    P = np.abs(V * np.linalg.inv(V).T)
    P /= P.sum(axis=0)
    i = int(np.argmax(lam.imag))
    sys = control.ss(A, np.zeros((3, 1)), np.eye(3), np.zeros((3, 1)), states=["phi", "v", "r"])
    (osc,) = [m for m in modes(sys) if m.period is not None]
    return lam[i], *P[:, i], osc


def test_an_oscillation_more_sway_and_yaw_than_roll_is_dutch_roll_like():
    # roll 0.36, sway 0.50, yaw 0.14 -- roll alone is the largest state group, but sway +
    # yaw outweigh it
    lam, roll, sway, yaw, osc = _lateral_oscillation(
        np.array([[-0.4, 0.6, -0.5], [-0.3, -0.2, 0.1], [-0.8, -0.2, -1.0]]))
    assert roll == pytest.approx(0.359, abs=1e-3) and sway == pytest.approx(0.5, abs=1e-3)
    assert osc.eigenvalue == pytest.approx(lam)
    assert osc.participation["phi"] == pytest.approx(roll) and osc.participation["v"] == pytest.approx(sway)
    assert osc.label == "sway-yaw (Dutch-roll-like)"


def test_a_yaw_heavy_oscillation_with_more_roll_than_sway_is_dutch_roll_like():
    # roll 0.39, sway 0.20, yaw 0.41 -- roll outweighs sway alone, sway + yaw (0.61) outweigh
    # roll: the yaw share, not the sway share, decides it
    lam, roll, sway, yaw, osc = _lateral_oscillation(
        np.array([[-0.8, 0.2, -0.7], [0.5, -0.9, -0.3], [0.7, -0.3, -0.9]]))
    assert roll == pytest.approx(0.391, abs=1e-3) and sway == pytest.approx(0.202, abs=1e-3)
    assert yaw == pytest.approx(0.407, abs=1e-3)
    assert osc.eigenvalue == pytest.approx(lam)
    assert osc.participation["r"] == pytest.approx(yaw) and osc.participation["phi"] == pytest.approx(roll)
    assert osc.label == "sway-yaw (Dutch-roll-like)"


# --- test_modal_defective ---------------------------------------------------------
# Modes of a defective matrix (a chain of three integrators, one Jordan block): LAPACK's
# left and right eigenvectors are orthogonal (w' v = 0, no participation is defined), and
# every state is then given an equal share, never a NaN.

def test_a_jordan_block_gets_finite_equal_participations():
    A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0]])
    sys = control.ss(A, np.zeros((3, 1)), np.eye(3), 0, states=["z", "w", "q"])
    ms = modes(sys)
    assert len(ms) == 3
    for m in ms:
        p = np.array(list(m.participation.values()))
        assert np.all(np.isfinite(p)) and abs(p.sum() - 1.0) < 1e-12
        assert m.eigenvalue == 0
    assert any(np.allclose(list(m.participation.values()), 1 / 3) for m in ms)


# --- test_integrator_labels -------------------------------------------------------
# An integrator mode is named after the heading or depth only when that group carries more
# than half of it; shared half and half it is neutral.

def _integrator(A, states):
    sys = control.ss(np.asarray(A, dtype=float), np.zeros((2, 1)), np.eye(2), np.zeros((2, 1)), states=states)
    (m,) = [m for m in modes(sys) if abs(m.eigenvalue) < 1e-8]
    return m


def test_half_and_half_is_neutral():
    # symmetric A = [[-1, 1], [1, -1]]: the zero mode's eigenvector is (1, 1)/sqrt(2), its
    # participation exactly 1/2 in each state
    m = _integrator([[-1.0, 1.0], [1.0, -1.0]], ["z", "psi"])
    assert m.participation == {"z": 0.5, "psi": 0.5}
    assert m.label == "neutral (integrator)"


def test_a_depth_integrator_with_all_of_the_mode_is_named():
    # z' = w, w' = -w: the zero mode is all depth (right eigenvector (1, 0), left (1, 1))
    m = _integrator([[0.0, 1.0], [0.0, -1.0]], ["z", "w"])
    assert m.participation["z"] == 1.0 and m.label == "depth (integrator)"


# --- test_modes_unspecified_timebase ----------------------------------------------
# A model with python-control's unspecified timebase (dt = None) is analysed as a
# continuous one; dt = True (discrete, no period) is refused.

A = np.array([[-0.5, 1.0], [-1.0, -0.5]])


def _sys(dt):
    return control.ss(A, np.zeros((2, 1)), np.eye(2), np.zeros((2, 1)), dt, states=["q", "theta"])


def test_dt_none_is_continuous():
    a, b = modes(_sys(None)), modes(_sys(0))
    assert [m.eigenvalue for m in a] == [m.eigenvalue for m in b]
    assert a[0].eigenvalue == pytest.approx(-0.5 + 1j) and a[0].dt == 0.0 and a[0].z is None


def test_dt_true_is_refused():
    with pytest.raises(InputError, match=r"unspecified sample time \(dt=True\)"):
        modes(_sys(True))


# --- test_modes_arguments ---------------------------------------------------------
# modes() reads named states from a state-space model or a trim point: a transfer function
# (no state names to label by) and a non-finite A matrix are named errors, not an
# AttributeError or SciPy's ValueError.

def test_a_transfer_function_is_refused_with_what_it_is():
    with pytest.raises(InputError, match=re.escape("modes: expected a control.StateSpace with named states or a "
                                                   "TrimPoint, got TransferFunction")):
        modes(control.tf([1.0], [1.0, 1.0]))


def test_non_finite_entries_of_a_are_located():
    A = np.array([[-1.0, np.nan], [0.0, np.inf]])
    sys = control.ss(A, np.ones((2, 1)), np.eye(2), np.zeros((2, 1)), states=["u", "w"])
    with pytest.raises(InputError, match=re.escape("modes: the model's A matrix has non-finite entries at "
                                                   "[(0, 1), (1, 1)]")):
        modes(sys)


def test_a_static_gain_has_no_modes():
    assert modes(control.ss(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), [[2.0]])) == []
