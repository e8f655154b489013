"""Mode labels of a mode shared between the longitudinal and lateral groups, on a model
whose participation factors are known in closed form, and lateral oscillations named by
whether roll or sway + yaw moves more."""

from __future__ import annotations

import control
import numpy as np
import pytest

from petrel_ctrl.analysis.modal import modes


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
