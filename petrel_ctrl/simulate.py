"""Open-loop simulation of the nonlinear model with piecewise-constant control schedules.

Each constant-control segment is one call of a CasADi CVODES integrator (BDF, adaptive
step, error-controlled) over a fixed output grid; the right-hand side is the compiled
CasADi function of :mod:`petrel_ctrl.model`, so no Python code runs on the hot path.
Time inside a segment is scaled to [0, 1] so that one integrator per number of output
samples serves every segment length (integrators are cached).

For zero-order-hold closed loops, :func:`zoh_step` gives a compiled one-sample step.
"""

from __future__ import annotations

import functools
import math
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from .actuators import check_controls
from .errors import InputError, SimulationError
from .model import N_CONTROLS, N_STATES, dynamics, dynamics_in_current, dynamics_with_actuators, parametric_dynamics
from .model import outputs as model_outputs
from .params import Vehicle
from .signals import CONTROL_NAMES, OUTPUT_NAMES, OUTPUT_UNITS, STATE_NAMES
from .timeseries import TimeSeries
from .validate import finite_real, integer_in, positive

__all__ = ["Segment", "SimResult", "simulate", "zoh_step", "flight_step", "RK4_MAX_STEP", "array_call", "DEFAULT_X0",
           "parametric_flight_step", "flight_substeps"]

#: The paper's initial state (sec. 4): u = 0.01 m/s, everything else zero.
DEFAULT_X0 = np.r_[0.01, np.zeros(N_STATES - 1)]

# Integrator tolerances: relative 1e-8 and absolute 1e-10 keep steady values (speeds,
# angles, diameters) accurate to ~1e-7 relative while the 4000 s spiral takes ~10 ms.
_RTOL, _ATOL = 1e-8, 1e-10


@dataclass(frozen=True, kw_only=True)
class Segment:
    """A constant-control piece of a schedule.

    Attributes
    ----------
    duration : float
        Length [s] (> 0); with ``until_heading_change_rad`` the largest length allowed.
    controls : mapping or array_like
        Control values by name (missing ones are 0) or as a (6,) array in
        :data:`CONTROL_NAMES` order [kg, m, rad, rev/s, rad, rad].
    until_heading_change_rad : float, optional
        End the segment at the first sample where |psi - psi_start| reaches this [rad].
    label : str
        Name of the segment in results and plots.
    """

    duration: float
    controls: Mapping[str, float] | Sequence[float]
    until_heading_change_rad: float | None = None
    label: str = ""

    def __post_init__(self) -> None:
        if not (math.isfinite(self.duration) and self.duration > 0):
            raise SimulationError(f"segment {self.label!r}: duration = {self.duration!r} s; expected > 0")
        h = self.until_heading_change_rad
        if h is not None and not (math.isfinite(h) and h > 0):
            raise SimulationError(
                f"segment {self.label!r}: until_heading_change_rad = {h!r}; expected > 0"
            )


@dataclass(frozen=True)
class SimResult(TimeSeries):
    """Time histories of a simulation: a :class:`TimeSeries` with the model's named outputs
    as channels.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Sample times [s].
    x : ndarray, shape (N, 12) or (N, 18)
        States (:data:`STATE_NAMES`; then the actual actuator positions if simulated).
    u : ndarray, shape (N, 6)
        Control commands held from each sample to the next.
    outputs : dict of str -> ndarray (N,)
        ``speed`` [m/s], ``alpha``, ``beta``, ``path_angle`` [rad], ``depth`` [m].
    segments : tuple of (label, t_start, t_end)
    """

    outputs: dict[str, np.ndarray]
    segments: tuple[tuple[str, float, float], ...] = field(default=())

    def _extra_channels(self) -> dict[str, tuple[np.ndarray, str]]:
        units = dict(zip(OUTPUT_NAMES, OUTPUT_UNITS))
        return {n: (o, units.get(n, "")) for n, o in self.outputs.items()}

    def segment(self, label: str) -> SimResult:
        """The part of the result belonging to the segment called ``label``."""
        for lab, t0, t1 in self.segments:
            if lab == label:
                return self.between(t0, t1)
        raise KeyError(f"no segment {label!r}; segments are {[s[0] for s in self.segments]}")

    def between(self, t0: float, t1: float) -> SimResult:
        """Samples with t0 <= t <= t1 [s]."""
        k = (self.t >= t0 - 1e-9) & (self.t <= t1 + 1e-9)
        return SimResult(self.t[k], self.x[k], self.u[k], {n: o[k] for n, o in self.outputs.items()},
                         tuple(s for s in self.segments if s[1] < t1 and s[2] > t0))


