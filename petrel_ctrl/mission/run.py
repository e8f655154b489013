"""A mission in closed loop on the nonlinear model, and its metrics.

The plant is the model with its rate-limited actuators in the mission's current, advanced
by the compiled RK4 zero-order-hold step of the mission's sample time (as
:func:`petrel_ctrl.closed_loop.run`); the :class:`MissionSupervisor` gives the commands,
each checked against Table 3 before it reaches the plant.

Metrics (SI, names saying otherwise): duration, distance over ground (the true track), the
electrical energy by subsystem and by leg (:mod:`.energy`, from the actual actuators), the
energy per km over ground by mode, cost of transport [J/m] and the range on the battery
[km]; every transition's duration, depth change and energy; the waypoints with their
closest true approach; the fixes and the current estimate against the current the vehicle
flew through (time-averaged over each underwater interval); the largest command change per
sample as a fraction of the rate limit (<= 1 by construction), and the actuators' largest
excess over their range or rate (0 when none).
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from ..actuators import check_controls
from ..closed_loop import limit_violation
from ..flight import Flight, Guard
from ..errors import DivergenceError
from ..validate import finite_real
from ..model import N_STATES, current_n
from ..params import Vehicle
from ..signals import CONTROL_NAMES, STATE_INDEX, STATE_NAMES
from ..timeseries import TimeSeries
from ..trim import trim_cruise, trim_glide
from .energy import SUBSYSTEMS, energy_increments
from .navigation import Navigator
from .spec import Mission
from .guard import guard_metrics
from .supervisor import STATES, MissionSupervisor

__all__ = ["MissionResult", "run_mission", "mission_metrics", "MAX_MISSION_DURATION"]

#: the longest mission simulated [s] (two days)
MAX_MISSION_DURATION = 172800.0
_MODES = ("glide", "cruise", "surface")


@dataclass(frozen=True)
class MissionResult(TimeSeries):
    """Time histories and metrics of a mission: a :class:`TimeSeries` (``x`` (N, 18): states,
    then actual actuators; ``u`` (N, 6): commands) with channels ``heading_ref`` [rad],
    ``depth_ref`` [m], ``north_nav``, ``east_nav`` [m] (the navigation estimate),
    ``current_north_est``, ``current_east_est`` [m/s], ``fsm_state``, ``mode_index``,
    ``leg_index`` (the indices below, for the CSV); ``state`` and ``mode`` per sample
    (indices into :data:`STATES` and ('glide', 'cruise', 'surface')), ``leg`` per sample; the
    supervisor's records and the metrics (module docstring)."""

    mission: str
    controller: str
    channels_extra: dict[str, tuple[np.ndarray, str]]
    state: np.ndarray
    mode: np.ndarray
    leg: np.ndarray
    leg_labels: tuple[str, ...]
    transitions: tuple[dict[str, Any], ...]
    mode_changes: tuple[dict[str, Any], ...]
    waypoints: tuple[dict[str, Any], ...]
    fixes: tuple[dict[str, Any], ...]
    metrics: dict[str, Any] = field(default_factory=dict)
    events: tuple[dict[str, Any], ...] = ()

    def _extra_channels(self) -> dict[str, tuple[np.ndarray, str]]:
        return dict(self.channels_extra)

    @property
    def north(self) -> np.ndarray:
        return self.x[:, STATE_INDEX["x"]]

    @property
    def east(self) -> np.ndarray:
        return self.x[:, STATE_INDEX["y"]]

    def states_visited(self) -> set[str]:
        return {STATES[i] for i in np.unique(self.state)}


def _initial_state(vehicle: Vehicle, mission: Mission) -> tuple[np.ndarray, np.ndarray]:
    ini = mission.initial
    if ini.mode == "cruise":
        tp = trim_cruise(vehicle, ini.speed, depth=ini.depth)
    else:
        tp = trim_glide(vehicle, -math.radians(ini.path_angle_deg), m0=ini.m0, depth=ini.depth)
    x = np.r_[tp.x, tp.u]
    x[STATE_INDEX["psi"]] = math.radians(ini.heading_deg)
    x[STATE_INDEX["x"]] = x[STATE_INDEX["y"]] = 0.0
    return x, tp.u.copy()


