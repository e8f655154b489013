"""The MPC's own design checks, per prediction model (beside the closed-loop checks every
kind gets, :func:`petrel_ctrl.loops.checks.loop_checks`):

* **offset-free**: the disturbance model detectable, rank [[A - I, E], [C_m, 0]] = n_x + n_d
  (Pannocchia and Rawlings 2003), and (A_a, C_a) detectable;
* **target calculation well-posed**: [[A - I, B], [C_y, 0]] of full row rank (every
  tracked reference reachable in steady state), its condition number;
* **weights scaled**: the QP Hessian's condition number (warn above 1e8: OSQP's 3e-6
  tolerances stop meaning much), and each input weight's Bryson excursion 1/sqrt(r_u)
  against half of Table 3's range (warn outside 0.01-10x);
* **horizon**: N h against the slowest regulator mode seen in the tracked outputs
  (pass >= 1x, warn >= 0.2x, else fail): a horizon shorter than the loop's own response
  cannot anticipate a bound;
* **hard bounds feasible**: the trim inside the output and input bounds, and the
  hard-bounded QP at the trim feasible;
* **soft-bound penalty exact**: the hard-bounded QP's largest output-bound multiplier over
  the scenario's largest planned manoeuvres (the governed depth step and the largest heading
  step in cruise; the inflection in glide; a recovery 1 deg inside the pitch bound, pitching
  out) below the slack penalty rho (then the soft bounds hold whenever they can); if not,
  the soft QP's planned violation decides: at most 0.1 deg of pitch and 0.1 m of depth is a
  warning (the quadratic slack cost still holds the bound), more a failure;
* **estimator**: stable (spectral radius of A_a (I - L C_a) below 1), and its slowest time
  constant against the regulator's (warn if slower).

Units: the model's scaled deviations inside, reported in SI and degrees where named.
"""

from __future__ import annotations

import math

import control
import numpy as np

from ..control.mpc import LinearMPC, augmented_lqr, kalman
from ..control.mpc.model import trim_value, trim_values
from ..loops.checks import Check, grade
from ..scenario import Scenario
from ..signals import CONTROL_NAMES

__all__ = ["model_checks"]


def _regulator_tau(mpc: LinearMPC) -> float:
    """Slowest time constant [s] of the unconstrained regulator's modes seen in the tracked
    outputs (a mode the tracked outputs do not see, like the glide's depth, does not set the
    horizon)."""
    m, w = mpc.model, mpc.weights
    A, B, Q, R, _ = augmented_lqr(m, w)
    K, _, _ = control.dlqr(A, B, Q, R)
    lam, V = np.linalg.eig(A - B @ K)
    nx = m.A.shape[0]
    V = V / np.linalg.norm(V, axis=0)
    seen = np.linalg.norm(m.C_y @ V[:nx], axis=0)
    lam_c = np.log(lam.astype(complex)) / m.h
    # seen: the mode's tracked-output component at least a tenth of the most visible mode's
    # (the glide's depth mode, 2000 s, has 0.08 of it through the q_reg weight on z)
    vis = [p for p, s in zip(lam_c, seen) if s >= 0.1 * np.max(seen) and p.real < 0]
    return float(-1.0 / max(p.real for p in vis)) if vis else math.nan


