"""One loop of the cruise cascade on every plant of a design set, as the robust tuner
evaluates it (:mod:`.pidtune`): the member's plant as the loop sees it (the other loops
closed, reduced to its minimal part, its frequency response computed once), and one gain
set's closed loop on it: stability, the disk margin at the loop's break, the reference
step's overshoot, settling and IAE, a command disturbance's rejection, and the sensor
noise's command rate.  Exactly the discrete loop the autopilot runs
(:func:`petrel_ctrl.loops.lti.pid_matrices`, the plant's zero-order hold).

Units: SI; times in s; the noise ratio is the RMS command change per sample over the
actuator's rate limit per sample.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg

from ..analysis.channels import batched_response
from ..closed_loop import step_metrics
from ..control.autopilot import topology
from ..control.pid import PIDGains
from ..errors import TrimError
from ..loops.lti import pid_loop_lti, pid_matrices, sampled_plant
from ..request import DesignRequest
from ..signals import CONTROL_NAMES
from ..trim import trim_cruise
from ..validate import finite_real
from .designset import DesignSet

__all__ = ["RobustTargets", "LoopPlant", "LoopEvaluation", "disk_margin_siso", "minimal", "loop_plants",
           "evaluate_loop", "frequency_grid", "unit_step"]


@dataclass(frozen=True, kw_only=True)
class RobustTargets:
    """What every member's loop must meet (module docstring)."""

    disk_floor: float = 0.55
    overshoot_pct: float = 8.0
    settle_max: float = 150.0
    noise_ratio: float = 0.3
    step_duration: float = 250.0

    def __post_init__(self) -> None:
        finite_real("disk_floor", self.disk_floor, lo=0.0, hi=2.0, lo_open=True)
        finite_real("overshoot_pct", self.overshoot_pct, lo=0.0, hi=100.0)
        finite_real("settle_max", self.settle_max, lo=0.0, lo_open=True)
        finite_real("noise_ratio", self.noise_ratio, lo=0.0, lo_open=True)
        finite_real("step_duration", self.step_duration, lo=10.0)


@dataclass(frozen=True)
class LoopPlant:
    """One member's plant as one loop sees it, discrete: ``A``, ``B`` (n, 1), ``C`` rows
    (measurement[, rate]); ``rate_limit`` the command's actuator rate [unit/s] (NaN for an
    inner loop's set-point)."""

    label: str
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    rate_limit: float
    sigma: tuple[float, ...]
    #: the frequency grid [rad/s] and the plant's response on it, (nw, rows of C)
    omega: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0), repr=False)
    response: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((0, 0)), repr=False)

    def with_response(self, omega: np.ndarray, h: float) -> LoopPlant:
        """The plant with its frequency response on ``omega`` (computed once: it does not
        depend on the gains)."""
        z = np.exp(1j * omega * h)
        response = batched_response(self.A, self.B, self.C, np.zeros((self.C.shape[0], 1)), z)[:, :, 0]
        return dataclasses.replace(self, omega=omega, response=response)


@dataclass(frozen=True)
class LoopEvaluation:
    """One member's closed loop with one gain set."""

    label: str
    spectral_radius: float
    disk_margin: float
    overshoot_pct: float
    settling_s: float
    iae: float
    noise_ratio: float
    disturbance_settling_s: float


def disk_margin_siso(L: np.ndarray) -> float:
    """The balanced (skew 0) disk margin of a stable SISO loop from its frequency response
    L (the loop broken at one point; S = 1 / (1 + L)): alpha = 1 / max |S - 1/2|."""
    S = 1.0 / (1.0 + L)
    return float(1.0 / np.max(np.abs(S - 0.5)))


def _controllable(A: np.ndarray, B: np.ndarray, tol: float) -> tuple[np.ndarray, int]:
    """The orthogonal T of the controllability staircase (Van Dooren) and the controllable
    dimension: in T' A T, T' B the first ``nc`` coordinates are the controllable part."""
    n = A.shape[0]
    T = np.eye(n)
    At, Bblk, done = A.copy(), B.copy(), 0
    while done < n:
        U, sv, _ = np.linalg.svd(Bblk, full_matrices=True)
        r = int(np.sum(sv > tol)) if sv.size else 0
        if r == 0:
            break
        Tk = np.eye(n)
        Tk[done:, done:] = U
        At = Tk.T @ At @ Tk
        T = T @ Tk
        Bblk = At[done + r:, done:done + r]
        done += r
        if Bblk.size == 0:
            break
    return T, done


def minimal(A: np.ndarray, B: np.ndarray, C: np.ndarray, tol: float = 1e-9) -> tuple[np.ndarray, ...]:
    """(A, B, C) reduced to its controllable and observable part by orthogonal staircase
    transformations (ranks by singular values above ``tol`` times the matrices' scale):
    the same transfer function, without the modes a loop neither moves nor sees (the depth
    integrator under the heading loop), which would sit at |z| = 1 in every closed loop."""
    scale = max(1.0, float(np.linalg.norm(A, 2)), float(np.linalg.norm(B, 2)), float(np.linalg.norm(C, 2)))
    T, nc = _controllable(A, B, tol * scale)
    A1, B1, C1 = (T.T @ A @ T)[:nc, :nc], (T.T @ B)[:nc], (C @ T)[:, :nc]
    T, no = _controllable(A1.T, C1.T, tol * scale)  # observability: the dual's controllability
    return (T.T @ A1 @ T)[:no, :no], (T.T @ B1)[:no], (C1 @ T)[:, :no]


