"""M_RB with any one of its arguments a CasADi symbol (the others numbers): a symbolic
matrix that evaluates to the numeric one (identification makes single parameters symbols)."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from petrel_ctrl import mass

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
