"""Shapes and warnings of the numeric mass-distribution and Jacobian paths, which the
numbers alone cannot show (CasADi broadcasts a 3x1 zero against a 3x3 in a sum, and
np.ravel on a CasADi matrix works today through a legacy path CasADi says will change)."""

from __future__ import annotations

import warnings

import numpy as np

from petrel_ctrl import linearization as lin
from petrel_ctrl import mass, trim


def test_every_body_has_a_position_vector_and_a_3x3_inertia(r1):
    bodies = mass.bodies(r1, 0.3, 0.01, 0.2)
    assert len(bodies) == 5
    for m, r, J in bodies:
        assert np.shape(np.array(r, dtype=float)) in ((3, 1), (3,))
        assert np.array(J, dtype=float).shape == (3, 3)
    # the ballast is a point mass: no inertia of its own
    np.testing.assert_array_equal(np.array(bodies[-1][2], dtype=float), np.zeros((3, 3)))


def test_numeric_mass_properties_are_plain_arrays_without_warnings(r1):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # CasADi's FutureWarning on a numpy call on a DM included
        r = mass.r_cg_b(r1, 0.3, 0.01, 0.2)
        m_v, r_G, J = mass.mass_properties(r1, 0.3, 0.01, 0.2)
    assert isinstance(r, np.ndarray) and r.dtype == np.float64 and r.shape == (3,)
    np.testing.assert_array_equal(r, r_G)
    assert isinstance(J, np.ndarray) and J.shape == (3, 3)


def test_jacobians_default_to_the_model_without_actuators(r1):
    tp = trim.trim_cruise(r1, n=13.3)
    A, B, Cy, Dy = lin.jacobians(tp)
    assert A.shape == (12, 12) and B.shape == (12, 6)
    assert Cy.shape == (len(lin.EXTRA_OUTPUTS), 12) and Dy.shape == (len(lin.EXTRA_OUTPUTS), 6)
    Aa = lin.jacobians(tp, actuators=True)[0]
    assert Aa.shape == (18, 18)
    np.testing.assert_allclose(Aa[:12, :12], A, rtol=1e-12, atol=1e-12)