def loop_plants(ds: DesignSet, req: DesignRequest, loop: str, h: float,
                gains: dict[str, PIDGains]) -> list[LoopPlant]:
    """Every member's plant of the cruise ``loop`` at the request's trim, sampled at ``h``
    [s], with the other loops of the topology closed by ``gains`` (so a loop is tuned on
    what it flies in) except its outer loop (the pitch loop's depth loop: an inner loop is
    tuned first, its outer loop then on it closed): from the loop's command (an actuator,
    or the inner loop's set-point) to its measurement [and rate], reduced to its minimal
    part.  A member without a trim raises :class:`~petrel_ctrl.errors.TrimError` naming it."""
    lp = topology.loop_named("cruise", loop)
    sig = req.noise.sigmas()
    table = topology.LOOPS["cruise"]
    measured = tuple(dict.fromkeys(s for x in table for s in (x.sensor, x.rate) if s))
    # the loop's outer loop (the pitch loop's depth loop) stays open: an inner loop is tuned
    # first, and its outer loop then on it closed
    outer = topology.outer_loop("cruise", lp)
    blocks = [pid_loop_lti(gains[x.name], h, gyro=x.rate is not None, name=x.name, ref=x.reference, meas=x.sensor,
                           rate=x.rate, out=x.command) for x in table if x.name != loop and x is not outer]
    outs = [lp.sensor] + ([lp.rate] if lp.rate else [])
    # the depth, a pure integrator of the heave, is left out when nothing reads it (the
    # pitch loop's, its depth loop open): kept, it sits at |z| = 1 whatever the gains
    read = {x.sensor for x in table if x.name != loop and x is not outer} | set(outs)
    drop = ("x", "y") if "z" in read else ("x", "y", "z")
    used = tuple(m for m in measured if m in read or m in {x.rate for x in table if x.rate})
    out = []
    for m in ds.members:
        try:
            tp = trim_cruise(m.vehicle, float(req.speed), depth=req.depth)
        except TrimError as exc:
            raise TrimError(f"design set member {m.label!r}: {exc}") from None
        P = sampled_plant(tp, h, CONTROL_NAMES, used, drop=drop)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the references and held commands are unconnected: zero
            sys = control.interconnect([P, *blocks], inplist=[lp.command], outlist=outs, check_unused=False)
        A, B, C = minimal(np.asarray(sys.A), np.asarray(sys.B), np.asarray(sys.C))
        rate = float(m.vehicle.actuators.rate[CONTROL_NAMES.index(lp.command)]) if lp.drives_actuator else math.nan
        out.append(LoopPlant(m.label, A, B, C, rate, tuple(sig[o] for o in outs)))
    return out


def _close_with(Ap, Bp, Cy, Ak, Bk, Ck, Dk):
    """The plant (Ap, Bp, Cy: measurement[, rate] rows) closed by the PID of matrices
    (Ak, Bk, Ck, Dk) (:func:`pid_matrices`): the closed loop's (A, B from the reference,
    the controller's output row)."""
    d_r, Dfb = Dk[:, :1], Dk[:, 1:]
    b_r, Bfb = Bk[:, :1], Bk[:, 1:]
    A = np.block([[Ap + Bp @ Dfb @ Cy, Bp @ Ck], [Bfb @ Cy, Ak]])
    B = np.vstack([Bp @ d_r, b_r])
    Cu = np.hstack([Dfb @ Cy, Ck])
    return A, B, Cu


def _responses(A: np.ndarray, Bs: np.ndarray, C: np.ndarray, n: int) -> np.ndarray | None:
    """The step responses (n + 1, columns of Bs) of a stable (A, Bs, C) (one output), from
    its modes: y_k = C (I - A)^-1 (I - A^k) b; None if A's eigenvectors are ill-conditioned
    (the caller then iterates)."""
    lam, V = np.linalg.eig(A)
    if np.linalg.cond(V) > 1e8:
        return None
    x_inf = np.linalg.solve(np.eye(A.shape[0]) - A, Bs)                      # (nx, nb)
    W = (C @ V)[0][:, None] * np.linalg.solve(V, x_inf)                      # (nm, nb)
    powers = np.vstack([np.ones((1, len(lam)), complex), np.cumprod(np.broadcast_to(lam, (n, len(lam))), axis=0)])
    return np.real((C @ x_inf)[0])[None, :] - np.real(powers @ W)


