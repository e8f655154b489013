"""Frames and rotations: NED earth frame n (the paper's E), body frame b (B), wind frame w (W).

Each function takes floats/ndarrays (returns an ndarray) or CasADi symbols (returns a
CasADi expression), so the model's equations are written once and serve both numeric
evaluation and differentiation.  Conventions: paper sec. 3.1 and docs/model.md sec. 2, 7.
"""

from __future__ import annotations

import math

from typing import Any

import casadi as ca
import numpy as np

__all__ = ["Smtrx", "Rx", "Ry", "Rz", "R_nb", "T_euler", "T_euler_inv", "R_bw", "gravity_dir_b", "wrap_angle",
           "heading_setpoint"]


def _is_symbolic(*args: Any) -> bool:
    return any(isinstance(a, (ca.SX, ca.MX)) for a in args)


def _out(m: ca.SX | ca.MX | ca.DM, symbolic: bool) -> Any:
    return m if symbolic else np.array(ca.DM(m), dtype=float)


def _mat(rows: list[list[Any]], symbolic: bool) -> Any:
    m = ca.vertcat(*[ca.horzcat(*r) for r in rows])
    return _out(m, symbolic)


def Smtrx(a: Any) -> Any:
    """Skew-symmetric matrix S(a) with S(a) b = a x b (Fossen eq. 2.10; paper's hat map)."""
    sym = _is_symbolic(a)
    a0, a1, a2 = a[0], a[1], a[2]
    return _mat([[0, -a2, a1], [a2, 0, -a0], [-a1, a0, 0]], sym)


def _rx(a: Any) -> Any:
    c, s = ca.cos(a), ca.sin(a)
    return ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, c, -s), ca.horzcat(0, s, c))


def _ry(a: Any) -> Any:
    c, s = ca.cos(a), ca.sin(a)
    return ca.vertcat(ca.horzcat(c, 0, s), ca.horzcat(0, 1, 0), ca.horzcat(-s, 0, c))


def _rz(a: Any) -> Any:
    c, s = ca.cos(a), ca.sin(a)
    return ca.vertcat(ca.horzcat(c, -s, 0), ca.horzcat(s, c, 0), ca.horzcat(0, 0, 1))


def Rx(angle: Any) -> Any:
    """Rotation about x by ``angle`` [rad] (exp(angle e1^), paper eq. 3)."""
    return _out(_rx(angle), _is_symbolic(angle))


def Ry(angle: Any) -> Any:
    """Rotation about y by ``angle`` [rad]."""
    return _out(_ry(angle), _is_symbolic(angle))


def Rz(angle: Any) -> Any:
    """Rotation about z by ``angle`` [rad]."""
    return _out(_rz(angle), _is_symbolic(angle))


def R_nb(phi: Any, theta: Any, psi: Any) -> Any:
    """Body-to-NED rotation R_nb = Rz(psi) Ry(theta) Rx(phi) (paper eq. 2, 7: R_EB).

    Parameters
    ----------
    phi, theta, psi : float or casadi symbol
        z-y-x Euler angles: roll, pitch, yaw [rad].

    Returns
    -------
    ndarray or casadi expression, shape (3, 3)
        Maps body-frame components to NED components: ``v_n = R_nb @ v_b``.
    """
    m = ca.mtimes([_rz(psi), _ry(theta), _rx(phi)])
    return _out(m, _is_symbolic(phi, theta, psi))


def _cos_theta_guarded(theta: Any) -> Any:
    # Euler angles are singular at theta = +-90 deg (docs/model.md sec. 2).  Bound |cos theta|
    # away from zero so the model returns large but finite rates there instead of inf/NaN;
    # the simulator stops with a clear error well before (its pitch_limit_deg).
    c = ca.cos(theta)
    c_min = 1e-9
    return ca.if_else(c >= 0, ca.fmax(c, c_min), ca.fmin(c, -c_min))


def T_euler(phi: Any, theta: Any) -> Any:
    """Euler-rate matrix T with Theta_dot = T(Theta) Omega (paper eq. 7, Fossen eq. 2.29).

    Singular at theta = +-90 deg; there |cos theta| is bounded below by 1e-9 so that no
    NaN is produced (see :mod:`petrel_ctrl.simulate` for the pitch guard).
    """
    sym = _is_symbolic(phi, theta)
    cf, sf = ca.cos(phi), ca.sin(phi)
    ct = _cos_theta_guarded(theta)
    tt = ca.sin(theta) / ct
    return _mat([[1, sf * tt, cf * tt], [0, cf, -sf], [0, sf / ct, cf / ct]], sym)


def T_euler_inv(phi: Any, theta: Any) -> Any:
    """Inverse Euler-rate matrix, Omega = T^-1 Theta_dot (paper eq. 8)."""
    sym = _is_symbolic(phi, theta)
    cf, sf, ct, st = ca.cos(phi), ca.sin(phi), ca.cos(theta), ca.sin(theta)
    return _mat([[1, 0, -st], [0, cf, ct * sf], [0, -sf, ct * cf]], sym)


def R_bw(alpha: Any, beta: Any) -> Any:
    """Wind-to-body rotation R_bw = Ry(-alpha) Rz(beta) (paper eq. 12-14, docs/model.md sec. 7).

    ``nu_b = R_bw @ [V, 0, 0]`` for attack angle ``alpha`` and sideslip ``beta`` [rad].
    """
    sym = _is_symbolic(alpha, beta)
    ca_, sa, cb, sb = ca.cos(alpha), ca.sin(alpha), ca.cos(beta), ca.sin(beta)
    return _mat([[ca_ * cb, -ca_ * sb, -sa], [sb, cb, 0], [sa * cb, -sa * sb, ca_]], sym)


def gravity_dir_b(phi: Any, theta: Any) -> Any:
    """Body-frame components of the NED down unit vector, R_bn i3 = [-s th, s ph c th, c ph c th]."""
    sym = _is_symbolic(phi, theta)
    g = ca.vertcat(-ca.sin(theta), ca.sin(phi) * ca.cos(theta), ca.cos(phi) * ca.cos(theta))
    return g if sym else np.array(ca.DM(g), dtype=float).ravel()


def wrap_angle(a: Any, period: float = 2 * math.pi) -> Any:
    """Angle in [-period/2, period/2): radians by default, ``period=360.0`` for degrees
    (floats or numpy arrays)."""
    return (a + period / 2) % period - period / 2


def heading_setpoint(psi: float, psi_ref: float) -> float:
    """The equivalent of the heading reference ``psi_ref`` nearest the heading ``psi``
    [rad]: a controller turns the short way, and psi itself is never wrapped."""
    return psi + wrap_angle(psi_ref - psi)