def _pinned(x_next: np.ndarray, x: np.ndarray, c_surface: np.ndarray, h: float) -> np.ndarray:
    """The body held at rest, level, at z = 0, drifting with the surface current (the
    actuators move as the plant made them); u = 0.01 m/s, the paper's 'at rest' (the model's
    rate derivatives divide by the speed)."""
    out = x_next.copy()
    out[:N_STATES] = 0.0
    out[STATE_INDEX["u"]] = 0.01
    out[STATE_INDEX["psi"]] = x[STATE_INDEX["psi"]]
    out[STATE_INDEX["x"]] = x[STATE_INDEX["x"]] + h * c_surface[0]
    out[STATE_INDEX["y"]] = x[STATE_INDEX["y"]] + h * c_surface[1]
    return out


def _left_domain(mission: Mission, sup: MissionSupervisor, x: np.ndarray, t: float, why: str) -> DivergenceError:
    """The error of a mission whose state ``x`` left the guard's domain at ``t`` [s]."""
    state = ", ".join(f"{n}={v:.4g}" for n, v in zip(STATE_NAMES, x[:N_STATES]))
    return DivergenceError(f"mission {mission.name!r} left its domain ({why}) at t = {t:.1f} s in state "
                           f"{sup.state!r}, leg {sup.leg_index + 1}: state {state} [SI, rad]", t=t, why=why)


@dataclass
class _Log:
    """What a mission run records each sample: state, commands, the machine's state, mode
    and leg (indices), the references and the navigation estimate."""

    X: list = field(default_factory=list)
    U: list = field(default_factory=list)
    S: list = field(default_factory=list)
    M: list = field(default_factory=list)
    L: list = field(default_factory=list)
    R: list = field(default_factory=list)
    NAV: list = field(default_factory=list)

    def record(self, x: np.ndarray, u: np.ndarray, sup: MissionSupervisor, nav: Navigator) -> None:
        self.X.append(x)
        self.U.append(u)
        self.S.append(STATES.index(sup.state))
        self.M.append(_MODES.index(sup.flying_mode))
        self.L.append(sup.leg_index)
        self.R.append((sup.refs.heading, sup.refs.depth))
        self.NAV.append(np.r_[nav.position_ne, nav.current_ne])


def _not_done(mission: Mission, sup: MissionSupervisor, max_duration: float) -> DivergenceError:
    """The error of a mission still flying at ``max_duration`` [s]."""
    return DivergenceError(f"mission {mission.name!r} not done after max_duration = {max_duration:g} s: in state "
                           f"{sup.state!r}, leg {sup.leg_index + 1} of {len(mission.legs)} "
                           f"({mission.legs[sup.leg_index].label})", t=max_duration, why="not done")


def _result(mission: Mission, sup: MissionSupervisor, nav: Navigator, h: float, log: _Log) -> MissionResult:
    """The flown samples as a :class:`MissionResult` (without its metrics): states,
    commands, the machine's state, mode and leg, the references and the navigation
    estimate as channels, and the supervisor's records."""
    X, U, S, M, L, R, NAV = log.X, log.U, log.S, log.M, log.L, log.R, log.NAV
    t_arr = np.arange(len(X)) * h
    R_arr, NAV_arr = np.array(R), np.array(NAV)
    extra = {"heading_ref": (R_arr[:, 0], "rad"), "depth_ref": (R_arr[:, 1], "m"),
             "north_nav": (NAV_arr[:, 0], "m"), "east_nav": (NAV_arr[:, 1], "m"),
             "current_north_est": (NAV_arr[:, 2], "m/s"), "current_east_est": (NAV_arr[:, 3], "m/s"),
             # the machine's state, the mode and the leg, as indices (STATES, _MODES, mission.legs)
             "fsm_state": (np.array(S, dtype=float), "1"), "mode_index": (np.array(M, dtype=float), "1"),
             "leg_index": (np.array(L, dtype=float), "1")}
    res = MissionResult(t_arr, np.array(X), np.array(U), mission=mission.name,
                        controller="+".join(sorted({lg.controller for lg in mission.legs})),
                        channels_extra=extra, state=np.array(S), mode=np.array(M), leg=np.array(L),
                        leg_labels=tuple(lg.label for lg in mission.legs), transitions=tuple(sup.transitions),
                        mode_changes=tuple(sup.mode_changes), waypoints=tuple(sup.waypoints),
                        fixes=tuple(nav.fixes), events=tuple(sup.events))
    return res


