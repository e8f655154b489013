"""An integrator mode is named after the heading or depth only when that group carries more
than half of it; shared half and half it is neutral."""

from __future__ import annotations

import control
import numpy as np

from petrel_ctrl.analysis.modal import modes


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
