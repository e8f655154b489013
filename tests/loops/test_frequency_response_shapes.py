"""frequency_response returns one value per frequency, continuous or discrete, for a scalar
frequency too, and a discrete model's equals its z-transform evaluated on the unit circle."""

from __future__ import annotations

import cmath

import control
import numpy as np
import pytest

from petrel_ctrl.analysis.channels import frequency_response


@pytest.mark.parametrize("omega", [0.3, [0.3], np.array([0.1, 0.3, 1.0])])
def test_one_value_per_frequency(omega):
    G = control.tf([1.0], [2.0, 1.0])
    Gd = control.tf([0.2], [1.0, -0.8], 0.5)
    n = np.size(omega)
    for sys in (G, Gd):
        r = frequency_response(sys, omega)
        assert r.shape == (n,)
    w = np.atleast_1d(omega).astype(float)
    np.testing.assert_allclose(frequency_response(Gd, omega), [0.2 / (cmath.exp(0.5j * x) - 0.8) for x in w],
                               rtol=1e-12)
    np.testing.assert_allclose(frequency_response(G, omega), [1.0 / (2j * x + 1.0) for x in w], rtol=1e-12)