def _manoeuvres(sc: Scenario, phase: str, mpcs: dict[str, LinearMPC]) -> list[tuple[str, np.ndarray, np.ndarray,
                                                                                      np.ndarray]]:
    """(label, x0, u_prev, r) in the model's scaled deviations: the largest steps the QP is
    asked to plan."""
    mpc = mpcs[phase]
    m = mpc.model
    nx, nu = m.B.shape
    out = []
    if sc.mode == "cruise":
        r = np.zeros(len(m.tracked))
        r[m.tracked.index("z")] = sc.mpc.depth_leash
        out.append((f"depth step of the governor's {sc.mpc.depth_leash:g} m", np.zeros(nx), np.zeros(nu), r))
        steps = [abs(b - a) for (_, a), (_, b) in zip(sc.heading_ref_deg, sc.heading_ref_deg[1:])]
        if steps and max(steps) > 0:
            # the heading governor hands the QP at most its leash of the step at once
            step = min(max(steps), 180.0, sc.mpc.heading_leash_deg)
            r = np.zeros(len(m.tracked))
            r[m.tracked.index("psi")] = math.radians(step)
            governed = " (the governor's leash)" if step == sc.mpc.heading_leash_deg < min(max(steps), 180.0) else ""
            out.append((f"heading step of {step:g} deg{governed}", np.zeros(nx), np.zeros(nu), r))
    if "theta" in m.constrained and "theta" in m.states:
        # recovering at the pitch bound nearer the trim: 1 deg inside it, pitching out at
        # 2 deg/s, and (cruise) a depth target of the governor's distance that asks for more
        # of the same pitch (nose up: shallower): the bound is active, its multipliers seen
        j, i, iq = m.constrained.index("theta"), m.states.index("theta"), m.states.index("q")
        side = 1.0 if abs(m.y_hi[j]) <= abs(m.y_lo[j]) else -1.0
        bound = m.y_hi[j] if side > 0 else m.y_lo[j]
        x0 = np.zeros(nx)
        x0[i] = (bound - side * math.radians(1.0)) / m.s_x[i]
        x0[iq] = side * math.radians(2.0) / m.s_x[iq]
        r = np.zeros(len(m.tracked))
        if "z" in m.tracked:
            r[m.tracked.index("z")] = -side * sc.mpc.depth_leash
        out.append((f"recovery 1 deg inside the pitch bound ({math.degrees(bound + trim_value(m.trim, 'theta')):+.3g} deg), "
                    "pitching out at 2 deg/s" + (", the depth target beyond" if "z" in m.tracked else ""),
                    x0, np.zeros(nu), r))
    if sc.mode == "glide":
        other = mpcs["climb" if phase == "dive" else "dive"].model
        x_other = (trim_values(other) - trim_values(m)) / m.s_x
        k = [CONTROL_NAMES.index(n) for n in m.inputs]
        u_other = (other.trim.u[k] - m.trim.u[k]) / m.s_u
        out.append((f"inflection into the {phase}", x_other, u_other, np.zeros(len(m.tracked))))
    return out


#: planned violation of a soft bound taken as negligible [rad of pitch, m of depth]
_PAST_TOL = {"theta": math.radians(0.1), "z": 0.1}


def _planned_past(mpc: LinearMPC, z: np.ndarray) -> dict[str, float]:
    """The largest planned violation of each soft output bound [rad, m] in a QP solution."""
    N, nx, nu, nc = mpc.N, mpc.nx, mpc.nu, mpc.nc
    slack = z[(N + 1) * nx + N * nu:].reshape(N, nc) * mpc.slack_unit
    # below 1e-9 (rad or m) is the solver's round-off, not a plan
    return {n: v if v > 1e-9 else 0.0 for n, v in
            ((n, float(np.max(slack[:, i]))) for i, n in enumerate(mpc.model.constrained))}


def _offset_free(phase: str, mpc: LinearMPC) -> list[Check]:
    """Offset-free: the disturbance model detectable."""
    m = mpc.model
    nx = m.B.shape[0]
    nd = m.E.shape[1]
    checks: list[Check] = []
    M = np.block([[m.A - np.eye(nx), m.E], [m.C_m, np.zeros((m.C_m.shape[0], nd))]])
    rank = int(np.linalg.matrix_rank(M, tol=1e-9 * np.linalg.norm(M)))
    A_a = np.block([[m.A, m.E], [np.zeros((nd, nx)), np.eye(nd)]])
    C_a = np.hstack([m.C_m, np.zeros((m.C_m.shape[0], nd))])
    lam = np.linalg.eigvals(A_a)
    undetect = [complex(x) for x in lam if abs(x) >= 1 - 1e-9 and np.linalg.matrix_rank(
        np.vstack([x * np.eye(nx + nd) - A_a, C_a]), tol=1e-9) < nx + nd]
    ok = rank == nx + nd and not undetect
    checks.append(Check("offset-free: disturbance model detectable", phase, "pass" if ok else "fail", float(rank),
                        f"rank [[A - I, E], [C_m, 0]] = {nx + nd}",
                        f"rank {rank} with {nd} disturbances and {m.C_m.shape[0]} measurements"
                        + (f"; undetectable modes at z = {undetect[:3]}" if undetect else "")))
    return checks


