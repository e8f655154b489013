"""The current profile and the model in a current: known answers (docs/model.md sec. 16)."""

from __future__ import annotations

import numpy as np
import pytest

from petrel_ctrl import model

def test_current_profile_known_answers():
    """current_n: the surface value at and above the surface, linear to the deep value at
    depth_deep, constant below; the vertical component uniform (docs: sec. 16)."""
    c = np.array([0.3, -0.2, 0.1, 0.4, 50.0, 0.02])
    for z, s in ((-5.0, 0.0), (0.0, 0.0), (12.5, 0.25), (25.0, 0.5), (50.0, 1.0), (80.0, 1.0)):
        got = np.array(model.current_n(z, c)).ravel()
        np.testing.assert_allclose(got, [0.3 + (0.1 - 0.3) * s, -0.2 + (0.4 + 0.2) * s, 0.02], rtol=1e-12, atol=1e-15)
    # a step profile (depth_deep = 0): the deep value anywhere below the surface
    step = np.array([0.3, -0.2, 0.1, 0.4, 0.0, -0.01])
    np.testing.assert_allclose(np.array(model.current_n(0.5, step)).ravel(), [0.1, 0.4, -0.01], rtol=1e-12)
    np.testing.assert_allclose(np.array(model.current_n(-0.5, step)).ravel(), [0.3, -0.2, -0.01], rtol=1e-12)


@pytest.mark.parametrize("actuators", [False, True])
def test_a_current_adds_its_velocity_to_the_position_rates_only(r1, actuators):
    f_c = model.dynamics_in_current(r1, actuators)
    f = model.dynamics_with_actuators(r1) if actuators else model.dynamics(r1)
    x = np.r_[0.9, 0.05, 0.1, 0.02, -0.03, 0.04, 0.2, -0.3, 1.0, 5.0, -3.0, 30.0, np.zeros(6 if actuators else 0)]
    u = np.array([0.3, 0.05, 0.4, 9.0, 0.1, -0.2])
    c = np.array([0.3, -0.2, 0.1, 0.4, 60.0, 0.02])
    diff = np.array(f_c(x, u, c)).ravel() - np.array(f(x, u)[0]).ravel()
    expected = np.zeros_like(x)
    expected[9:12] = [0.3 + (0.1 - 0.3) * 0.5, -0.2 + 0.6 * 0.5, 0.02]
    np.testing.assert_allclose(diff, expected, atol=1e-12)
