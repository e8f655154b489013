"""The trim solver: the steady-motion residual and its Newton / IPOPT solution (see the
package docstring for the method and the acceptance residual)."""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping, Sequence
from typing import Any

import casadi as ca
import numpy as np

from ..errors import TrimError
from ..model import dynamics
from ..params import Vehicle
from ..signals import CONTROL_NAMES
from .point import FLOW_ANGLE_MAX, RESIDUAL_TOL, TRIM_VARIABLES, TrimPoint

__all__ = []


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


# --- the solver ----------------------------------------------------------------------------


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
        if k in ("path_angle", "gamma_r", "delta_h", "delta_v"):  # the specs' angles [rad]
            parts.append(f"{k}={math.degrees(v):.4g} deg")
        else:
            parts.append(f"{k}={v:.6g}")
    return f"{kind} trim ({', '.join(parts)})"


def _active_limits(vehicle: Vehicle, u: np.ndarray) -> list[str]:
    """The controls at a Table 3 limit, as 'name=min' or 'name=max'."""
    active = []
    for n, val in zip(CONTROL_NAMES, u):
        lo, hi = vehicle.limits.bounds(n)
        tol = 1e-7 * (hi - lo)
        # a control without a range (min = max: the vehicle lacks it) is at its min, not
        # at whichever end the solver's round-off leaves it
        if val <= lo + tol or lo == hi:
            active.append(f"{n}=min")
        elif val >= hi - tol:
            active.append(f"{n}=max")
    return active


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
    active = _active_limits(vehicle, u)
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