def _target(phase: str, mpc: LinearMPC) -> list[Check]:
    """The target calculation well-posed (full row rank, its condition)."""
    m = mpc.model
    nx, nu = m.B.shape
    checks: list[Check] = []
    T = np.block([[m.A - np.eye(nx), m.B], [m.C_y, np.zeros((m.C_y.shape[0], nu))]])
    rT = int(np.linalg.matrix_rank(T, tol=1e-9 * np.linalg.norm(T)))
    sv = np.linalg.svd(T, compute_uv=False)
    condT = float(sv[0] / sv[nx + m.C_y.shape[0] - 1]) if rT == nx + m.C_y.shape[0] else math.inf
    full_rank = rT == nx + m.C_y.shape[0]
    detail = f"rank {rT} of {nx + m.C_y.shape[0]} (states + tracked {list(m.tracked)})"
    if not full_rank:
        # name the steady-state conditions that cannot all hold (the left null vector)
        U = np.linalg.svd(T)[0]
        rows = [f"{n} steady" for n in m.states] + [f"{n} on its reference" for n in m.tracked]
        big = np.argsort(-np.abs(U[:, -1]))[:3]
        detail += ("; least squares: " + ", ".join(rows[i] for i in big)
                   + " cannot all hold under every disturbance")
    # rank-deficient: the target is a least-squares compromise (warn); ill-conditioned: warn
    checks.append(Check("target calculation well-posed", phase, "pass" if full_rank and condT < 1e10 else "warn",
                        condT, "full row rank; condition < 1e10", detail))
    return checks


def _weights(phase: str, mpc: LinearMPC) -> list[Check]:
    """The QP Hessian's conditioning and each input's Bryson weight."""
    m, w = mpc.model, mpc.weights
    checks: list[Check] = []
    condH = float(np.linalg.cond(mpc.H.toarray()))
    checks.append(Check("QP Hessian conditioning", phase, grade(condH, 1e8, 1e12, higher_is_better=False), condH,
                        "<= 1e8 pass, <= 1e12 warn", "condition number of the QP's Hessian (scaled variables)"))
    half = (np.array(m.trim.vehicle.limits.upper) - np.array(m.trim.vehicle.limits.lower)) / 2
    for i, n in enumerate(m.inputs):
        ru = w.r_u[i]
        ratio = (1 / math.sqrt(ru)) / half[CONTROL_NAMES.index(n)] if ru > 0 else math.inf
        checks.append(Check(f"Bryson weight on {n}", phase, "pass" if 0.01 <= ratio <= 10 else "warn", ratio,
                            "1/sqrt(r_u) within 0.01-10x half of Table 3's range",
                            f"1/sqrt(r_u) = {1 / math.sqrt(ru) if ru > 0 else math.inf:.3g} against "
                            f"{half[CONTROL_NAMES.index(n)]:.3g}"))
    return checks


def _horizon(phase: str, mpc: LinearMPC) -> tuple[list[Check], float]:
    """The horizon against the slowest tracked regulator mode; also that
    mode's time constant tau [s] (NaN if not computed), for the estimator check."""
    m, w = mpc.model, mpc.weights
    checks: list[Check] = []
    try:
        tau = _regulator_tau(mpc)
        ratio = w.horizon * m.h / tau if math.isfinite(tau) else math.nan
        checks.append(Check("horizon against the slowest tracked mode", phase,
                            grade(ratio, 1.0, 0.2) if math.isfinite(ratio) else "fail", ratio, ">= 1 pass, >= 0.2 warn",
                            f"N h = {w.horizon} x {m.h:g} s = {w.horizon * m.h:.3g} s; slowest regulator mode seen in "
                            f"the tracked outputs tau = {tau:.3g} s"))
    except Exception as exc:  # noqa: BLE001
        checks.append(Check("horizon against the slowest tracked mode", phase, "fail", None, "", f"not computed: {exc}"))
        tau = math.nan
    return checks, tau