def run_mission(vehicle: Vehicle, mission: Mission, *, plant: Vehicle | None = None,
                controller: str | None = None, max_duration: float = 36000.0,
                progress: Callable[[float, float], None] | None = None,
                guard: Guard = Guard()) -> MissionResult:
    """Fly a mission in closed loop.

    Parameters
    ----------
    vehicle : Vehicle
        The design model: the controllers, trims and guidance are built on it.
    mission : Mission
    plant : Vehicle, optional
        The vehicle flown (default ``vehicle``): another reading, perturbed coefficients.
    controller : str, optional
        Fly every leg with this registered controller kind (default: each leg's own).
    max_duration : float
        Stop with :class:`DivergenceError` if the mission is not done by then [s].
    progress : callable(t, max_duration), optional
        Called every 200 samples (a progress bar).
    guard : Guard
        The domain the state must stay in (default: the model's).

    Returns
    -------
    MissionResult

    Raises
    ------
    InputError
        ``max_duration`` outside (0, :data:`MAX_MISSION_DURATION`].
    DivergenceError
        The state left the guard's domain, or the mission did not end within ``max_duration``
        (time, state, the machine's state and leg).
    """
    finite_real("max_duration", max_duration, lo=mission.dt, hi=MAX_MISSION_DURATION, unit="s")
    if controller is not None:
        mission = mission.with_controller(controller)
    t0_wall = time.perf_counter()
    plant = plant or vehicle
    h = mission.dt
    c = np.array(mission.current.parameters())
    flight = Flight(plant, h, current=c, noise=mission.noise, seed=mission.seed, guard=guard)
    c_surface = np.array(current_n(ca.DM(0.0), ca.DM(c))).ravel()[:2]
    x, u0 = _initial_state(vehicle, mission)
    nav = Navigator(position_ne=np.zeros(2), exact=mission.navigation == "exact")
    nav.fix(0.0, np.zeros(2), underwater=False)  # the launch position
    sup = MissionSupervisor(vehicle, mission, nav)
    meas = flight.measure(x)
    sup.start(0.0, x, meas, u0, mission.initial.mode)
    n_max = int(math.ceil(max_duration / h))
    log = _Log()
    for k in range(n_max + 1):
        t = k * h
        if progress is not None and k % 200 == 0:
            progress(t, max_duration)
        meas = flight.measure(x)
        u = sup.step(t, x, meas)
        check_controls(vehicle, u, where=f"mission {mission.name!r} command at t = {t:.2f} s ({sup.state}):")
        log.record(x, u, sup, nav)
        if sup.done:
            break
        # the flight model's heave for dead reckoning: the glide trim's attack angle
        w_over_u = math.tan(_trim_alpha(sup)) if sup.state in ("dive", "climb") else 0.0
        x_next = flight.step(x, u)
        if sup.pinned:
            x_next = _pinned(x_next, x, c_surface, h)
        else:
            v_w = Navigator.water_velocity_ne(meas.phi, meas.theta, meas.psi, meas.u, w_over_u)
            nav.propagate(h, v_w, x_next[[STATE_INDEX["x"], STATE_INDEX["y"]]])
        why = flight.violation(x_next)
        if why is not None:
            raise _left_domain(mission, sup, x_next, t + h, why)
        x = x_next
    else:
        raise _not_done(mission, sup, max_duration)
    res = _result(mission, sup, nav, h, log)
    metrics = mission_metrics(plant, mission, res, nav)
    metrics["wall_time_s"] = time.perf_counter() - t0_wall
    return dataclasses.replace(res, metrics=metrics)


def _trim_alpha(sup: MissionSupervisor) -> float:
    """The attack angle of the glide trim the supervisor flies (the flight model of dead
    reckoning) [rad]."""
    ctl = sup.controller
    tp = getattr(ctl, sup.state, None)  # the PID glide autopilot holds its dive and climb trims
    if tp is None and hasattr(ctl, "mpcs"):
        tp = ctl.mpcs[sup.state].model.trim
    return float(tp.outputs["alpha"]) if tp is not None else 0.0


def _true_current(mission: Mission, z: np.ndarray) -> np.ndarray:
    """The current [m/s] (N, 2) at each depth z [m] (N,)."""
    c = ca.DM(mission.current.parameters())
    out = np.empty((len(z), 2))
    for i, zi in enumerate(z):
        out[i] = np.array(current_n(ca.DM(float(zi)), c)).ravel()[:2]
    return out


