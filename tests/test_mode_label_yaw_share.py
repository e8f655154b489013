"""A lateral oscillation is named by whether roll or sway + yaw moves more: a mode whose
yaw share (not its sway share) outweighs the roll is the Dutch-roll-like mode."""

from __future__ import annotations

import control
import numpy as np
import pytest

from petrel_ctrl.analysis.modal import modes


def test_a_yaw_heavy_oscillation_with_more_roll_than_sway_is_dutch_roll_like():
    # states phi, v, r.  The oscillatory pair's participation from numpy's right
    # eigenvectors and their inverse (not the left eigenvectors modes() uses): roll 0.39,
    # sway 0.20, yaw 0.41 -- roll outweighs sway alone, sway + yaw (0.61) outweigh roll
    A = np.array([[-0.8, 0.2, -0.7], [0.5, -0.9, -0.3], [0.7, -0.3, -0.9]])
    lam, V = np.linalg.eig(A)
    P = np.abs(V * np.linalg.inv(V).T)
    P /= P.sum(axis=0)
    i = int(np.argmax(lam.imag))
    roll, sway, yaw = P[:, i]
    assert roll == pytest.approx(0.391, abs=1e-3) and sway == pytest.approx(0.202, abs=1e-3)
    assert yaw == pytest.approx(0.407, abs=1e-3)
    sys = control.ss(A, np.zeros((3, 1)), np.eye(3), np.zeros((3, 1)), states=["phi", "v", "r"])
    (osc,) = [m for m in modes(sys) if m.period is not None]
    assert osc.eigenvalue == pytest.approx(lam[i])
    assert osc.participation["r"] == pytest.approx(yaw) and osc.participation["phi"] == pytest.approx(roll)
    assert osc.label == "sway-yaw (Dutch-roll-like)"
