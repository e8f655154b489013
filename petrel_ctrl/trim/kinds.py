"""The trim kinds: cruise, glide, equilibrium, turn and spiral, each its free variables,
conditions, spec checks and first guess."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from ..errors import TrimError
from ..params import Vehicle
from ..signals import CONTROL_NAMES, CONTROL_UNITS, STATE_NAMES
from .point import TrimPoint
from .solver import _solve

__all__ = ["trim_cruise", "trim_glide", "trim_turn", "trim_spiral", "equilibrium"]


# --- spec checks and initial guesses ---------------------------------------------------------


def _check(name: str, value: float, lo: float, hi: float, unit: str, kind: str) -> float:
    if not (isinstance(value, (int, float)) and math.isfinite(value)):
        raise TrimError(f"{kind} trim: {name} = {value!r}: expected a finite number")
    if not lo <= value <= hi:
        # an angle also in degrees: the command line takes degrees
        deg = (f" ({math.degrees(value):.4g} deg, outside [{math.degrees(lo):.4g}, {math.degrees(hi):.4g}] deg)"
               if unit == "rad" else "")
        raise TrimError(f"{kind} trim: {name} = {value:.6g} {unit} is outside [{lo:.6g}, {hi:.6g}] {unit}{deg}")
    return float(value)


def _check_control(vehicle: Vehicle, name: str, value: float, kind: str) -> float:
    lo, hi = vehicle.limits.bounds(name)
    unit = CONTROL_UNITS[CONTROL_NAMES.index(name)]
    return _check(name, value, lo, hi, unit, kind)


def _cruise_speed_of(vehicle: Vehicle, n_rps: float) -> float:
    """Straight-cruise speed for propeller speed n: thrust = drag (docs/model.md sec. 11)."""
    D, A = vehicle.geometry.D, vehicle.geometry.A
    return abs(n_rps) * D**2 * math.sqrt(vehicle.propeller.C_F / (0.5 * A * abs(vehicle.viscous.X0)))


def _guess_from(tp: TrimPoint) -> dict[str, float]:
    g = {n: float(tp.x[STATE_NAMES.index(n)]) for n in ("u", "v", "w", "phi", "theta")}
    g["psi_dot"] = tp.psi_dot
    g.update(tp.u_named)
    return g


def _needs_gravity(vehicle: Vehicle, kind: str) -> None:
    if vehicle.environment.g <= 0.0:
        raise TrimError(f"{kind} trim: environment.g = {vehicle.environment.g:g} m/s^2: a buoyancy-driven "
                        "glide needs gravity; there is no equilibrium")


def _glide_guess(vehicle: Vehicle, path_angle: float, speed: float) -> dict[str, float]:
    s = -1.0 if path_angle < 0 else 1.0          # dive: heavy, nose down, alpha > 0
    alpha = -s * math.radians(4.0)
    c = vehicle.viscous
    q = 0.5 * vehicle.environment.rho * speed**2 * vehicle.geometry.A
    m0 = -s * q * math.hypot(c.X0, c.Z_alpha * alpha) / vehicle.environment.g
    return {"u": speed * math.cos(alpha), "w": speed * math.sin(alpha),
            "theta": path_angle + alpha, "m0": m0, "lp": -s * 0.04}


# --- the trim kinds --------------------------------------------------------------------------


def trim_cruise(
    vehicle: Vehicle, speed: float | None = None, *, n: float | None = None,
    m0: float = 0.0, depth: float = 0.0, guess: TrimPoint | None = None,
) -> TrimPoint:
    """Level straight cruise at a given speed [m/s] or propeller speed ``n`` [rev/s].

    Solves for u, v, w, phi, theta, n (or speed), delta_h and delta_v, with the net ballast
    ``m0`` [kg] given (default neutral), l_p = gamma_r = 0.  The lateral trim is solved
    too: with neutral ballast it gives v = delta_v = 0 and phi = the roll that balances the
    propeller torque (~2.8 deg at 13.3 rev/s).
    """
    if (speed is None) == (n is None):
        raise TrimError("cruise trim: give exactly one of speed [m/s] or n [rev/s]")
    m0 = _check_control(vehicle, "m0", m0, "cruise")
    fixed = {"psi_dot": 0.0, "m0": m0, "lp": 0.0, "gamma_r": 0.0}
    if speed is not None:
        speed = _check("speed", speed, 0.05, 3.0, "m/s", "cruise")
        spec = {"speed": speed, "m0": m0}
        conditions = {"speed": speed, "path_angle": 0.0}
        V = speed
    else:
        n = _check_control(vehicle, "n", n, "cruise")
        if n <= 0:
            raise TrimError(f"cruise trim: n = {n:.6g} rev/s: forward cruise needs n > 0")
        spec = {"n": n, "m0": m0}
        fixed["n"] = n
        conditions = {"path_angle": 0.0}
        V = _cruise_speed_of(vehicle, n)
    g = _guess_from(guess) if guess else {
        "u": V, "n": V / max(_cruise_speed_of(vehicle, 1.0), 1e-9)}
    return _solve(vehicle, "cruise", spec, fixed, conditions, g, depth)


def trim_glide(
    vehicle: Vehicle, path_angle: float, speed: float | None = None, *,
    m0: float | None = None, depth: float = 0.0, guess: TrimPoint | None = None,
) -> TrimPoint:
    """Straight steady glide at a given glide-path angle [rad] (dive negative, climb positive).

    With ``speed`` [m/s] solves for m0 and l_p; with the net buoyancy ``m0`` [kg] (its
    magnitude; the sign follows the path angle: heavy to dive) solves for l_p and the
    speed.  Also solves u, v, w, phi, theta and gamma_r (0 when symmetric); n = delta = 0.
    """
    path_angle = _check("path_angle", path_angle, -math.radians(80), math.radians(80), "rad", "glide")
    if abs(path_angle) < math.radians(1.0):
        raise TrimError(
            f"glide trim: path_angle = {math.degrees(path_angle):.3g} deg: a buoyancy glide needs "
            "|path angle| >= 1 deg (a level glide has no equilibrium without thrust)"
        )
    if (speed is None) == (m0 is None):
        raise TrimError("glide trim: give exactly one of speed [m/s] or m0 [kg]")
    _needs_gravity(vehicle, "glide")
    fixed: dict[str, float] = {"psi_dot": 0.0, "n": 0.0, "delta_h": 0.0, "delta_v": 0.0}
    conditions = {"path_angle": path_angle}
    if speed is not None:
        speed = _check("speed", speed, 0.02, 2.0, "m/s", "glide")
        spec = {"path_angle": path_angle, "speed": speed}
        conditions["speed"] = speed
        V = speed
    else:
        lo, hi = vehicle.limits.bounds("m0")
        mag = _check("|m0|", abs(m0), 1e-3, max(abs(lo), abs(hi)), "kg", "glide")
        m0_signed = mag if path_angle < 0 else -mag
        _check_control(vehicle, "m0", m0_signed, "glide")
        spec = {"path_angle": path_angle, "m0": m0_signed}
        fixed["m0"] = m0_signed
        c = vehicle.viscous
        V = math.sqrt(2 * mag * vehicle.environment.g
                      / (vehicle.environment.rho * vehicle.geometry.A * math.hypot(c.X0, 0.7)))
    g = _guess_from(guess) if guess else _glide_guess(vehicle, path_angle, V)
    return _solve(vehicle, "glide", spec, fixed, conditions, g, depth)


def equilibrium(
    vehicle: Vehicle, controls: Mapping[str, float], *, depth: float = 0.0,
    guess: TrimPoint | None = None,
) -> TrimPoint:
    """The steady motion that given controls settle to (the forward problem).

    ``controls`` names any of :data:`CONTROL_NAMES` (missing ones are 0).  Solves for
    u, v, w, phi, theta and the turn rate psi_dot; a straight motion has psi_dot = 0.
    Continuation from a simple motion (straight cruise for n > 0, straight glide
    otherwise) makes the solve robust for turning and banked controls.
    """
    unknown = sorted(set(controls) - set(CONTROL_NAMES))
    if unknown:
        raise TrimError(f"equilibrium: unknown control(s) {unknown}; expected {list(CONTROL_NAMES)}")
    u = {n: _check_control(vehicle, n, float(controls.get(n, 0.0)), "equilibrium") for n in CONTROL_NAMES}
    spec = dict(u)
    if u["n"] < 0:
        raise TrimError(f"equilibrium: n = {u['n']:.6g} rev/s: reverse thrust is outside the "
                        "model's forward-flight domain (body-axis drag, docs/model.md sec. 8)")
    if guess is not None:
        return _solve(vehicle, "equilibrium", spec, u, {}, _guess_from(guess), depth)
    if u["n"] > 0:
        g = {"u": _cruise_speed_of(vehicle, u["n"])}
    elif u["m0"] != 0.0:
        _needs_gravity(vehicle, "equilibrium")
        s = -1.0 if u["m0"] > 0 else 1.0
        g = _glide_guess(vehicle, s * math.radians(30), 0.45 * math.sqrt(abs(u["m0"]) / 0.5))
    else:
        raise TrimError("equilibrium: with n = 0 and m0 = 0 there is no steady motion to trim "
                        "(the vehicle comes to rest); give n > 0 or m0 != 0")
    # Continuation: the straight motion with the 'symmetric' controls first, then the
    # turning controls (gamma_r, delta_v) and the rest ramped in.
    ramp = {n: u[n] for n in ("gamma_r", "delta_v", "delta_h", "lp")}
    base = dict(u, gamma_r=0.0, delta_v=0.0)
    last_err: TrimError | None = None
    for steps in (1, 4, 12):
        try:
            tp = _solve(vehicle, "equilibrium", spec, base if steps > 1 else u, {}, g, depth)
            if steps == 1:
                return tp
            for k in range(1, steps + 1):
                step = dict(base, **{n: ramp[n] * k / steps for n in ("gamma_r", "delta_v")})
                tp = _solve(vehicle, "equilibrium", spec, step, {}, _guess_from(tp), depth)
            return tp
        except TrimError as exc:
            last_err = exc
    assert last_err is not None
    raise last_err


def trim_turn(
    vehicle: Vehicle, *, n: float, delta_v: float | None = None, radius: float | None = None,
    level: bool = True, delta_h: float = 0.0, depth: float = 0.0, guess: TrimPoint | None = None,
) -> TrimPoint:
    """Steady thrust-mode turn at propeller speed ``n`` [rev/s].

    Give the vertical-rudder angle ``delta_v`` [rad] or the signed turning ``radius`` [m]
    (+ starboard; solved for delta_v).  ``level=True`` solves delta_h for level flight;
    ``level=False`` holds ``delta_h`` and lets the turn climb or dive (a helix).  The roll
    mass stays centred, m0 = l_p = 0.
    """
    n = _check_control(vehicle, "n", n, "turn")
    if n <= 0:
        raise TrimError(f"turn trim: n = {n:.6g} rev/s: a thrust-mode turn needs n > 0")
    if (delta_v is None) == (radius is None):
        raise TrimError("turn trim: give exactly one of delta_v [rad] or radius [m]")
    fixed = {"m0": 0.0, "lp": 0.0, "gamma_r": 0.0, "n": n}
    conditions: dict[str, float] = {}
    spec: dict[str, float] = {"n": n}
    if level:
        conditions["path_angle"] = 0.0
    else:
        fixed["delta_h"] = _check_control(vehicle, "delta_h", delta_h, "turn")
        spec["delta_h"] = delta_h
    if delta_v is not None:
        fixed["delta_v"] = _check_control(vehicle, "delta_v", delta_v, "turn")
        spec["delta_v"] = delta_v
        target_dv = delta_v
    else:
        radius = _check("radius", abs(radius), 2.0, 1e5, "m", "turn") * math.copysign(1.0, radius)
        spec["radius"] = radius
        conditions["radius"] = radius
        target_dv = None
    if guess is not None:
        return _solve(vehicle, "turn", spec, fixed, conditions, _guess_from(guess), depth)
    # Continuation from the straight cruise at the same n.
    base = trim_cruise(vehicle, n=n, depth=depth)
    g = _guess_from(base)
    if target_dv is None:
        # small-angle estimate of the rudder for the radius, from the cruise speed
        V = float(base.outputs["speed"])
        g["psi_dot"] = V / radius
        g["delta_v"] = float(np.clip(9.66 / (2 * radius) * 0.78, -0.7, 0.7))
        return _solve(vehicle, "turn", spec, fixed, conditions, g, depth)
    tp = None
    steps = max(1, int(math.ceil(abs(target_dv) / 0.1)))
    for k in range(1, steps + 1):
        fk = dict(fixed, delta_v=target_dv * k / steps)
        tp = _solve(vehicle, "turn", spec, fk, conditions, g, depth)
        g = _guess_from(tp)
    assert tp is not None
    return tp


def trim_spiral(
    vehicle: Vehicle, *, m0: float, lp: float, gamma_r: float | None = None,
    radius: float | None = None, depth: float = 0.0, guess: TrimPoint | None = None,
) -> TrimPoint:
    """Steady glide spiral: constant turn rate and sink rate, n = delta = 0.

    Give the net ballast ``m0`` [kg], the pitch-battery shift ``lp`` [m] and either the
    roll-mass angle ``gamma_r`` [rad] or the signed turning ``radius`` [m] of the
    horizontal track (+ starboard; solved for gamma_r).
    """
    m0 = _check_control(vehicle, "m0", m0, "spiral")
    lp = _check_control(vehicle, "lp", lp, "spiral")
    if m0 == 0.0:
        raise TrimError("spiral trim: m0 = 0: a glide spiral needs net buoyancy (m0 != 0)")
    if (gamma_r is None) == (radius is None):
        raise TrimError("spiral trim: give exactly one of gamma_r [rad] or radius [m]")
    if gamma_r is not None:
        gamma_r = _check_control(vehicle, "gamma_r", gamma_r, "spiral")
        tp = equilibrium(vehicle, {"m0": m0, "lp": lp, "gamma_r": gamma_r}, depth=depth, guess=guess)
        return TrimPoint(**{**tp.__dict__, "kind": "spiral",
                            "spec": {"m0": m0, "lp": lp, "gamma_r": gamma_r}})
    radius = _check("radius", abs(radius), 5.0, 1e5, "m", "spiral") * math.copysign(1.0, radius)
    fixed = {"m0": m0, "lp": lp, "n": 0.0, "delta_h": 0.0, "delta_v": 0.0}
    spec = {"m0": m0, "lp": lp, "radius": radius}
    if guess is None:
        base = equilibrium(vehicle, {"m0": m0, "lp": lp}, depth=depth)
        g = _guess_from(base)
        V = float(base.outputs["speed"])
        g["psi_dot"] = V * math.cos(base.outputs["path_angle"]) / radius
        g["gamma_r"] = float(np.clip(0.35 * 250.0 / radius, -1.5, 1.5))
    else:
        g = _guess_from(guess)
    return _solve(vehicle, "spiral", spec, fixed, {"radius": radius}, g, depth)