def mission_metrics(vehicle: Vehicle, mission: Mission, res: MissionResult, nav: Navigator) -> dict[str, Any]:
    """The metrics of a mission (module docstring) from its histories."""
    t, h = res.t, mission.dt
    dE = energy_increments(vehicle, t, res.x)
    step = np.hypot(np.diff(res.north), np.diff(res.east))
    total = {k: float(v.sum()) for k, v in dE.items()}
    e_all = sum(total.values())
    dist = float(step.sum())
    m: dict[str, Any] = {"duration_s": float(t[-1]), "distance_over_ground_m": dist,
                         "energy_J": {**total, "total": e_all}}
    m["cost_of_transport_J_per_m"] = e_all / dist if dist > 0 else math.nan
    cap = vehicle.energy.battery_capacity * 3600.0
    m["range_on_battery_km"] = cap / m["cost_of_transport_J_per_m"] / 1000.0 if dist > 0 else math.nan
    by_leg = []
    legs = res.leg[:-1]
    for i, label in enumerate(res.leg_labels):
        k = legs == i
        if not k.any():
            continue
        e = {s: float(dE[s][k].sum()) for s in SUBSYSTEMS}
        d = float(step[k].sum())
        by_leg.append({"leg": i, "label": label, "duration_s": float(k.sum() * h), "distance_m": d,
                       "energy_J": {**e, "total": sum(e.values())},
                       "energy_per_km_J": sum(e.values()) / d * 1000.0 if d > 1.0 else math.nan})
    m["legs"] = by_leg
    modes = res.mode[:-1]
    m["by_mode"] = {}
    for j, name in enumerate(_MODES):
        k = modes == j
        if k.any():
            e = float(sum(v[k].sum() for v in dE.values()))
            d = float(step[k].sum())
            m["by_mode"][name] = {"duration_s": float(k.sum() * h), "distance_m": d, "energy_J": e,
                                  "energy_per_km_J": e / d * 1000.0 if d > 1.0 else math.nan}
    # transitions: duration, depth change, energy
    changes = []
    for c in res.mode_changes:
        if "t_end" not in c:
            continue
        k = (t[:-1] >= c["t_start"] - 1e-9) & (t[:-1] < c["t_end"] - 1e-9)
        changes.append({**c, "duration_s": c["t_end"] - c["t_start"],
                        "depth_change_m": c["depth_end"] - c["depth_start"],
                        "energy_J": float(sum(v[k].sum() for v in dE.values()))})
    m["mode_changes"] = changes
    # waypoints, judged on the true track: reached only if the leg that steered to it came
    # within its acceptance radius; the supervisor decided on its navigation estimate
    # (reached_by_navigation), whose error at that moment is given
    wps = []
    for w in res.waypoints:
        i = int(np.argmin(np.abs(t - w["t"])))
        # the leg's samples and the one it ended at (recorded under the next leg's index: the
        # supervisor leaves a leg in the sample it arrives)
        k = res.leg == w["leg"]
        k[i] = True
        d = np.hypot(res.north[k] - w["waypoint"][0], res.east[k] - w["waypoint"][1])
        nav_error = float(np.hypot(res["north_nav"][i] - res.north[i], res["east_nav"][i] - res.east[i]))
        closest = float(d.min())
        wps.append({**w, "closest_true_m": closest, "navigation_error_m": nav_error,
                    "reached": bool(closest <= w["acceptance_radius_m"])})
    m["waypoints"] = wps
    m["waypoints_missed"] = sum(not w["reached"] for w in wps)
    m["surface_guard"] = guard_metrics(mission.guidance.min_depth, STATES, res.state, res["z"], mission.dt)
    # the current estimate against the current flown through, per underwater interval
    c_true = _true_current(mission, res["z"])
    fixes = []
    for iv in nav.intervals:
        k = (t >= iv.t0) & (t < iv.t1) & (res.mode != _MODES.index("surface"))
        fixes.append({"t0": iv.t0, "t1": iv.t1, "estimate_ne": list(iv.current_ne),
                      "flown_ne": c_true[k].mean(axis=0).tolist() if k.any() else [math.nan, math.nan],
                      "dead_reckoning_error_m": iv.dead_reckoning_error})
    m["current_intervals"] = fixes
    m["current_estimate_ne"] = nav.current_ne.tolist()
    rate = np.array(vehicle.actuators.rate)
    jumps = np.abs(np.diff(res.u, axis=0)) / (rate * h)
    m["max_command_step_ratio"] = float(jumps.max()) if len(jumps) else 0.0
    m["max_limit_violation"] = limit_violation(vehicle, res.x[:, N_STATES:], h)
    m["yos"] = sum(1 for tr in res.transitions if tr["from"] == "climb" and tr["to"] == "dive")
    m["states_visited"] = sorted(res.states_visited(), key=STATES.index)
    m["controls"] = list(CONTROL_NAMES)
    return m
