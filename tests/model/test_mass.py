"""Mass distribution (eq. 9, 37-39) against docs/model.md sec. 3 and physical invariants."""

from __future__ import annotations

import warnings

import casadi as ca
import numpy as np
import pytest
import spec_model

from petrel_ctrl import linearization as lin
from petrel_ctrl import mass, trim


def test_neutral_mass_properties_match_model_md(r1):
    m_v, r_G, J = mass.mass_properties(r1, 0.0, 0.0, 0.0)
    assert m_v == pytest.approx(130.0)
    # docs/model.md sec. 3: r_G = [0, 0, 0.0181] m; J_B ~ [[1.49, 0, 0.70], [0, 93.36, 0], [0.70, 0, 92.42]]
    np.testing.assert_allclose(r_G, [0.0, 0.0, 0.0181], atol=5e-5)
    np.testing.assert_allclose(J, [[1.49, 0, 0.70], [0, 93.36, 0], [0.70, 0, 92.42]], atol=6e-3)


def test_x_w_puts_the_cg_under_the_cb(r1, reading_b):
    for v in (r1, reading_b):
        assert mass.r_cg_b(v, 0.0, 0.0, 0.0)[0] == pytest.approx(0.0, abs=1e-15)
        assert mass.r_cg_b(v, 0.0, 0.0, 0.0)[1] == pytest.approx(0.0, abs=1e-15)


def test_controls_move_the_cg_the_documented_way(r1, reading_b):
    # + ballast and + l_p move G forward (nose down); + gamma_r moves it to starboard.
    base = mass.r_cg_b(r1, 0.0, 0.0, 0.0)
    assert mass.r_cg_b(r1, 0.5, 0.0, 0.0)[0] > base[0]
    assert mass.r_cg_b(r1, 0.0, 0.05, 0.0)[0] == pytest.approx(9 * 0.05 / 130)
    y_r1 = mass.r_cg_b(r1, 0.0, 0.0, 0.35)[1]
    y_b = mass.r_cg_b(reading_b, 0.0, 0.0, 0.35)[1]
    assert y_r1 == pytest.approx(3 * 0.045 * np.sin(0.35) / 130)
    assert y_b == pytest.approx(12 * 0.045 * np.sin(0.35) / 130)  # A14 'p+r': 12 kg swing


@pytest.mark.parametrize("u", [(0, 0, 0), (0.7, 0.2, 1.5), (-0.7, -0.2, -1.5)])
def test_mass_matrix_is_symmetric_positive_definite(r1, u):
    m_v, r_G, J = mass.mass_properties(r1, *u)
    M = mass.M_RB(m_v, r_G, J)
    np.testing.assert_allclose(M, M.T, atol=1e-12)
    assert np.all(np.linalg.eigvalsh(M) > 0)
    # The parallel-axis tensor equals sum m (|r|^2 I - r r^T) + J_G (eq. 39)
    total = sum(
        np.array(Jg) + m * (np.dot(np.ravel(r), np.ravel(r)) * np.eye(3) - np.outer(np.ravel(r), np.ravel(r)))
        for m, r, Jg in ((float(m), np.array(r, dtype=float), np.array(Jg, dtype=float))
                         for m, r, Jg in mass.bodies(r1, *u))
    )
    np.testing.assert_allclose(J, total, atol=1e-12)


# -- against the independent evaluation of eq. 9, 37-39 in tests/spec_model.py, on a vehicle
#    whose every mass field differs from the bundled one, so that a term dropped, a sign
#    flipped or a field swapped in petrel_ctrl.mass shows.


@pytest.fixture(scope="module")
def odd_mass(r1):
    """R1 with every mass field moved off its bundled value (asymmetric own inertias)."""
    from dataclasses import replace
    m = replace(r1.mass, m_h=97.0, m_w=19.5, m_p=8.0, m_r=4.0, l_b=1.1, lp0=0.42, l_rx=0.7, l_rr=0.06,
                z_w=0.11, J_h=(1.1, 80.0, 81.0), J_w=(0.2, 0.5, 0.6), J_p=(0.03, 0.07, 0.09),
                J_r=(0.011, 0.013, 0.017))
    return replace(r1, mass=m)


