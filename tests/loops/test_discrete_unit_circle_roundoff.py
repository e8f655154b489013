"""A discrete mode on the unit circle is judged by |z|, not by the sign of its continuous
equivalent: ln|z| can round to just below 0 (-1e-17) where |z| rounds to exactly 1, and
the label must then agree with the z-plane verdict."""

from __future__ import annotations

import control
import numpy as np

from petrel_ctrl.analysis.modal import modes


def test_a_rotation_on_the_unit_circle_is_judged_in_the_z_plane():
    disagree = 0  # rotations whose |z| is 1.0 exactly while Re ln z rounds below zero
    for theta in np.linspace(0.1, 3.0, 60):
        c, s = np.cos(theta), np.sin(theta)
        A = np.array([[c, -s], [s, c]])  # z = c +- i s, |z| = 1 up to round-off
        sys = control.ss(A, np.zeros((2, 1)), np.eye(2), np.zeros((2, 1)), 0.5,
                         states=["theta", "q"])
        (m,) = modes(sys)
        on_circle = not abs(m.z) < 1.0
        assert m.stable == (not on_circle)
        assert m.label.startswith("UNSTABLE ") == on_circle, (theta, m.z, m.label)
        if on_circle and m.eigenvalue.real < 0.0:
            disagree += 1
    # the case the test is about must occur (21 of these 60 rotations on numpy's LAPACK)
    assert disagree > 0
