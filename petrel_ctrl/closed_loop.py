"""Closed-loop simulation of the nonlinear model with a discrete controller, and its metrics.

The plant is the nonlinear model with its six first-order, rate-limited actuators (the
controller commands them) and an optional horizontal current; it is advanced by a compiled
RK4 zero-order-hold step of the controller's sample time.  Each sample the controller sees
the measurements (depth z, attitude phi theta psi, speed u over the water, rates q r) with
seeded white noise and the actuator positions (encoders, exact), and returns six commands, which are checked against Table 3 before
they reach the plant (a controller that asks for more is a bug, and says so).

Metrics (per scenario, SI with names saying otherwise):

* depth and heading steps: rise time (10-90 %), overshoot [% of the step], settling
  time (into ``spec.settle_band`` of the step for good), steady-state error (mean over the
  last 10 % of the run);
* ``depth_rmse_m``, ``heading_rmse_deg``: RMS tracking errors over the run (in glide the
  depth error is the distance outside the yo band);
* actuator travel (sum of |change| of the actual actuator, keyed ``<control>_<unit>``:
  ``m0_kg``, ``lp_m``, ``gamma_r_rad``, ``n_revps``, ``delta_h_rad``, ``delta_v_rad``) and
  saturation time (time the controller output sat at a limit);
* ``max_limit_violation``: largest excess of any actual actuator over its Table 3 range
  (as a fraction of the range) or over its rate limit (as a fraction of the rate), 0 when
  none (excesses below 1e-9, the round-off of the rate estimate |da|/h, count as none);
* energy: propeller shaft work 2 pi C_T rho |n|^3 D^5 dt [J], buoyancy-engine work against
  the ambient pressure g z |d m0| while pumping out (becoming lighter) [J], pump efficiency 1.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import control
import numpy as np

from .actuators import check_controls
from .errors import DivergenceError, InputError
from .frames import wrap_angle
from .model import N_STATES
from .model import outputs as model_outputs
from .params import Vehicle
from .scenario import Scenario
from .signals import CONTROL_NAMES, CONTROL_UNITS, STATE_INDEX, STATE_NAMES
from .control.interface import Controller, References
from .flight import Flight, Guard, measure
from .timeseries import TimeSeries
from .trim import TrimPoint, trim_cruise, trim_glide

__all__ = ["ClosedLoopResult", "Guard", "Step", "initial_trim", "last_step", "limit_violation", "measure", "run", "step_metrics",
           "heading_step_metrics"]

_REF_UNITS = {"depth": "m", "heading": "rad", "speed": "m/s"}
_UNIT_TAG = {"kg": "kg", "m": "m", "rad": "rad", "rev/s": "revps"}
#: the longest run :func:`run` accepts [s] (a day: far beyond any scenario of this vehicle)
MAX_DURATION = 86400.0


@dataclass(frozen=True)
class ClosedLoopResult(TimeSeries):
    """Time histories and metrics of a closed-loop run: a :class:`TimeSeries` (``x`` (N, 18):
    states then actual actuators; ``u`` (N, 6): commands) with the references as channels
    ``depth_ref`` [m], ``heading_ref`` [rad], ``speed_ref`` [m/s], and ``metrics`` and
    ``events`` as in the module docstring.
    """

    scenario: str
    controller: str
    refs: dict[str, np.ndarray]
    metrics: dict[str, Any]
    events: dict[str, Any] = field(default_factory=dict)

    def _extra_channels(self) -> dict[str, tuple[np.ndarray, str]]:
        return {f"{k}_ref": (v, _REF_UNITS[k]) for k, v in self.refs.items()}

    def to_response(self, title: str = "") -> control.TimeResponseData:
        """The run as python-control's ``TimeResponseData`` (see :class:`TimeSeries`)."""
        return super().to_response(title or f"{self.scenario} ({self.controller})")


def initial_trim(vehicle: Vehicle, sc: Scenario) -> TrimPoint:
    """The trim a scenario starts from: level cruise at its speed, or the straight dive."""
    if sc.mode == "cruise":
        return trim_cruise(vehicle, sc.initial_speed, depth=sc.initial_depth)
    assert sc.glide is not None
    return trim_glide(vehicle, -math.radians(sc.glide.path_angle_deg), m0=sc.glide.m0,
                      depth=sc.initial_depth)