def _bounds(phase: str, mpc: LinearMPC, sc: Scenario, mpcs: dict[str, LinearMPC]) -> list[Check]:
    """The hard bounds feasible at the trim, and the soft-bound penalty exact over the
    scenario's largest manoeuvres."""
    m, w = mpc.model, mpc.weights
    nx, nu = m.B.shape
    nd = m.E.shape[1]
    checks: list[Check] = []
    inside_y = bool(np.all(m.y_lo <= 0) and np.all(m.y_hi >= 0))
    inside_u = bool(np.all(m.u_lo <= 1e-12) and np.all(m.u_hi >= -1e-12))
    hard = LinearMPC(m, w, dict(mpc.settings), hard_bounds=True, slack_unit=mpc.slack_unit)
    st, _, _ = hard.solve_full(np.zeros(nx), np.zeros(nu), np.zeros(nd), np.zeros(len(m.tracked)))
    feasible = inside_y and inside_u and st.value == "solved"
    y0 = {n: v for n, v in zip(m.constrained, -m.y_lo)}
    checks.append(Check("hard bounds feasible at the trim", phase, "pass" if feasible else "fail", None,
                        "trim inside the bounds; hard-bounded QP solved",
                        f"trim inside output bounds {inside_y} (lower bounds below the trim by "
                        f"{', '.join(f'{k} {v:.3g}' for k, v in y0.items())}), inside input bounds {inside_u}; "
                        f"hard QP: {st.value}"))
    rows = hard.output_bound_rows()
    for label, x0, up, r in _manoeuvres(sc, phase, mpcs):
        st, _, y = hard.solve_full(x0, up, np.zeros(nd), r)
        if y is None:
            checks.append(Check("soft-bound penalty exact", phase, "warn", None, f"multipliers < rho = {w.rho_slack:g}",
                                f"{label}: the hard-bounded QP is {st.value}: the soft bounds must give way there"))
            continue
        lam_max = float(np.max(np.abs(y[rows]), initial=0.0))
        active = "" if lam_max > 0 else " (no output bound active: nothing to check in this manoeuvre)"
        if lam_max < w.rho_slack:
            checks.append(Check("soft-bound penalty exact", phase, "pass", lam_max, f"< rho = {w.rho_slack:g}",
                                f"{label}: largest output-bound multiplier of the hard-bounded QP{active}"))
            continue
        # not exact: how far past its bounds does the soft QP, as designed, then plan?
        st_s, z_s, _ = mpc.solve_full(x0, up, np.zeros(nd), r)
        past = _planned_past(mpc, z_s) if z_s is not None else {}
        worst = ", ".join(f"{n} {v * (180 / math.pi if n == 'theta' else 1):.3g} {'deg' if n == 'theta' else 'm'}"
                          for n, v in past.items()) or f"soft QP {st_s.value}"
        small = bool(past) and all(v <= _PAST_TOL[n] for n, v in past.items())
        checks.append(Check("soft-bound penalty exact", phase, "warn" if small else "fail", lam_max,
                            f"< rho = {w.rho_slack:g}; else planned past the bound <= 0.1 deg / 0.1 m (warn)",
                            f"{label}: the hard-bounded QP's multiplier {lam_max:.3g} exceeds the penalty; the soft QP "
                            f"plans past its bounds by {worst}"))
    return checks


def _estimator(phase: str, mpc: LinearMPC, noise_meas: np.ndarray, estimator_gain: np.ndarray | None,
               tau: float) -> list[Check]:
    """The estimator stable, and its bandwidth against the regulator's (time constant ``tau`` [s])."""
    m = mpc.model
    nx = m.B.shape[0]
    nd = m.E.shape[1]
    checks: list[Check] = []
    try:
        A_a, C_a, L = kalman(m, noise_meas)
        if estimator_gain is not None:
            L = np.asarray(estimator_gain)
        rho = float(np.max(np.abs(np.linalg.eigvals(A_a @ (np.eye(nx + nd) - L @ C_a)))))
        tau_e = -m.h / math.log(rho) if 0 < rho < 1 else math.inf
        checks.append(Check("estimator stable", phase, "pass" if rho < 1 else "fail", rho, "spectral radius < 1",
                            "A_a (I - L C_a), the predicted estimate's error dynamics"))
        ratio = tau_e / tau if math.isfinite(tau) and tau > 0 else math.nan
        checks.append(Check("estimator bandwidth against the loop's", phase,
                            "pass" if ratio <= 1 else "warn", ratio, "<= 1: the estimate settles before the loop",
                            f"slowest estimator time constant {tau_e:.3g} s against the regulator's {tau:.3g} s"))
    except Exception as exc:  # noqa: BLE001
        checks.append(Check("estimator stable", phase, "fail", None, "", f"no estimator: {type(exc).__name__}: {exc}"))
    return checks


def model_checks(phase: str, mpc: LinearMPC, noise_meas: np.ndarray, sc: Scenario,
                 mpcs: dict[str, LinearMPC], estimator_gain: np.ndarray | None) -> list[Check]:
    """The MPC's own checks of one phase's model (module docstring); ``estimator_gain``
    replaces the Kalman gain (to review a variant)."""
    horizon, tau = _horizon(phase, mpc)
    return [*_offset_free(phase, mpc), *_target(phase, mpc), *_weights(phase, mpc), *horizon,
            *_bounds(phase, mpc, sc, mpcs), *_estimator(phase, mpc, noise_meas, estimator_gain, tau)]
