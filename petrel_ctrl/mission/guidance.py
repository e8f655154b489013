"""Line-of-sight waypoint guidance with current compensation (pure functions).

Positions are NED north/east [m]; angles are courses and headings [rad] clockwise from
north.  The course over ground chi and the heading psi of a vehicle moving through the
water at horizontal speed V [m/s] in a current c_n [m/s] are related by

    V (cos psi, sin psi) + c = ground velocity,

so holding the course chi needs the crab angle psi - chi = -asin(c_perp / V), with c_perp
the current's component to the right of the course (Fossen 2021, sec. 12.4.2, the crab
angle of a current as a sideslip).  The lookahead LOS law steers the desired course
chi_d = alpha_k + atan(-e / Delta) toward the path from waypoint k-1 to k (cross-track
error e, positive to the right of the path; lookahead Delta [m]; Fossen 2021, sec. 12.4.1).
Its integral form (ILOS; Borhaug, Pavlov and Pettersen 2008) steers with e + sigma y_int,

    y_int_dot = U Delta e / (Delta^2 + (e + sigma y_int)^2)

(U the speed through the water; Caharija et al. 2016, IEEE TCST 24(5)), and so removes the steady cross-track offset e = Delta tan(crab) that plain LOS leaves in a
current it does not know of (before the first surfacing fix, or with an estimate that is off).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..validate import positive
from ..frames import wrap_angle

__all__ = ["LOSCommand", "los_course", "crab_angle", "ground_speed_along", "los_heading", "ilos_rate",
           "rate_limited_heading"]


@dataclass(frozen=True)
class LOSCommand:
    """One sample of the guidance: the desired heading through the water and how it was made.

    Attributes
    ----------
    heading : float
        Desired heading psi_d [rad] (course plus crab).
    course : float
        Desired course over ground chi_d [rad].
    path_angle : float
        Direction alpha_k of the path from the previous to the target waypoint [rad].
    cross_track : float
        Cross-track error e [m], positive to the right of the path.
    along_track_to_go : float
        Distance left along the path to the target waypoint [m].
    crab : float
        psi_d - chi_d [rad] from the current estimate (0 without compensation).
    """

    heading: float
    course: float
    path_angle: float
    cross_track: float
    along_track_to_go: float
    crab: float


def los_course(pos_ne: np.ndarray, wp_from: np.ndarray, wp_to: np.ndarray,
               lookahead: float, integral: float = 0.0) -> tuple[float, float, float, float]:
    """Lookahead LOS course toward the path wp_from -> wp_to.

    Parameters
    ----------
    pos_ne, wp_from, wp_to : array_like, shape (2,)
        Vehicle position and the path's ends, north/east [m].
    lookahead : float
        Delta [m] (> 0).
    integral : float
        sigma y_int [m], the integral term of ILOS (0: plain LOS).

    Returns
    -------
    (chi_d, alpha_k, e, s_to_go) : desired course [rad], path direction [rad], cross-track
    error [m, + right of the path], distance to go along the path [m].
    """
    positive("lookahead", lookahead, unit="m")
    p, a, b = (np.asarray(v, dtype=float).ravel() for v in (pos_ne, wp_from, wp_to))
    d = b - a
    length = float(np.hypot(*d))
    if length < 1e-9:  # a degenerate path: steer straight at the point
        r = b - p
        chi = math.atan2(r[1], r[0])
        return chi, chi, 0.0, float(np.hypot(*r))
    alpha = math.atan2(d[1], d[0])
    r = p - a
    along = math.cos(alpha) * r[0] + math.sin(alpha) * r[1]
    e = -math.sin(alpha) * r[0] + math.cos(alpha) * r[1]
    return alpha + math.atan(-(e + integral) / lookahead), alpha, e, length - along


def ilos_rate(cross_track: float, y_int: float, lookahead: float, sigma: float, speed: float) -> float:
    """d(y_int)/dt [m/s] of integral LOS at cross-track error e [m] and horizontal speed
    through the water ``speed`` [m/s] (module docstring)."""
    return speed * lookahead * cross_track / (lookahead**2 + (cross_track + sigma * y_int) ** 2)


def crab_angle(course: float, current_ne: np.ndarray, speed: float) -> float:
    """Heading minus course [rad] that holds ``course`` through a current.

    ``current_ne`` (2,) [m/s] north/east; ``speed`` the horizontal speed through the water
    [m/s].  A cross-current at least as fast as the vehicle cannot be crabbed against: the
    crab is then the largest, +-90 deg (the vehicle heads straight into it), not NaN.
    """
    positive("speed (the horizontal speed through the water)", speed, unit="m/s")
    c = np.asarray(current_ne, dtype=float).ravel()
    c_perp = -math.sin(course) * c[0] + math.cos(course) * c[1]
    return -math.asin(max(-1.0, min(1.0, c_perp / speed)))


def ground_speed_along(course: float, current_ne: np.ndarray, speed: float) -> float:
    """Speed made good along ``course`` [m/s] when crabbing through the current at
    horizontal water speed ``speed`` [m/s]; <= 0 when the current wins (no way made)."""
    c = np.asarray(current_ne, dtype=float).ravel()
    c_par = math.cos(course) * c[0] + math.sin(course) * c[1]
    c_perp = -math.sin(course) * c[0] + math.cos(course) * c[1]
    if abs(c_perp) >= speed:
        return min(0.0, c_par)
    return c_par + math.sqrt(speed**2 - c_perp**2)


def los_heading(pos_ne: np.ndarray, wp_from: np.ndarray, wp_to: np.ndarray, lookahead: float,
                current_ne: np.ndarray | None, speed: float, integral: float = 0.0) -> LOSCommand:
    """The LOS command with current compensation (``current_ne`` None: none).

    ``speed``: the horizontal speed through the water [m/s] the crab angle is made with;
    ``integral``: ILOS's sigma y_int [m] (0: plain LOS).
    """
    chi, alpha, e, to_go = los_course(pos_ne, wp_from, wp_to, lookahead, integral)
    crab = 0.0 if current_ne is None else crab_angle(chi, current_ne, speed)
    return LOSCommand(heading=chi + crab, course=chi, path_angle=alpha, cross_track=e,
                      along_track_to_go=to_go, crab=crab)


def rate_limited_heading(previous: float, target: float, max_rate: float, h: float) -> float:
    """The heading reference moved from ``previous`` toward ``target`` (the short way) by at
    most ``max_rate`` [rad/s] over ``h`` [s]; not wrapped, so it is continuous."""
    step = wrap_angle(target - previous)
    limit = max_rate * h
    return previous + max(-limit, min(limit, step))