def _refs(sc: Scenario, t: float) -> References:
    if sc.mode == "glide":
        assert sc.glide is not None
        return References(depth=math.nan, heading=math.radians(sc.glide.heading_deg), speed=math.nan)
    return References(depth=Scenario.reference_at(sc.depth_ref, t),
                      heading=math.radians(Scenario.reference_at(sc.heading_ref_deg, t)),
                      speed=Scenario.reference_at(sc.speed_ref, t))


def run(vehicle: Vehicle, sc: Scenario, controller: Controller, *, duration: float | None = None,
        start: TrimPoint | None = None, progress: Callable[[int, int], None] | None = None,
        guard: Guard = Guard(), plant_code: str | None = None) -> ClosedLoopResult:
    """Run a scenario in closed loop from its initial trim.

    ``duration`` [s] overrides the scenario's (short test runs); ``progress(k, n)`` is
    called every 100 samples (a progress bar).  Raises :class:`DivergenceError` (a
    :class:`SimulationError`: time, state, commands) if the state leaves the ``guard``'s
    domain (default: the model's).  ``plant_code``: how the plant is evaluated
    (:data:`petrel_ctrl.flight.PLANT_CODES`; default ``$PETREL_CTRL_PLANT``, else interpreted).
    """
    t0_wall = time.perf_counter()
    h = sc.dt
    T = sc.duration if duration is None else duration
    if isinstance(T, bool) or not isinstance(T, (int, float)) or not (h <= T <= MAX_DURATION):
        raise InputError(f"duration = {T!r} s: expected a number in [{h:g} (one sample), {MAX_DURATION:g}] s")
    n_steps = int(round(T / h))
    tp = start or initial_trim(vehicle, sc)
    x = np.r_[tp.x, tp.u]
    x[STATE_INDEX["psi"]] = math.radians(sc.initial_heading_deg)
    flight = Flight(vehicle, h, current=sc.current.parameters() if sc.current.any else None, noise=sc.noise,
                    seed=sc.seed, guard=guard, code=plant_code)
    ts = np.arange(n_steps + 1) * h
    X = np.empty((n_steps + 1, len(x)))
    U = np.empty((n_steps + 1, len(CONTROL_NAMES)))
    R = {k: np.empty(n_steps + 1) for k in ("depth", "heading", "speed")}
    X[0] = x
    controller.start(flight.measure(x), _refs(sc, 0.0), tp.u)
    for k in range(n_steps + 1):
        t = ts[k]
        refs = _refs(sc, t)
        for key in R:
            R[key][k] = getattr(refs, key)
        if progress is not None and k % 100 == 0:
            progress(k, n_steps)
        u = controller.step(t, flight.measure(x), refs)
        check_controls(vehicle, u, where=f"{controller.name} command at t = {t:.2f} s:")
        U[k] = u
        if k == n_steps:
            break
        x = flight.step(x, u)
        why = flight.violation(x)
        if why is not None:
            state = ", ".join(f"{n}={v:.4g}" for n, v in zip(STATE_NAMES, x[:N_STATES]))
            cmd = ", ".join(f"{n}={v:.4g}" for n, v in zip(CONTROL_NAMES, u))
            raise DivergenceError(
                f"closed loop left its domain ({why}) at t = {ts[k + 1]:.2f} s in {sc.name} "
                f"({controller.name}): state {state} [SI, rad]; commands {cmd}", t=float(ts[k + 1]), why=why)
        X[k + 1] = x
    wall = time.perf_counter() - t0_wall
    res = ClosedLoopResult(ts, X, U, scenario=sc.name, controller=controller.name, refs=R, metrics={},
                           events=dict(controller.events))
    # the bound every controller flew the scenario under, with the run's numbers (like for like)
    metrics = {**_metrics(vehicle, sc, res), "pitch_bound_deg": sc.pitch_bound_deg, "sim_time_s": float(ts[-1]),
               "wall_time_s": wall}
    return dataclasses.replace(res, metrics=metrics)


class Step(NamedTuple):
    """A change of a reference: at ``t`` [s] from ``v0`` to ``v1`` (the table's unit), of
    ``size`` |v1 - v0| (a heading's the shorter way round, [deg])."""

    t: float
    v0: float
    v1: float
    size: float