@pytest.mark.parametrize("roll_unit", ["r", "p+r"])
@pytest.mark.parametrize("rotates", [True, False])
@pytest.mark.parametrize("u", [(0.0, 0.0, 0.0), (0.8, 0.17, 1.1), (-0.6, -0.09, -0.7)])
def test_mass_properties_equal_an_independent_evaluation(odd_mass, roll_unit, rotates, u):
    from dataclasses import replace
    v = replace(odd_mass, model=replace(odd_mass.model, roll_unit=roll_unit, roll_inertia_rotates=rotates))
    m_ref, rG_ref, J_ref = spec_model.mass_properties(v, *u)
    m_v, r_G, J = mass.mass_properties(v, *u)
    assert float(m_v) == pytest.approx(m_ref, rel=1e-14)
    np.testing.assert_allclose(r_G, rG_ref, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(J, J_ref, rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("u", [(0.8, 0.17, 1.1), (-0.6, -0.09, -0.7)])
def test_symbolic_mass_properties_evaluate_to_the_numeric_ones(odd_mass, u):
    from dataclasses import replace

    import casadi as ca
    v = replace(odd_mass, model=replace(odd_mass.model, roll_unit="p+r", roll_inertia_rotates=True))
    s = ca.SX.sym("s", 3)
    m_v, r_G, J = mass.mass_properties(v, s[0], s[1], s[2])
    f = ca.Function("f", [s], [m_v, r_G, J, mass.M_RB(m_v, r_G, J)])
    m_n, rG_n, J_n = mass.mass_properties(v, *u)
    out = [np.array(o) for o in f(np.array(u))]
    assert out[0].item() == pytest.approx(float(m_n), rel=1e-14)
    np.testing.assert_allclose(out[1].ravel(), rG_n, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(out[2], J_n, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(out[3], mass.M_RB(m_n, rG_n, J_n), rtol=1e-12, atol=1e-14)


def test_rigid_body_mass_matrix_maps_velocities_to_momenta():
    """M_RB [nu; Omega] = [m (nu + Omega x r_G); m r_G x nu + J Omega] (eq. 25-28)."""
    m, r_G = 131.5, np.array([0.03, -0.02, 0.05])
    J = np.array([[2.0, 0.1, 0.3], [0.1, 90.0, -0.2], [0.3, -0.2, 91.0]])
    nu, om = np.array([1.2, -0.3, 0.4]), np.array([0.05, -0.1, 0.2])
    M = np.asarray(mass.M_RB(m, r_G, J))
    expected = np.concatenate([m * (nu + np.cross(om, r_G)), m * np.cross(r_G, nu) + J @ om])
    np.testing.assert_allclose(M @ np.concatenate([nu, om]), expected, rtol=1e-13)


# --- test_mass_symbolic -----------------------------------------------------------
# M_RB with any one of its arguments a CasADi symbol (the others numbers): a symbolic
# matrix that evaluates to the numeric one (identification makes single parameters symbols).

M_V, R_G = 131.5, np.array([0.03, -0.02, 0.05])
J_B = np.array([[2.0, 0.1, 0.3], [0.1, 90.0, -0.2], [0.3, -0.2, 91.0]])


@pytest.mark.parametrize("which", ["m_v", "r_G", "J_B"])
def test_one_symbolic_argument_gives_a_symbolic_matrix(which):
    numeric = np.asarray(mass.M_RB(M_V, R_G, J_B))
    args = {"m_v": M_V, "r_G": R_G, "J_B": J_B}
    shape = {"m_v": (1, 1), "r_G": (3, 1), "J_B": (3, 3)}[which]
    s = ca.SX.sym("s", *shape)
    args[which] = s
    M = mass.M_RB(args["m_v"], args["r_G"], args["J_B"])
    assert isinstance(M, ca.SX) and M.shape == (6, 6)
    value = {"m_v": M_V, "r_G": R_G, "J_B": J_B}[which]
    got = np.array(ca.Function("M", [s], [M])(np.reshape(value, shape, order="F")))
    np.testing.assert_allclose(got, numeric, rtol=1e-14)


@pytest.mark.parametrize("which", [0, 1, 2], ids=["m_b", "l_p", "gamma_r"])
def test_one_symbolic_control_gives_symbolic_mass_properties(r1, which):
    u = [0.4, 0.1, 0.6]
    numeric = mass.mass_properties(r1, *u)
    s = ca.SX.sym("s")
    args = list(u)
    args[which] = s
    out = mass.mass_properties(r1, *args)
    assert all(isinstance(o, ca.SX) for o in out[1:])
    got = ca.Function("mp", [s], list(out))(u[which])
    for g, n in zip(got, numeric):
        np.testing.assert_allclose(np.array(g).reshape(np.shape(n)), n, rtol=1e-13, atol=1e-15)


# --- test_mass_contract -----------------------------------------------------------
# Shapes and warnings of the numeric mass-distribution and Jacobian paths, which the
# numbers alone cannot show (CasADi broadcasts a 3x1 zero against a 3x3 in a sum, and
# np.ravel on a CasADi matrix works today through a legacy path CasADi says will change).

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