@functools.lru_cache(maxsize=64)
def _segment_integrator(vehicle: Vehicle, actuators: bool, n_out: int, max_steps: int) -> ca.Function:
    f = dynamics_with_actuators(vehicle) if actuators else dynamics(vehicle)
    nx = f.size1_in(0)
    x = ca.SX.sym("x", nx)
    p = ca.SX.sym("p", N_CONTROLS + 1)  # controls, then the segment length T [s]
    ode = p[N_CONTROLS] * f(x, p[:N_CONTROLS])[0]  # d/dtau with t = T tau
    grid = np.arange(1, n_out + 1) / n_out
    # SUNDIALS' own warnings go to stderr; failures are reported by simulate() instead.
    opts = {"reltol": _RTOL, "abstol": _ATOL, "max_num_steps": max_steps,
            "disable_internal_warnings": True}
    return ca.integrator("segment", "cvodes", {"x": x, "p": p, "ode": ode}, 0.0, grid, opts)


_CVODES_WHY = {
    "CV_TOO_MUCH_WORK": "the step budget ran out (max_steps = {max_steps} per sample)",
    "CV_CONV_FAILURE": "the corrector did not converge (a stiff or non-smooth state)",
    "CV_ERR_FAILURE": "the error test failed repeatedly (a state changing too fast)",
}


def _cvodes_reason(exc: RuntimeError, max_steps: int) -> str:
    """CVODES's return flag and what it means, instead of CasADi's call stack."""
    m = re.search(r'CVode returned "(\w+)"', str(exc))
    if not m:
        return str(exc).splitlines()[-1].strip()
    why = _CVODES_WHY.get(m.group(1), "see the CVODES documentation")
    return f"CVODES returned {m.group(1)}: {why.format(max_steps=max_steps)}"


def _fmt(vec: np.ndarray, names: Sequence[str]) -> str:
    return ", ".join(f"{n}={v:.6g}" for n, v in zip(names, vec))


def _checked_start(vehicle: Vehicle, schedule: Sequence[Segment], x0: Any, dt: float, actuators: bool,
                   pitch_limit_deg: float, max_steps: int) -> tuple[list[np.ndarray], np.ndarray]:
    """:func:`simulate`'s arguments checked: the segments' controls and the initial state."""
    positive("dt", dt, unit="s", error=SimulationError)
    finite_real("pitch_limit_deg", pitch_limit_deg, lo=0.0, hi=90.0, lo_open=True, hi_open=True, unit="deg",
                error=SimulationError)
    if len(schedule) == 0:
        raise SimulationError("schedule is empty; expected at least one Segment")
    integer_in("max_steps", max_steps, 1, 10**9, error=SimulationError)
    controls = [check_controls(vehicle, s.controls, where=f"segment {s.label!r}:") for s in schedule]
    nx = N_STATES + (N_CONTROLS if actuators else 0)
    x = DEFAULT_X0.copy() if x0 is None else np.asarray(x0, dtype=float).ravel()
    if actuators and x.shape == (N_STATES,):
        x = np.r_[x, controls[0]]
    if x.shape != (nx,) or not np.all(np.isfinite(x)):
        raise SimulationError(f"x0 = {x!r}: expected {nx} finite numbers")
    return controls, x


def simulate(
    vehicle: Vehicle,
    schedule: Sequence[Segment],
    x0: Any = None,
    *,
    dt: float = 0.1,
    actuators: bool = False,
    pitch_limit_deg: float = 85.0,
    max_steps: int = 200_000,
) -> SimResult:
    """Simulate the nonlinear model through a schedule of constant-control segments.

    Parameters
    ----------
    vehicle : Vehicle
    schedule : sequence of Segment
    x0 : array_like, shape (12,) or (18,), optional
        Initial state (default :data:`DEFAULT_X0`, the paper's).  With ``actuators`` a
        (12,) state is extended by actuators at the first segment's controls.
    dt : float
        Largest output sample spacing [s]; each segment is split into equal samples.
    actuators : bool
        Simulate the first-order rate-limited actuators (commands are the schedule).
    pitch_limit_deg : float
        Stop with :class:`SimulationError` if |pitch| exceeds this [deg] (Euler-angle
        singularity at 90 deg).
    max_steps : int
        The integrator's step budget per output sample (CVODES ``max_num_steps``); a
        segment that needs more fails with :class:`SimulationError`.

    Returns
    -------
    SimResult

    Raises
    ------
    ControlLimitError
        A segment's control is outside Table 3.
    SimulationError
        The integrator failed, the state became non-finite or the pitch left its range;
        the message gives the time, state and input.
    """
    controls, x = _checked_start(vehicle, schedule, x0, dt, actuators, pitch_limit_deg, max_steps)
    nx = len(x)
    names = STATE_NAMES + tuple(f"{n}_actual" for n in CONTROL_NAMES)[: nx - N_STATES]

    ts, xs, us, segs = [np.array([0.0])], [x[None, :]], [], []
    t = 0.0
    for seg, u in zip(schedule, controls):
        T, X = _segment(vehicle, seg, u, x, t, dt, actuators, max_steps, pitch_limit_deg, names)
        ts.append(T)
        xs.append(X)
        us.append(np.repeat(u[None, :], len(T), axis=0))
        segs.append((seg.label, t, float(T[-1])))
        t, x = float(T[-1]), X[-1]

    t_all, x_all = np.concatenate(ts), np.vstack(xs)
    # The command on [t_k, t_k+1) is that of the segment the interval belongs to; the
    # last sample repeats the final command.
    u_all = np.vstack([np.vstack(us), np.vstack(us)[-1:]])
    out = model_outputs().map(len(t_all))(x_all[:, :N_STATES].T)
    outputs = {n: np.array(o).ravel() for n, o in zip(OUTPUT_NAMES, out)}
    return SimResult(t_all, x_all, u_all, outputs, tuple(segs))