def last_step(table: Sequence[tuple[float, float]], t_end: float = math.inf, heading: bool = False) -> Step | None:
    """The last change of a reference table ``[(time [s], value), ...]`` at a time before
    ``t_end`` [s], or None.  An entry that repeats the value before it (a hold; for a
    heading [deg], one whole turns from it) is no step: a step metric of it would divide by
    a zero step."""
    out = None
    for (_, v0), (t1, v1) in zip(table, table[1:]):
        if t1 >= t_end:
            break
        size = abs(wrap_angle(v1 - v0, 360.0)) if heading else abs(v1 - v0)
        if size > 0.0:
            out = Step(float(t1), float(v0), float(v1), float(size))
    return out


def step_metrics(t: np.ndarray, y: np.ndarray, t_step: float, y0: float, y1: float,
                 band: float, t_end: float | None = None) -> dict[str, float]:
    """Rise time (10-90 %), overshoot [% of the step], settling time and steady-state error of a
    response y(t) to a step from y0 to y1 at t_step, up to t_end (default the end)."""
    if y1 == y0:
        raise InputError(f"step_metrics: y0 = y1 = {y0!r}: a step needs two different values")
    t_end = t[-1] if t_end is None else t_end
    k = (t >= t_step) & (t <= t_end)
    if not np.any(k):
        raise InputError(f"step_metrics: no sample in [t_step, t_end] = [{float(t_step):g}, {float(t_end):g}] s "
                         f"(the samples span [{float(t[0]):g}, {float(t[-1]):g}] s)")
    tt, yy = t[k], y[k]
    dy = y1 - y0
    s = (yy - y0) / dy  # 0 -> 1
    i10 = np.argmax(s >= 0.1) if np.any(s >= 0.1) else None
    i90 = np.argmax(s >= 0.9) if np.any(s >= 0.9) else None
    rise = float(tt[i90] - tt[i10]) if i10 is not None and i90 is not None else math.nan
    overshoot = 100.0 * float(max(0.0, np.max(s) - 1.0))
    out = np.nonzero(np.abs(s - 1.0) > band)[0]
    settle = float(tt[out[-1] + 1] - t_step) if len(out) and out[-1] + 1 < len(tt) else (
        0.0 if not len(out) else math.nan)
    tail = tt >= tt[-1] - 0.1 * (tt[-1] - t_step)
    sse = float(np.mean(np.abs(yy[tail] - y1)))
    return {"rise_time_s": rise, "overshoot_pct": overshoot, "settling_time_s": settle, "steady_state_error": sse}


def heading_step_metrics(t: np.ndarray, psi_deg: np.ndarray, t_step: float, v0_deg: float, v1_deg: float,
                         band: float, t_end: float | None = None) -> dict[str, float]:
    """:func:`step_metrics` of a heading step [deg], with headings as angles.

    ``psi_deg`` is the heading as integrated (not wrapped).  The step starts from the
    equivalent of ``v0_deg`` nearest the heading at ``t_step`` and ends on the equivalent
    of ``v1_deg`` nearest the final heading: a 180 deg step taken the other way round ends
    360 deg from ``v1_deg`` and is still a 180 deg step, with no 360 deg error.
    """
    if wrap_angle(v1_deg - v0_deg, 360.0) == 0.0:
        raise InputError(f"heading_step_metrics: {v0_deg!r} -> {v1_deg!r} deg is no net turn, not a step")
    if not t[0] <= t_step <= t[-1]:
        raise InputError(f"heading_step_metrics: t_step = {float(t_step):g} s is outside the samples "
                         f"[{float(t[0]):g}, {float(t[-1]):g}] s")
    k0 = int(np.searchsorted(t, t_step))  # < len(t): t_step <= t[-1]
    v0 = psi_deg[k0] + wrap_angle(v0_deg - psi_deg[k0], 360.0)
    v1 = psi_deg[-1] + wrap_angle(v1_deg - psi_deg[-1], 360.0)
    return step_metrics(t, psi_deg, t_step, v0, v1, band, t_end)


