"""Trim: steady glides, cruises, turns and spirals of the nonlinear model.

A steady motion has constant body velocities, constant roll and pitch and a constant
turn rate psi_dot (zero for straight motion), so the body rates are those of a steady
turn, ``Omega = psi_dot [-sin th, sin ph cos th, cos ph cos th]`` (T^-1 with
phi_dot = theta_dot = 0), and the six momentum equations must vanish.  The trim
variables are

    z = [u, v, w, phi, theta, psi_dot | m0, lp, gamma_r, n, delta_h, delta_v]

Each kind fixes some of them and adds output conditions (speed, glide-path angle, level
flight, turning radius) so that the system is square: as many free variables as the six
momentum equations plus the conditions.  Where the paper leaves a choice, the kind makes it
and says so (e.g. a cruise turn uses the vertical rudder with the roll mass centred), so no
objective is needed and a solution is exact.

Solution: Newton from the initial guess (a family's neighbour, or a simple physical
estimate); if that fails or leaves the bounds, IPOPT on the feasibility problem with the
Table 3 bounds (globalised, so a spec outside the envelope ends at a best point with its
active limits), then a Newton polish to machine precision.  Solvers are built once per problem shape and cached; the
spec enters as parameters, so a family of trims re-uses them.

Residual: the largest of |u_dot, v_dot, w_dot| / g0 and |p_dot, q_dot, r_dot| l / g0
(dimensionless accelerations, g0 = 9.81 m/s^2); a trim is accepted below 1e-9.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from .errors import TrimError
from .model import dynamics
from .params import Vehicle
from .signals import CONTROL_NAMES, CONTROL_UNITS, STATE_NAMES

__all__ = [
    "TRIM_VARIABLES",
    "RESIDUAL_TOL",
    "FLOW_ANGLE_MAX",
    "TrimPoint",
    "Family",
    "trim_cruise",
    "trim_glide",
    "trim_turn",
    "trim_spiral",
    "equilibrium",
    "family",
    "solve",
    "KINDS",
]

TRIM_VARIABLES: tuple[str, ...] = ("u", "v", "w", "phi", "theta", "psi_dot", *CONTROL_NAMES)
RESIDUAL_TOL = 1e-9
#: largest attack or sideslip angle of an accepted trim [rad]: Table 2's derivatives are
#: linear (no stall, docs/model.md sec. 15); the envelope's trims stay below ~12 deg
FLOW_ANGLE_MAX = math.radians(30.0)

_IDX = {n: i for i, n in enumerate(TRIM_VARIABLES)}
_G_REF = 9.81  # m/s^2, the residual's scale
# Bounds of the motion variables for the solver: forward flight, attitude and turn rate
# well inside the Euler-angle range.
_MOTION_BOUNDS = {
    "u": (1e-3, 5.0), "v": (-3.0, 3.0), "w": (-3.0, 3.0),
    "phi": (-math.radians(80), math.radians(80)),
    "theta": (-math.radians(80), math.radians(80)),
    "psi_dot": (-2.0, 2.0),
}
_SCALE = np.array([1.0, 0.3, 0.3, 0.5, 0.5, 0.1, 0.7, 0.2, 1.0, 17.0, 0.5, 0.5])


@dataclass(frozen=True)
class TrimPoint:
    """A steady motion of the nonlinear model.

    Attributes
    ----------
    kind : str
        'cruise', 'glide', 'turn', 'spiral' or 'equilibrium'.
    spec : dict
        What was asked, SI units and radians (e.g. ``{'speed': 1.5, 'm0': 0.0}``).
    x : ndarray, shape (12,)
        State (:data:`STATE_NAMES`); psi = x = y = 0 and z = the requested depth.
    u : ndarray, shape (6,)
        Controls (:data:`CONTROL_NAMES`) [kg, m, rad, rev/s, rad, rad].
    psi_dot : float
        Turn rate [rad/s] (0 for straight motion; + to starboard).
    residual : float
        Scaled residual of the momentum equations (see the module docstring).
    free, fixed : tuple of str
        Trim variables solved for, and those held at given values.
    active_limits : tuple of str
        Controls at a Table 3 limit, as ``'name=min'`` or ``'name=max'``.
    iterations : int
        Solver iterations (IPOPT plus Newton).
    vehicle : Vehicle
        The parameter set it was solved for.
    """

    kind: str
    spec: dict[str, float]
    x: np.ndarray
    u: np.ndarray
    psi_dot: float
    residual: float
    free: tuple[str, ...]
    fixed: tuple[str, ...]
    active_limits: tuple[str, ...]
    iterations: int
    vehicle: Vehicle = field(repr=False)

    @property
    def x_named(self) -> dict[str, float]:
        """State as {name: value}."""
        return {n: float(v) for n, v in zip(STATE_NAMES, self.x)}

    @property
    def u_named(self) -> dict[str, float]:
        """Controls as {name: value}."""
        return {n: float(v) for n, v in zip(CONTROL_NAMES, self.u)}

    @property
    def eigenvalues(self) -> np.ndarray:
        """Eigenvalues [1/s] of the exact linearisation at this trim with the ignorable
        states x, y, z and psi dropped, sorted by real part (their modes, labelled:
        :func:`petrel_ctrl.analysis.modes` of this point)."""
        keep = [i for i, n in enumerate(STATE_NAMES) if n not in ("x", "y", "z", "psi")]
        A = np.array(_state_jacobian(self.vehicle)(self.x, self.u))[np.ix_(keep, keep)]
        ev = np.linalg.eigvals(A)
        return ev[np.lexsort((ev.imag, ev.real))]

    @property
    def outputs(self) -> dict[str, float]:
        """speed [m/s], alpha, beta, path_angle [rad], depth [m] and turn radius [m] (inf if straight)."""
        f = dynamics(self.vehicle)
        out = f(x=self.x, u=self.u)
        d = {n: float(out[n]) for n in ("speed", "alpha", "beta", "path_angle", "depth")}
        v_h = d["speed"] * math.cos(d["path_angle"])
        d["radius"] = v_h / abs(self.psi_dot) if abs(self.psi_dot) > 1e-12 else math.inf
        return d


@dataclass(frozen=True)
class Family:
    """Trim points along a sweep, solved by continuation.

    ``points[i]`` belongs to ``values[i]``.  Values before the first solvable one are
    listed in ``skipped`` with why; the sweep stops at the first failure after that (the
    edge of the envelope: a control at its limit, or no equilibrium), with
    ``stop_reason`` saying which.
    """

    kind: str
    sweep: str
    values: np.ndarray
    points: tuple[TrimPoint, ...]
    skipped: tuple[tuple[float, str], ...]
    stop_reason: str | None


# --- the solver ----------------------------------------------------------------------------


@functools.lru_cache(maxsize=32)
def _state_jacobian(vehicle: Vehicle) -> ca.Function:
    """d xdot / d x of the model, exact (for :attr:`TrimPoint.eigenvalues`)."""
    f = dynamics(vehicle)
    x, u = ca.SX.sym("x", f.size1_in(0)), ca.SX.sym("u", f.size1_in(1))
    return ca.Function("A", [x, u], [ca.jacobian(f(x, u)[0], x)])


def _state_from_z(z: Any, depth: Any) -> Any:
    u, v, w, phi, theta, psi_dot = (z[i] for i in range(6))
    omega = psi_dot * ca.vertcat(-ca.sin(theta), ca.sin(phi) * ca.cos(theta),
                                 ca.cos(phi) * ca.cos(theta))
    return ca.vertcat(u, v, w, omega, phi, theta, 0, 0, 0, depth)


def _equations(vehicle: Vehicle, z: Any, conditions: Sequence[str], targets: Any, depth: Any) -> Any:
    """Scaled momentum equations (6) followed by the output conditions."""
    f = dynamics(vehicle)
    x = _state_from_z(z, depth)
    out = f(x, z[6:])
    xdot = out[0]
    # scaled by a fixed 9.81 m/s^2, not the vehicle's g: a zero-gravity set (allowed, for
    # the model's energy checks) must not divide by zero
    l = vehicle.geometry.l
    eqs = [xdot[0:3] / _G_REF, xdot[3:6] * l / _G_REF]
    speed, path = out[1], out[4]
    v_h = speed * ca.cos(path)
    for k, c in enumerate(conditions):
        if c == "speed":
            eqs.append(speed - targets[k])
        elif c == "path_angle":
            eqs.append(path - targets[k])
        elif c == "horizontal_speed":
            eqs.append(v_h - targets[k])
        elif c == "radius":  # signed radius: + for a starboard turn (psi_dot > 0)
            eqs.append((v_h - targets[k] * z[5]) / ca.fmax(ca.fabs(targets[k]), 1.0))
    return ca.vertcat(*eqs)


@functools.lru_cache(maxsize=128)
def _solvers(vehicle: Vehicle, free: tuple[str, ...], conditions: tuple[str, ...]) -> tuple[ca.Function, ca.Function, ca.Function]:
    """(IPOPT solver, Newton polish, residual function) for one problem shape."""
    nz = len(TRIM_VARIABLES)
    zf = ca.SX.sym("zf", len(free))
    zall = ca.SX.sym("zall", nz)           # values of the fixed variables (free ones ignored)
    targets = ca.SX.sym("targets", len(conditions))
    depth = ca.SX.sym("depth")
    free_idx = [_IDX[n] for n in free]
    scale = _SCALE[free_idx]
    z = [zall[i] for i in range(nz)]
    for k, i in enumerate(free_idx):
        z[i] = zf[k] * scale[k]
    z = ca.vertcat(*z)
    eqs = _equations(vehicle, z, conditions, targets, depth)
    if eqs.numel() != len(free):
        raise TrimError(  # a programming error in a trim kind, not a user's
            f"trim problem is not square: {len(free)} free variables {free} for "
            f"{eqs.numel()} equations (6 momentum + {conditions})"
        )
    p = ca.vertcat(zall, targets, depth)
    nlp = {"x": zf, "p": p, "f": 0.5 * ca.sumsqr(eqs), "g": eqs}
    opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
            "ipopt.tol": 1e-12, "ipopt.constr_viol_tol": 1e-12, "ipopt.max_iter": 300,
            "error_on_fail": False}
    ipopt = ca.nlpsol("trim_ipopt", "ipopt", nlp, opts)
    g = ca.Function("g", [zf, p], [eqs])
    newton = ca.rootfinder("trim_newton", "newton", g,
                           {"abstol": 1e-13, "max_iter": 30, "error_on_fail": False})
    resid = ca.Function("resid", [zf, p], [ca.norm_inf(eqs[:6]), ca.norm_inf(eqs)])
    return ipopt, newton, resid


def _fmt_spec(kind: str, spec: Mapping[str, float]) -> str:
    parts = []
    for k, v in spec.items():
        if k in ("path_angle", "theta", "gamma_r", "delta_h", "delta_v", "phi"):
            parts.append(f"{k}={math.degrees(v):.4g} deg")
        else:
            parts.append(f"{k}={v:.6g}")
    return f"{kind} trim ({', '.join(parts)})"


def _solve(
    vehicle: Vehicle,
    kind: str,
    spec: dict[str, float],
    fixed: Mapping[str, float],
    conditions: Mapping[str, float],
    guess: Mapping[str, float],
    depth: float = 0.0,
) -> TrimPoint:
    free = tuple(n for n in TRIM_VARIABLES if n not in fixed)
    cond_names = tuple(conditions)
    ipopt, newton, resid = _solvers(vehicle, free, cond_names)

    zall = np.zeros(len(TRIM_VARIABLES))
    for n, v in fixed.items():
        zall[_IDX[n]] = v
    p = np.r_[zall, [conditions[c] for c in cond_names], depth]
    free_idx = [_IDX[n] for n in free]
    scale = _SCALE[free_idx]
    lo_all = dict(_MOTION_BOUNDS)
    for n, (lo, hi) in zip(CONTROL_NAMES, zip(vehicle.limits.lower, vehicle.limits.upper)):
        lo_all[n] = (lo, hi)
    lbx = np.array([lo_all[n][0] for n in free]) / scale
    ubx = np.array([lo_all[n][1] for n in free]) / scale
    z0 = np.clip(np.array([guess.get(n, 0.0) for n in free]) / scale, lbx, ubx)

    def inside(z: np.ndarray) -> bool:
        return bool(np.all(np.isfinite(z)) and np.all(z >= lbx - 1e-12) and np.all(z <= ubx + 1e-12))

    # Newton from the guess first (quadratic, ~0.2 ms; a family's neighbour is a good
    # guess); IPOPT with the bounds only when that fails, then a Newton polish.
    zf = np.array(newton(z0, p)).ravel()
    iters = int(newton.stats().get("iter_count", 0))
    status = "Newton from the guess"
    if not (inside(zf) and float(resid(zf, p)[1]) < RESIDUAL_TOL):
        sol = ipopt(x0=z0, p=p, lbx=lbx, ubx=ubx, lbg=0.0, ubg=0.0)
        iters += int(ipopt.stats().get("iter_count", 0))
        status = f"IPOPT ({ipopt.stats()['return_status']}) and Newton"
        zf = np.array(sol["x"]).ravel()
        zn = np.array(newton(zf, p)).ravel()
        iters += int(newton.stats().get("iter_count", 0))
        # keep the polish only if it improves the residual and stays inside the bounds
        if inside(zn) and float(resid(zn, p)[1]) < float(resid(zf, p)[1]):
            zf = zn
    r_mom, r_all = (float(v) for v in resid(zf, p))

    z = zall.copy()
    z[free_idx] = zf * scale
    u = z[6:]
    active = []
    for n, val in zip(CONTROL_NAMES, u):
        lo, hi = vehicle.limits.bounds(n)
        tol = 1e-7 * (hi - lo)
        if val <= lo + tol:
            active.append(f"{n}=min")
        elif val >= hi - tol:
            active.append(f"{n}=max")
    motion_active: list[str] = []
    for k, n in enumerate(free):
        if n in _MOTION_BOUNDS and (zf[k] <= lbx[k] + 1e-9 or zf[k] >= ubx[k] - 1e-9):
            motion_active.append(f"{n} at its solver bound {lo_all[n]}")

    if not (r_all < RESIDUAL_TOL):
        best = ", ".join(f"{n}={v:.5g}" for n, v in zip(TRIM_VARIABLES, z))
        limits = ", ".join(active + motion_active) or "none"
        raise TrimError(
            f"no equilibrium found for {_fmt_spec(kind, spec)}: best scaled residual "
            f"{r_all:.2e} (tolerance {RESIDUAL_TOL:.0e}) after Newton from the guess, then {status}; "
            f"limits active at the best point: {limits}; solved for {list(free)} "
            f"with {dict(fixed)} fixed; best point: {best}"
        )
    x = np.array(_state_from_z(ca.DM(z), depth)).ravel()
    alpha, beta = math.atan2(x[2], x[0]), math.atan2(x[1], math.hypot(x[0], x[2]))
    if max(abs(alpha), abs(beta)) > FLOW_ANGLE_MAX:
        # e.g. a 60 deg dive at |m0| = 0.5 kg has a root at alpha = 58 deg, pitch -2 deg:
        # an equilibrium of the equations, far outside the linear derivatives' domain
        raise TrimError(
            f"the equilibrium found for {_fmt_spec(kind, spec)} has alpha = {math.degrees(alpha):.3g} deg, "
            f"beta = {math.degrees(beta):.3g} deg: outside the linear hydrodynamic model's domain "
            f"(|alpha|, |beta| <= {math.degrees(FLOW_ANGLE_MAX):g} deg; docs/model.md sec. 15)")
    return TrimPoint(kind=kind, spec=dict(spec), x=x, u=u, psi_dot=float(z[5]), residual=r_all,
                     free=free, fixed=tuple(fixed), active_limits=tuple(active),
                     iterations=iters, vehicle=vehicle)


# --- spec checks and initial guesses ---------------------------------------------------------


def _check(name: str, value: float, lo: float, hi: float, unit: str, kind: str) -> float:
    if not (isinstance(value, (int, float)) and math.isfinite(value)):
        raise TrimError(f"{kind} trim: {name} = {value!r}: expected a finite number")
    if not lo <= value <= hi:
        raise TrimError(f"{kind} trim: {name} = {value:.6g} {unit} is outside [{lo:.6g}, {hi:.6g}] {unit}")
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
    if guess is not None:
        return _solve(vehicle, "equilibrium", spec, u, {}, _guess_from(guess), depth)
    if u["n"] != 0.0:
        V = _cruise_speed_of(vehicle, u["n"])
        g = {"u": V if u["n"] > 0 else -V}
        if u["n"] < 0:
            raise TrimError(f"equilibrium: n = {u['n']:.6g} rev/s: reverse thrust is outside the "
                            "model's forward-flight domain (body-axis drag, docs/model.md sec. 8)")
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


# --- families ------------------------------------------------------------------------------

_ANGLE_SWEEPS = ("path_angle", "delta_v", "gamma_r")
_FAMILY_KINDS = {
    "cruise": (trim_cruise, ("speed", "n")),
    "glide": (trim_glide, ("path_angle",)),
    "turn": (trim_turn, ("radius", "delta_v")),
    "spiral": (trim_spiral, ("radius", "gamma_r")),
}


def family(
    vehicle: Vehicle, kind: str, sweep: str, values: Sequence[float], **fixed: Any
) -> Family:
    """Trim points along a sweep of one spec value, by continuation from the neighbour.

    Parameters
    ----------
    vehicle : Vehicle
    kind : {'cruise', 'glide', 'turn', 'spiral'}
    sweep : str
        The swept argument of the trim function: cruise ``speed`` or ``n``; glide
        ``path_angle``; turn ``radius`` or ``delta_v``; spiral ``radius`` or ``gamma_r``.
    values : sequence of float
        Values of the swept argument, in sweep order (SI units, radians).
    **fixed
        The other arguments of the trim function (e.g. ``speed=0.4`` for a glide family).

    Returns
    -------
    Family
        Values with no equilibrium before the first solvable one are ``skipped`` (with the
        reason); the sweep stops at the first value after that where a control reaches its
        limit or no equilibrium exists, with ``stop_reason`` saying which.  Raises
        :class:`TrimError` only if no value can be trimmed.
    """
    if kind not in _FAMILY_KINDS:
        raise TrimError(f"family: kind = {kind!r}; expected one of {sorted(_FAMILY_KINDS)}")
    fn, sweeps = _FAMILY_KINDS[kind]
    if sweep not in sweeps:
        raise TrimError(f"family: a {kind} family sweeps one of {list(sweeps)}, not {sweep!r}")
    vals = np.asarray(values, dtype=float)
    if vals.ndim != 1 or len(vals) == 0 or not np.all(np.isfinite(vals)):
        raise TrimError(f"family: values = {values!r}: expected a non-empty list of finite numbers")
    points: list[TrimPoint] = []
    skipped: list[tuple[float, str]] = []
    reason = None
    for val in vals:
        kwargs = dict(fixed, **{sweep: float(val)})
        if kind == "cruise" and sweep == "speed":
            args: tuple = (kwargs.pop("speed"),)
        elif kind == "glide":
            args = (kwargs.pop("path_angle"),)
        else:
            args = ()
        try:
            try:
                tp = fn(vehicle, *args, guess=points[-1] if points else None, **kwargs)
            except TrimError:
                if not points:
                    raise
                tp = fn(vehicle, *args, **kwargs)  # a neighbour's guess can mislead; once more cold
        except TrimError as exc:
            if not points:
                skipped.append((float(val), str(exc)))
                continue
            reason = f"stopped at {sweep} = {val:.6g}: {exc}"
            break
        if tp.active_limits:
            reason = f"stopped at {sweep} = {val:.6g}: control limit reached ({', '.join(tp.active_limits)})"
            break
        points.append(tp)
    if not points:
        raise TrimError(
            f"family: no {kind} equilibrium for any {sweep} in {vals.tolist()} with {fixed}; "
            f"first failure: {skipped[0][1]}"
        )
    done = vals[len(skipped): len(skipped) + len(points)]
    if reason is not None and sweep in _ANGLE_SWEEPS:
        reason = reason.replace(f"{sweep} = {vals[len(skipped) + len(points)]:.6g}",
                                f"{sweep} = {math.degrees(vals[len(skipped) + len(points)]):.4g} deg", 1)
    return Family(kind=kind, sweep=sweep, values=done, points=tuple(points),
                  skipped=tuple(skipped), stop_reason=reason)



#: Trim kinds by name, for :func:`solve`.
KINDS = ("cruise", "glide", "turn", "spiral", "equilibrium")


def solve(vehicle: Vehicle, kind: str, **spec: Any) -> TrimPoint:
    """Dispatch to the trim function of ``kind`` with keyword arguments ``spec``.

    ``equilibrium`` takes the controls as keywords (``m0=0.5, lp=0.05``).  The argument
    names are those of :func:`trim_cruise`, :func:`trim_glide`, :func:`trim_turn`,
    :func:`trim_spiral` and :func:`equilibrium`.
    """
    if kind == "cruise":
        return trim_cruise(vehicle, spec.pop("speed", None), **spec)
    if kind == "glide":
        if "path_angle" not in spec:
            raise TrimError("glide trim: path_angle [rad] is required")
        return trim_glide(vehicle, spec.pop("path_angle"), spec.pop("speed", None), **spec)
    if kind == "turn":
        return trim_turn(vehicle, **spec)
    if kind == "spiral":
        return trim_spiral(vehicle, **spec)
    if kind == "equilibrium":
        depth = spec.pop("depth", 0.0)
        return equilibrium(vehicle, spec, depth=depth)
    raise TrimError(f"trim kind {kind!r}: expected one of {list(KINDS)}")
