"""PETREL's equations written a second time, with NumPy and SciPy, from docs/model.md.

Not petrel_ctrl code: the tests compare the package against this independent evaluation,
so a term dropped, a sign flipped or a reading mis-wired in the package shows up as a
difference.  It is deliberately plain (one state, one control vector, loops over bodies).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation


def Rx(a: float) -> np.ndarray:
    """Rotation about x by a [rad]."""
    return Rotation.from_euler("x", a).as_matrix()


def cross_matrix(a: np.ndarray) -> np.ndarray:
    """S(a) with S(a) b = a x b."""
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def mass_properties(v, m_b: float, l_p: float, gamma: float) -> tuple[float, np.ndarray, np.ndarray]:
    """(m_v [kg], r_G [m], J_B [kg m^2]) of the five bodies (sec. 3, eq. 9, 37-39)."""
    mp, rd = v.mass, v.model
    x_w = -(mp.m_p * mp.lp0 + mp.m_r * mp.l_rx) / mp.m_w          # r_G on k3 at neutral controls
    swing = np.array([0.0, mp.l_rr * np.sin(gamma), mp.l_rr * np.cos(gamma)])
    R = Rx(gamma) if rd.roll_inertia_rotates else np.eye(3)
    pitch_swings = rd.roll_unit == "p+r"
    bodies = [
        (mp.m_h, np.zeros(3), np.diag(mp.J_h)),
        (mp.m_w, np.array([x_w, 0.0, mp.z_w]), np.diag(mp.J_w)),
        (mp.m_p, np.array([mp.lp0 + l_p, 0.0, 0.0]) + (swing if pitch_swings else 0.0),
         R @ np.diag(mp.J_p) @ R.T if pitch_swings else np.diag(mp.J_p)),
        (mp.m_r, np.array([mp.l_rx, 0.0, 0.0]) + swing, R @ np.diag(mp.J_r) @ R.T),
        (m_b, np.array([mp.l_b, 0.0, 0.0]), np.zeros((3, 3))),
    ]
    m_v = sum(m for m, _, _ in bodies)
    r_G = sum(m * r for m, r, _ in bodies) / m_v
    J = sum(Jg + m * (r @ r * np.eye(3) - np.outer(r, r)) for m, r, Jg in bodies)
    return m_v, r_G, J


def added_mass(v) -> np.ndarray:
    """M_A (6, 6) of Table 2 under the readings am_axes (A7) and am_offdiag (A6) (sec. 5)."""
    a, rd = v.added_mass, v.model
    d = [a.l11, a.l22, a.l33, a.l44, a.l55, a.l66]
    l26, l35 = a.l26, a.l35
    if rd.am_axes == "swapped":                 # y-up labels: 2 <-> 3, 5 <-> 6
        d = [d[0], d[2], d[1], d[3], d[5], d[4]]
        l26, l35 = -a.l35, -a.l26
    sign = {"entries": 1.0, "derivatives": -1.0, "drop": 0.0}[rd.am_offdiag]
    M = np.diag(d)
    M[1, 5] = M[5, 1] = sign * l26
    M[2, 4] = M[4, 2] = sign * l35
    return M


def xdot(v, x: np.ndarray, u: np.ndarray) -> np.ndarray:
    """State derivative of the 12 states for controls (m0, lp, gamma_r, n, delta_h, delta_v)."""
    nu, om = x[0:3], x[3:6]
    phi, theta, psi = x[6:9]
    m_b, l_p, gamma, n, dh, dv = u
    rd, c, env = v.model, v.viscous, v.environment
    rho, g, A, l, D = env.rho, env.g, v.geometry.A, v.geometry.l, v.geometry.D

    m_v, r_G, J = mass_properties(v, m_b, l_p, gamma)
    M_RB = np.block([[m_v * np.eye(3), -m_v * cross_matrix(r_G)], [m_v * cross_matrix(r_G), J]])
    M_A = added_mass(v)

    R_nb = Rotation.from_euler("ZYX", [psi, theta, phi]).as_matrix()
    g_b = R_nb.T @ np.array([0.0, 0.0, 1.0])
    P = m_v * (nu + np.cross(om, r_G))
    Pi = J @ om + m_v * np.cross(r_G, nu)
    F_g = (m_v - v.mass.m_displaced) * g * g_b
    M_g = m_v * g * np.cross(r_G, g_b)
    F_prop = np.array([v.propeller.C_F * rho * n * abs(n) * D**4, 0.0, 0.0])
    T_prop = np.array([rd.prop_torque_sign * v.propeller.C_T * rho * n * abs(n) * D**5, 0.0, 0.0])

    V = np.linalg.norm(nu)
    alpha, beta = np.arctan2(nu[2], nu[0]), np.arcsin(nu[1] / V)
    qA = 0.5 * rho * V**2 * A
    pn, qn, rn = (rd.rate_nd * w * l / V for w in om)
    dvf = rd.rudder_factor * dv
    L = l if rd.moment_len == "l" else 1.0
    F_v = qA * np.array([c.X0,
                         rd.y_sign * (c.Y_beta * beta + c.Y_dv * dvf + c.Y_p * pn + c.Y_r * rn),
                         rd.z_sign * (c.Z_alpha * alpha + c.Z_dh * dh + c.Z_q * qn)])
    M_v = qA * L * np.array([c.K_beta * beta + c.K_dv * dvf + c.K_p * pn + c.K_r * rn,
                             c.M_alpha * alpha + c.M_dh * dh + c.M_q * qn,
                             c.N_beta * beta + c.N_dv * dvf + c.N_p * pn + c.N_r * rn])
    if rd.force_frame == "wind":                # R_bw = Ry(-alpha) Rz(beta) (eq. 15)
        R_bw = Rotation.from_euler("y", -alpha).as_matrix() @ Rotation.from_euler("z", beta).as_matrix()
        F_v, M_v = R_bw @ F_v, R_bw @ M_v

    F_A, M_Ak = np.zeros(3), np.zeros(3)
    if rd.am_coriolis != "none":                # Kirchhoff terms (A5)
        p_A, pi_A = M_A[:3] @ np.r_[nu, om], M_A[3:] @ np.r_[nu, om]
        F_A, M_Ak = np.cross(p_A, om), np.cross(pi_A, om)
        if rd.am_coriolis == "full":
            M_Ak = M_Ak + np.cross(p_A, nu)     # the Munk moment

    force = np.cross(P, om) + F_g + F_prop + F_v + F_A
    moment = np.cross(Pi, om) + np.cross(P, nu) + M_g + T_prop + M_v + M_Ak
    nu6_dot = np.linalg.solve(M_RB + M_A, np.r_[force, moment])
    sp, cp, tt, ct = np.sin(phi), np.cos(phi), np.tan(theta), np.cos(theta)
    T = np.array([[1.0, sp * tt, cp * tt], [0.0, cp, -sp], [0.0, sp / ct, cp / ct]])
    return np.r_[nu6_dot, T @ om, R_nb @ nu]
