"""Loads on PETREL: added mass, viscous forces, propeller, gravity and buoyancy.

All functions build CasADi expressions (they also evaluate on floats) and return body-frame
components about the centre of buoyancy: forces [N], moments [N m].  Equation numbers are
the paper's; readings are those of docs/model.md (sec. 5-8) selected in ``vehicle.model``.
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

from .frames import R_bw
from .params import Vehicle

__all__ = [
    "V_EPS",
    "added_mass_matrix",
    "added_mass_coriolis",
    "flow_angles",
    "viscous_loads",
    "propeller_loads",
    "restoring_loads",
]

#: Speed regularisation [m/s].  alpha and beta are undefined at zero speed (docs/model.md
#: sec. 15); with this offset they are 0 there, every load stays finite and smooth, and the
#: relative change of alpha at the paper's 0.01 m/s initial speed is below 1e-8.
V_EPS = 1e-6


def added_mass_matrix(vehicle: Vehicle) -> np.ndarray:
    """Added-mass matrix M_A, shape (6, 6), positive-definite convention (eq. 20, Table 2).

    Readings: ``am_axes`` (A7) relabels Table 2 from y-up axes; ``am_offdiag`` (A6)
    takes l26, l35 as entries, as derivatives (both flip sign) or drops them.
    """
    a, rd = vehicle.added_mass, vehicle.model
    l11, l22, l33, l44, l55, l66, l26, l35 = (
        a.l11, a.l22, a.l33, a.l44, a.l55, a.l66, a.l26, a.l35,
    )
    if rd.am_axes == "swapped":
        l22, l33, l55, l66 = l33, l22, l66, l55
        l26, l35 = -a.l35, -a.l26
    if rd.am_offdiag == "derivatives":
        l26, l35 = -l26, -l35
    elif rd.am_offdiag == "drop":
        l26, l35 = 0.0, 0.0
    M = np.diag([l11, l22, l33, l44, l55, l66])
    M[1, 5] = M[5, 1] = l26
    M[2, 4] = M[4, 2] = l35
    return M


def added_mass_coriolis(vehicle: Vehicle, nu_b: Any, omega_b: Any) -> tuple[Any, Any]:
    """Added-mass Coriolis force and moment (Kirchhoff; reading A5 ``am_coriolis``).

    With p_A = M_A[:3] nu6 and pi_A = M_A[3:] nu6: ``none`` gives zero (eq. 20 lists only
    acceleration terms); ``no_munk`` adds p_A x Omega and pi_A x Omega; ``full`` also adds the
    Munk moment p_A x nu (Fossen's C_A).
    """
    mode = vehicle.model.am_coriolis
    if mode == "none":
        return ca.DM.zeros(3), ca.DM.zeros(3)
    M_A = ca.DM(added_mass_matrix(vehicle))
    nu6 = ca.vertcat(nu_b, omega_b)
    p_A = ca.mtimes(M_A[:3, :], nu6)
    pi_A = ca.mtimes(M_A[3:, :], nu6)
    force = ca.cross(p_A, omega_b)
    moment = ca.cross(pi_A, omega_b)
    if mode == "full":
        moment = moment + ca.cross(p_A, nu_b)
    return force, moment


def flow_angles(nu_b: Any) -> tuple[Any, Any, Any]:
    """Speed V [m/s], attack angle alpha and sideslip beta [rad] (eq. 15-16).

    alpha = atan2(w, u) and beta = atan2(v, sqrt(u^2 + w^2)), written in the half-angle
    form 2 atan(w / (sqrt(u^2 + w^2) + u)) with :data:`V_EPS` so that both are smooth and
    finite at zero speed (exact to ~1e-12 relative elsewhere).
    """
    u, v, w = nu_b[0], nu_b[1], nu_b[2]
    V = ca.sqrt(u**2 + v**2 + w**2 + V_EPS**2)
    uw = ca.sqrt(u**2 + w**2 + V_EPS**2)
    alpha = 2 * ca.atan(w / (uw + u))
    beta = ca.atan(v / uw)
    return V, alpha, beta


def viscous_loads(
    vehicle: Vehicle, nu_b: Any, omega_b: Any, delta_h: Any, delta_v: Any
) -> tuple[Any, Any]:
    """Viscous force and moment, body frame (eq. 17-19; docs/model.md sec. 8).

    X = qA X0, Y = y_sign qA (Y_b beta + Y_dv dv + Y_p p' + Y_r r'),
    Z = z_sign qA (Z_a alpha + Z_dh dh + Z_q q'), K, M, N = qA L (...), with qA = rho V^2 A / 2,
    rates p' = p l k / V (k = ``rate_nd``) and L = l (``moment_len``).  With
    ``force_frame = 'wind'`` the six numbers are wind-axis components rotated by R_bw.
    """
    c, rd = vehicle.viscous, vehicle.model
    rho, A, l = vehicle.environment.rho, vehicle.geometry.A, vehicle.geometry.l
    V, alpha, beta = flow_angles(nu_b)
    V2 = nu_b[0] ** 2 + nu_b[1] ** 2 + nu_b[2] ** 2
    qA = 0.5 * rho * A * V2
    # qA * C * (p l k / V) = (rho A l k / 2) V C p: written with V2 / V so nothing divides by 0.
    qA_rate = 0.5 * rho * A * l * rd.rate_nd * V2 / V
    p, q, r = omega_b[0], omega_b[1], omega_b[2]
    dv = rd.rudder_factor * delta_v
    L = l if rd.moment_len == "l" else 1.0
    X = qA * c.X0
    Y = rd.y_sign * (qA * (c.Y_beta * beta + c.Y_dv * dv) + qA_rate * (c.Y_p * p + c.Y_r * r))
    Z = rd.z_sign * (qA * (c.Z_alpha * alpha + c.Z_dh * delta_h) + qA_rate * c.Z_q * q)
    K = L * (qA * (c.K_beta * beta + c.K_dv * dv) + qA_rate * (c.K_p * p + c.K_r * r))
    M = L * (qA * (c.M_alpha * alpha + c.M_dh * delta_h) + qA_rate * c.M_q * q)
    N = L * (qA * (c.N_beta * beta + c.N_dv * dv) + qA_rate * (c.N_p * p + c.N_r * r))
    force, moment = ca.vertcat(X, Y, Z), ca.vertcat(K, M, N)
    if rd.force_frame == "wind":
        R = R_bw(alpha, beta)
        force, moment = ca.mtimes(R, force), ca.mtimes(R, moment)
    return force, moment


def propeller_loads(vehicle: Vehicle, n_rps: Any) -> tuple[Any, Any]:
    """Propeller thrust and reaction torque along k1 (eq. 11; n in rev/s, A12).

    F = C_F rho n|n| D^4 k1, T = s_Q C_T rho n|n| D^5 k1 (s_Q: ``prop_torque_sign``, A16).
    """
    rho, D, pr = vehicle.environment.rho, vehicle.geometry.D, vehicle.propeller
    nn = n_rps * ca.fabs(n_rps)
    thrust = pr.C_F * rho * nn * D**4
    torque = vehicle.model.prop_torque_sign * pr.C_T * rho * nn * D**5
    return ca.vertcat(thrust, 0, 0), ca.vertcat(torque, 0, 0)


def restoring_loads(vehicle: Vehicle, m_0: Any, m_v: Any, r_G_b: Any, g_dir_b: Any) -> tuple[Any, Any]:
    """Gravity plus buoyancy, body frame (eq. 10, 33-34; docs/model.md sec. 4).

    Buoyancy acts at the origin (the CB), so only gravity has a moment:
    F = m_0 g g_b, M = m_v g r_G x g_b, with g_b = R_bn i3 and m_0 = m_v - m the net mass.
    """
    g = vehicle.environment.g
    return m_0 * g * g_dir_b, m_v * g * ca.cross(r_G_b, g_dir_b)