def limit_violation(vehicle: Vehicle, A: np.ndarray, h: float) -> float:
    """The actual actuators' (N, 6) largest excess over their Table 3 range (as a fraction of
    the range) or over their rate limit (as a fraction of the rate) at sample time h [s]; 0
    when none (excesses below 1e-9, the round-off of the rate estimate |da|/h, count as none)."""
    lo, hi = np.array(vehicle.limits.lower), np.array(vehicle.limits.upper)
    rate = np.array(vehicle.actuators.rate)
    excess_range = np.max(np.maximum(A - hi, lo - A) / (hi - lo))
    excess_rate = np.max((np.abs(np.diff(A, axis=0)) / h - rate) / rate) if len(A) > 1 else -1.0
    worst = float(max(0.0, excess_range, excess_rate))
    return worst if worst > 1e-9 else 0.0


def _metrics(vehicle: Vehicle, sc: Scenario, res: ClosedLoopResult) -> dict[str, Any]:
    t, m = res.t, {}
    h = sc.dt
    z, psi = res["z"], res["psi"]
    if sc.mode == "cruise":
        m["depth_rmse_m"] = float(np.sqrt(np.mean((z - res.refs["depth"]) ** 2)))
        # the last step of each reference that the run reaches (a shortened run may end
        # before a step; a hold is no step)
        for key, table, y in (("depth_step", sc.depth_ref, z), ("heading_step", sc.heading_ref_deg, np.degrees(psi)),
                              ("speed_step", sc.speed_ref, res["u"])):
            st = last_step(table, t[-1], heading=key == "heading_step")
            if st is not None:
                metric = heading_step_metrics if key == "heading_step" else step_metrics
                m[key] = metric(t, y, st.t, st.v0, st.v1, sc.spec.settle_band)
        if "heading_step" in m:
            m["heading_step"]["steady_state_error_deg"] = m["heading_step"].pop("steady_state_error")
        if len(sc.depth_ref) == 1:
            m["depth_max_deviation_m"] = float(np.max(np.abs(z - res.refs["depth"])))
    else:
        g = sc.glide
        assert g is not None
        outside = np.maximum(0.0, g.depth_top - z) + np.maximum(0.0, z - g.depth_bottom)
        m["depth_rmse_m"] = float(np.sqrt(np.mean(outside**2)))
        m["depth_overshoot_bottom_m"] = float(max(0.0, np.max(z) - g.depth_bottom))
        sw = res.events.get("switches", [])
        m["yos_completed"] = sum(1 for s in sw if s["to"] == "dive")
        # glide path angle over the water on the steady parts (no switch in the last 150 s)
        # the model's path angle of the velocity over the water (exact, with roll)
        h_out = model_outputs().map(len(t))(res.x[:, :N_STATES].T)
        path = np.degrees(np.array(h_out[3]).ravel())
        t_sw = np.array([s["t"] for s in sw])
        steady = np.array([not np.any((ti - t_sw >= 0) & (ti - t_sw < 150.0)) for ti in t]) & (t > 150.0)
        if np.any(steady):
            m["glide_angle_error_deg"] = float(np.sqrt(np.mean((np.abs(path[steady]) - g.path_angle_deg) ** 2)))
    psi_err = np.degrees(wrap_angle(psi - res.refs["heading"]))
    m["heading_rmse_deg"] = float(np.sqrt(np.mean(psi_err**2)))
    m["heading_final_error_deg"] = float(np.mean(np.abs(psi_err[t >= t[-1] - 0.1 * t[-1]])))
    # actuators: travel, saturation, limit violations
    A = res.x[:, N_STATES:]
    m["max_limit_violation"] = limit_violation(vehicle, A, h)
    # travel in each actuator's unit, named with it (n in rev/s of change)
    m["actuator_travel"] = {f"{n}_{_UNIT_TAG[u]}": float(np.sum(np.abs(np.diff(A[:, i]))))
                            for i, (n, u) in enumerate(zip(CONTROL_NAMES, CONTROL_UNITS))}
    m["saturation_time_s"] = res.events.get("saturated_s", {})
    n_rps = A[:, 3]
    v = vehicle
    P = 2 * math.pi * v.propeller.C_T * v.environment.rho * np.abs(n_rps) ** 3 * v.geometry.D**5
    m["energy_propeller_J"] = float(np.sum(P[:-1]) * h)
    dm = np.diff(A[:, 0])
    m["energy_buoyancy_J"] = float(np.sum(v.environment.g * np.maximum(z[:-1], 0.0) * np.maximum(-dm, 0.0)))
    return m
