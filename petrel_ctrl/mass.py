"""Rigid-body mass distribution of PETREL (paper eq. 9, 37-39; docs/model.md sec. 3).

Quasi-static internal masses (paper sec. 4, A19): the pitch battery, roll mass and ballast
sit where the controls put them, so the vehicle mass m_v, the centre of gravity r_G_b and
the inertia J_b about the centre of buoyancy (the body origin) depend on the controls
``m_b`` (= m0) [kg], ``l_p`` [m] and ``gamma_r`` [rad] but not on their rates.

Functions take floats or CasADi symbols, like :mod:`petrel_ctrl.frames`.
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

from .frames import Rx, Smtrx, _is_symbolic, _out
from .params import Vehicle

__all__ = ["vehicle_mass", "bodies", "r_cg_b", "J_cb_b", "M_RB", "mass_properties"]


def vehicle_mass(vehicle: Vehicle, m_b: Any) -> Any:
    """m_v = m_h + m_w + m_p + m_r + m_b [kg] (eq. 9); m_b is the net mass m0."""
    return vehicle.mass.m_fixed + m_b


def bodies(vehicle: Vehicle, m_b: Any, l_p: Any, gamma_r: Any) -> list[tuple[Any, Any, Any]]:
    """The five bodies as (mass [kg], position r_b [m], own inertia J_G [kg m^2]) (eq. 38).

    Positions are body-frame vectors from the CB; the hull's mass centre is at the CB.
    """
    mp = vehicle.mass
    sym = _is_symbolic(m_b, l_p, gamma_r)
    sg, cg = ca.sin(gamma_r), ca.cos(gamma_r)
    swing = ca.vertcat(0, mp.l_rr * sg, mp.l_rr * cg)
    # The roll mass hangs on l_rr below the roll axis (eq. 38); reading A14 'p+r' has the
    # pitch battery swing with it (eq. 9 groups m_p + m_r as the movable mass).
    r_r = ca.vertcat(mp.l_rx, 0, 0) + swing
    r_p = ca.vertcat(mp.lp0 + l_p, 0, 0)
    if vehicle.model.roll_unit == "p+r":
        r_p = r_p + swing
    R_gamma = ca.DM(np.eye(3))
    if vehicle.model.roll_inertia_rotates:
        R_gamma = Rx(gamma_r) if sym else ca.DM(Rx(gamma_r))
    J_r = ca.mtimes([R_gamma, ca.diag(ca.DM(mp.J_r)), R_gamma.T])
    J_p = ca.diag(ca.DM(mp.J_p))
    if vehicle.model.roll_unit == "p+r":
        J_p = ca.mtimes([R_gamma, J_p, R_gamma.T])
    return [
        (mp.m_h, ca.DM.zeros(3), ca.diag(ca.DM(mp.J_h))),
        # vertcat, not DM: a parameter may be a CasADi symbol (petrel_ctrl.identify)
        (mp.m_w, ca.vertcat(mp.x_w, 0.0, mp.z_w), ca.diag(ca.DM(mp.J_w))),
        (mp.m_p, r_p, J_p),
        (mp.m_r, r_r, J_r),
        (m_b, ca.vertcat(mp.l_b, 0.0, 0.0), ca.DM.zeros(3, 3)),  # ballast: a point mass (vertcat: l_b may be a symbol)
    ]


def r_cg_b(vehicle: Vehicle, m_b: Any, l_p: Any, gamma_r: Any) -> Any:
    """Centre of gravity from the CB, body frame [m]: r_G = sum m_i r_i / m_v (eq. 37)."""
    total = sum(m * r for m, r, _ in bodies(vehicle, m_b, l_p, gamma_r))
    r = total / vehicle_mass(vehicle, m_b)
    return r if _is_symbolic(m_b, l_p, gamma_r) else np.ravel(_out(r, False))


def J_cb_b(vehicle: Vehicle, m_b: Any, l_p: Any, gamma_r: Any) -> Any:
    """Inertia tensor about the CB, body frame [kg m^2] (eq. 39, parallel-axis theorem).

    J_B = sum_i [J_G,i - m_i S(r_i) S(r_i)].
    """
    J = ca.DM.zeros(3, 3)
    for m, r, J_G in bodies(vehicle, m_b, l_p, gamma_r):
        S = Smtrx(r) if isinstance(r, (ca.SX, ca.MX)) else ca.DM(Smtrx(np.array(ca.DM(r)).ravel()))
        J = J + J_G - m * ca.mtimes(S, S)
    return _out(J, _is_symbolic(m_b, l_p, gamma_r))


def M_RB(m_v: Any, r_G: Any, J_B: Any) -> Any:
    """Rigid-body mass matrix about the CB (Fossen eq. 3.44 with r_bg = r_G; docs/model.md sec. 4).

    M_RB = [[m_v I, -m_v S(r_G)], [m_v S(r_G), J_B]], shape (6, 6).
    """
    sym = _is_symbolic(m_v, r_G, J_B)
    S = Smtrx(r_G) if sym else ca.DM(Smtrx(np.asarray(r_G, dtype=float).ravel()))
    I3 = ca.DM.eye(3)
    M = ca.vertcat(ca.horzcat(m_v * I3, -m_v * S), ca.horzcat(m_v * S, J_B))
    return _out(M, sym)


def mass_properties(vehicle: Vehicle, m_b: Any, l_p: Any, gamma_r: Any) -> tuple[Any, Any, Any]:
    """(m_v [kg], r_G_b [m], J_B [kg m^2]) for the given internal-mass controls."""
    return (
        vehicle_mass(vehicle, m_b),
        r_cg_b(vehicle, m_b, l_p, gamma_r),
        J_cb_b(vehicle, m_b, l_p, gamma_r),
    )
