"""Modes of a defective matrix (a chain of three integrators, one Jordan block): LAPACK's
left and right eigenvectors are orthogonal (w' v = 0, no participation is defined), and
every state is then given an equal share, never a NaN."""

from __future__ import annotations

import control
import numpy as np

from petrel_ctrl.analysis.modal import modes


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