def _iterate(A: np.ndarray, b: np.ndarray, C: np.ndarray, n: int) -> np.ndarray:
    """The step response by iteration (n + 1 samples)."""
    x = np.zeros(A.shape[0])
    y = np.empty(n + 1)
    for k in range(n + 1):
        y[k] = float(C[0] @ x)
        x = A @ x + b[:, 0]
    return y


def unit_step(A: np.ndarray, B: np.ndarray, C: np.ndarray, n: int, D: float = 0.0) -> np.ndarray:
    """The unit step response y_0 ... y_n of a stable discrete SISO system (A, B (nx, 1),
    C (1, nx), D): from its modes, or by iteration if they are ill-conditioned."""
    Y = _responses(A, B, C, n)
    return (Y[:, 0] if Y is not None else _iterate(A, B, C, n)) + D


def _settle(y: np.ndarray, final: float, band: float, h: float) -> float:
    """The time [s] after which |y - final| stays within ``band``; inf if never."""
    outside = np.nonzero(np.abs(y - final) > band)[0]
    return 0.0 if len(outside) == 0 else (math.inf if outside[-1] == len(y) - 1 else float(outside[-1] + 1) * h)


def _reference_step(y: np.ndarray, h: float, band: float) -> tuple[float, float]:
    """Overshoot [%] and settling time [s] of a unit reference step's samples ``y`` (at
    ``h`` [s] from the step): the closed-loop runs' own step metrics
    (:func:`petrel_ctrl.closed_loop.step_metrics`), a step never settled in the window inf."""
    m = step_metrics(np.arange(len(y)) * h, y, 0.0, 0.0, 1.0, band)
    st = m["settling_time_s"]
    return m["overshoot_pct"], (st if math.isfinite(st) else math.inf)


def evaluate_loop(g: PIDGains, p: LoopPlant, h: float, gyro: bool, band: float,
                  targets: RobustTargets, omega: np.ndarray) -> LoopEvaluation:
    """One member's closed loop with gains ``g`` (module docstring's criteria)."""
    Ak, Bk, Ck, Dk, _ = pid_matrices(g, h, gyro=gyro)
    Cy = p.C
    A, B, Cu = _close_with(p.A, p.B, Cy, Ak, Bk, Ck, Dk)
    rho = float(np.max(np.abs(np.linalg.eigvals(A))))
    nan = math.nan
    if not rho < 1.0:
        return LoopEvaluation(p.label, rho, 0.0, nan, math.inf, math.inf, math.inf, math.inf)
    Cyo = np.hstack([Cy[:1], np.zeros((1, Ak.shape[0]))])
    # the reference's unit step, and a unit step disturbance at the command (a rudder bias,
    # a current's moment): integral action must take it out within settle_max
    n_steps = int(round(targets.step_duration / h))
    Bd = np.vstack([p.B, np.zeros((Ak.shape[0], 1))])
    Y = _responses(A, np.hstack([B, Bd]), Cyo, n_steps)
    if Y is None:
        Y = np.column_stack([_iterate(A, b[:, None], Cyo, n_steps) for b in (B[:, 0], Bd[:, 0])])
    y, yd = Y[:, 0], Y[:, 1]
    if not (np.all(np.isfinite(y)) and np.all(np.isfinite(yd))):
        return LoopEvaluation(p.label, rho, 0.0, nan, math.inf, math.inf, math.inf, math.inf)
    ov, st = _reference_step(y, h, band)
    iae = float(np.sum(np.abs(y - 1.0)) * h)
    peak = float(np.max(np.abs(yd)))
    dst = _settle(yd, 0.0, band * peak, h) if peak > 0 else 0.0
    # the loop broken at the command: L = -K_fb P on the unit circle (P computed once)
    if p.response.shape[0] != len(omega):
        p = p.with_response(omega, h)
    Kfb = batched_response(Ak, Bk[:, 1:], Ck, Dk[:, 1:], np.exp(1j * p.omega * h))[:, 0, :]
    L = -np.sum(Kfb * p.response, axis=1)
    dm = disk_margin_siso(L)
    noise = nan
    if math.isfinite(p.rate_limit):
        Bn = np.vstack([p.B @ Dk[:, 1:], Bk[:, 1:]])
        W = np.diag(np.square(p.sigma))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", scipy.linalg.LinAlgWarning)  # slow poles near |z| = 1
            X = scipy.linalg.solve_discrete_lyapunov(A, Bn @ W @ Bn.T)
        Du = Dk[:, 1:]
        var_u = float((Cu @ X @ Cu.T + Du @ W @ Du.T)[0, 0])
        cov_1 = float((Cu @ A @ X @ Cu.T + Cu @ Bn @ W @ Du.T)[0, 0])
        noise = math.sqrt(max(2 * var_u - 2 * cov_1, 0.0)) / (p.rate_limit * h)
    return LoopEvaluation(p.label, rho, dm, ov, st, iae, noise, dst)


def frequency_grid(h: float) -> np.ndarray:
    """The disk margin's frequency grid [rad/s]: 1e-4 rad/s to just below Nyquist."""
    return np.logspace(-4, math.log10(0.999 * math.pi / h), 200)