def _segment(vehicle: Vehicle, seg: Segment, u: np.ndarray, x: np.ndarray, t: float, dt: float, actuators: bool,
             max_steps: int, pitch_limit_deg: float, names: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
    """One constant-control segment from state ``x`` at ``t`` [s]: its sample times and
    states (cut where the heading has turned far enough, if the segment says so), or the
    SimulationError that says where and why it failed."""
    n_out = max(1, math.ceil(seg.duration / dt - 1e-9))
    integ = _segment_integrator(vehicle, actuators, n_out, max_steps)
    try:
        sol = integ(x0=x, p=np.r_[u, seg.duration])
        X = np.array(sol["xf"]).T
    except RuntimeError as exc:
        raise SimulationError(
            f"integrator failed in segment {seg.label!r} starting at t = {t:.3f} s "
            f"(state: {_fmt(x, names)}; input: {_fmt(u, CONTROL_NAMES)}): {_cvodes_reason(exc, max_steps)}"
        ) from None
    T = t + seg.duration * np.arange(1, n_out + 1) / n_out
    bad = ~np.all(np.isfinite(X), axis=1) | (np.abs(X[:, 7]) > math.radians(pitch_limit_deg))
    if seg.until_heading_change_rad is not None:
        turned = np.abs(X[:, 8] - x[8]) >= seg.until_heading_change_rad
        if turned.any():
            k = int(np.argmax(turned)) + 1
            X, T, bad = X[:k], T[:k], bad[:k]
    if bad.any():
        k = int(np.argmax(bad))
        raise SimulationError(
            f"state left the model's domain (non-finite, or |pitch| > {pitch_limit_deg} deg) "
            f"at t = {T[k]:.3f} s in segment {seg.label!r} (state: {_fmt(X[k], names)}; "
            f"input: {_fmt(u, CONTROL_NAMES)})"
        )
    return T, X


@functools.lru_cache(maxsize=32)
def zoh_step(vehicle: Vehicle, h: float, actuators: bool = False, substeps: int = 4,
             current: bool = False) -> ca.Function:
    """Compiled zero-order-hold step ``F(x, u) -> x_next`` over ``h`` [s] (RK4 substeps).

    For closed-loop simulation with a discrete controller at sample time ``h``; the
    control ``u`` (6,) is held over the step.  Fixed step: choose ``h / substeps`` well
    below the fastest time constant (0.1 s rudder actuators, 0.25 s roll rate).  With
    ``current`` the function is ``F(x, u, c)`` with the current profile parameters of
    :func:`petrel_ctrl.model.dynamics_in_current`.
    """
    fc = dynamics_in_current(vehicle, actuators)
    nx = fc.size1_in(0)
    x = ca.SX.sym("x", nx)
    u = ca.SX.sym("u", N_CONTROLS)
    c = ca.SX.sym("c", fc.size1_in(2))
    f = (lambda xx: fc(xx, u, c)) if current else (lambda xx: fc(xx, u, ca.DM.zeros(c.numel())))
    xk = _rk4(f, x, h, substeps)
    if current:
        return ca.Function("F", [x, u, c], [xk], ["x", "u", "c"], ["x_next"])
    return ca.Function("F", [x, u], [xk], ["x", "u"], ["x_next"])


#: the longest RK4 substep of a closed-loop flight [s]: well below the 0.1 s rudder actuator
#: time constant (and the 0.25 s roll rate), so the integration error is the controller's
#: business, not the integrator's
RK4_MAX_STEP = 0.025


def _rk4(f: Callable[[Any], Any], x: Any, h: float, substeps: int) -> Any:
    """``substeps`` classical Runge-Kutta steps of ``x' = f(x)`` over ``h`` [s]."""
    dh = h / substeps
    xk = x
    for _ in range(substeps):
        k1 = f(xk)
        k2 = f(xk + dh / 2 * k1)
        k3 = f(xk + dh / 2 * k2)
        k4 = f(xk + dh * k3)
        xk = xk + dh / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return xk


def flight_substeps(h: float) -> int:
    """The RK4 substeps of a flight sample of ``h`` [s]: each at most :data:`RK4_MAX_STEP`."""
    return max(1, math.ceil(h / RK4_MAX_STEP - 1e-9))


def flight_step(vehicle: Vehicle, h: float, *, current: bool = False) -> ca.Function:
    """The zero-order-hold step every closed-loop flight integrates (``closed_loop.run``,
    the mission runner, ``loops.measure_response``): :func:`zoh_step` over the sample time
    ``h`` [s] with the actuators, in substeps of at most :data:`RK4_MAX_STEP`."""
    return zoh_step(vehicle, h, actuators=True, substeps=flight_substeps(h), current=current)


def parametric_flight_step(vehicle: Vehicle, h: float) -> tuple[ca.Function, tuple[str, ...]]:
    """:func:`flight_step` with the current and the plant's numbers as inputs,
    ``F(x, u, c, p) -> x_next`` (:func:`petrel_ctrl.model.parametric_dynamics`: ``p`` the
    floats of its sections, in the order of the names returned), the function a compiled
    plant is generated from.  Still water is ``c = 0``."""
    fp, names = parametric_dynamics(vehicle)
    x = ca.SX.sym("x", fp.size1_in(0))
    u = ca.SX.sym("u", N_CONTROLS)
    c = ca.SX.sym("c", fp.size1_in(2))
    p = ca.SX.sym("p", fp.size1_in(3))
    xk = _rk4(lambda xx: fp(xx, u, c, p), x, h, flight_substeps(h))
    return ca.Function("petrel_flight_step", [x, u, c, p], [xk], ["x", "u", "c", "p"], ["x_next"]), names


def array_call(F: ca.Function, fixed: Mapping[int, Any] | None = None) -> Callable[..., np.ndarray]:
    """``F``'s numeric evaluation on float arrays, ``f(*args) -> ndarray`` (its first output,
    flattened, a new array each call), through CasADi's function buffer.

    The same arithmetic as ``np.array(F(*args)).ravel()`` (bit for bit) without converting
    each argument to a ``DM`` and the result back: on the closed loop's 18-state RK4 step
    that conversion was half of the call's 100 us.  For dense inputs and output (an SX
    function of dense symbols, as :func:`zoh_step` returns).  ``fixed``: inputs (by index)
    given once here, the call then taking only the others, in order (a compiled plant's
    current and parameters).
    """
    if not all(F.sparsity_in(i).is_dense() for i in range(F.n_in())) or not F.sparsity_out(0).is_dense():
        raise InputError(f"array_call: {F.name()} has a sparse input or output; expected dense ones")
    buf, f_eval = F.buffer()
    args = [np.zeros(F.nnz_in(i)) for i in range(F.n_in())]
    out = np.zeros(F.nnz_out(0))
    for i, a in enumerate(args):
        buf.set_arg(i, memoryview(a))
    buf.set_res(0, memoryview(out))

    def put(i: int, a: np.ndarray, v: Any) -> None:
        v = np.ravel(v)
        if v.size != a.size:
            raise InputError(f"{F.name()}: argument {i} ({F.name_in(i)}) has {v.size} values, expected {a.size}")
        a[:] = v

    fixed = fixed or {}
    for i, v in fixed.items():
        put(i, args[i], v)
    free = [(i, args[i]) for i in range(len(args)) if i not in fixed]

    def call(*values: Any) -> np.ndarray:
        if len(values) != len(free):
            raise InputError(f"{F.name()}: {len(values)} argument(s) given, expected {len(free)}")
        for (i, a), v in zip(free, values):
            put(i, a, v)
        f_eval()
        return out.copy()

    # the buffer holds raw pointers into the argument arrays (the fixed ones included, which
    # the call never touches): both live as long as the closure
    call.buffer, call.args = buf, args  # type: ignore[attr-defined]
    return call

