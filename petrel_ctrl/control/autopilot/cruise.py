"""The cruise autopilot (propeller and rudders): depth -> pitch -> delta_h cascade, heading
-> delta_v, speed -> n; its design, gain schedule across speed, and controller."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ...analysis import siso
from ...errors import InputError
from ...frames import heading_setpoint
from ...linearization import linearize
from ...params import Vehicle
from ...signals import CONTROL_INDEX as _U
from ...signals import CONTROL_NAMES
from ...trim import TrimPoint, trim_cruise
from ..interface import Measurement, References
from ..pid import PID, PIDGains, PIDLimits
from ..tuning import LoopTarget, TunedLoop, close_loop_on, tune_pid
from .settings import AutopilotGains, AutopilotSettings, _limits
from .topology import PIDLoop, inner_loop, loop_named

__all__ = [
    "CruiseTargets", "CruiseDesign", "design_cruise", "GainSchedule", "schedule_cruise",
    "CruiseAutopilot"
]


@dataclass(frozen=True, kw_only=True)
class CruiseTargets:
    """Loop targets of the cruise autopilot (crossover caps in rad/s)."""

    pitch: LoopTarget = LoopTarget(max_crossover=0.6, derivative_filter=5.0)
    depth: LoopTarget = LoopTarget(structure="PI")
    heading: LoopTarget = LoopTarget(max_crossover=0.4, derivative_filter=5.0)
    speed: LoopTarget = LoopTarget(structure="PI", max_crossover=0.5)
    separation: float = 4.0      # outer crossover <= inner / separation
    theta_max_deg: float = 20.0  # pitch command limit of the depth loop
    anti_windup: str = "back_calculation"


@dataclass(frozen=True)
class CruiseDesign:
    """Tuned cruise loops at one trim (``loops``: pitch, depth, heading, speed)."""

    trim: TrimPoint
    h: float
    loops: dict[str, TunedLoop]
    targets: CruiseTargets

    @property
    def speed(self) -> float:
        return float(self.trim.outputs["speed"])

    def autopilot_gains(self) -> AutopilotGains:
        t = self.targets
        return AutopilotGains("cruise", self.h, {"cruise": {"speed": self.speed}},
                              {k: l.gains for k, l in self.loops.items()},
                              AutopilotSettings(theta_max_deg=t.theta_max_deg, anti_windup=t.anti_windup))


def design_cruise(vehicle: Vehicle, speed: float, h: float,
                  targets: CruiseTargets = CruiseTargets()) -> CruiseDesign:
    """Tune the cruise loops at the level cruise trim of ``speed`` [m/s], sample time h [s]."""
    tp = trim_cruise(vehicle, speed)
    sys = linearize(tp, drop=("x", "y"), actuators=True)
    P, D, H, S = (loop_named("cruise", n) for n in ("pitch", "depth", "heading", "speed"))

    def tune(lp: PIDLoop, plant, **kw) -> TunedLoop:
        return tune_pid(siso(plant, lp.command, lp.sensor), getattr(targets, lp.name), h=h,
                        name=f"{lp.name} ({lp.command} <- {lp.sensor})", **kw)

    pitch = tune(P, sys)
    # the depth loop is tuned on the pitch loop closed: its command is the pitch set-point
    outer = close_loop_on(sys, P.command, P.sensor, pitch.controller, P.reference)
    depth = tune(D, outer, max_crossover=pitch.crossover / targets.separation)
    return CruiseDesign(tp, h, {"pitch": pitch, "depth": depth, "heading": tune(H, sys), "speed": tune(S, sys)},
                        targets)


@dataclass(frozen=True)
class GainSchedule:
    """Cruise designs at several speeds; gains interpolated on the measured speed."""

    speeds: np.ndarray
    designs: tuple[CruiseDesign, ...]

    def gains_at(self, loop: str, speed: float) -> PIDGains:
        """Linear interpolation of kp, ki, kd, t_f and t_y in speed; end values outside the
        range (b is the first design's)."""
        v = float(np.clip(speed, self.speeds[0], self.speeds[-1]))
        g = [d.loops[loop].gains for d in self.designs]
        # t_y too: a design's measurement low-pass is part of its loop (it was dropped here,
        # harmless while the cruise loops had none)
        interp = {k: float(np.interp(v, self.speeds, [getattr(x, k) for x in g]))
                  for k in ("kp", "ki", "kd", "t_f", "t_y")}
        return PIDGains(**interp, b=g[0].b)

    def feedforward_at(self, speed: float) -> dict[str, float]:
        """Trim controls interpolated in speed."""
        v = float(np.clip(speed, self.speeds[0], self.speeds[-1]))
        return {n: float(np.interp(v, self.speeds, [d.trim.u[i] for d in self.designs]))
                for i, n in enumerate(CONTROL_NAMES)}


def schedule_cruise(vehicle: Vehicle, speeds: np.ndarray, h: float,
                    targets: CruiseTargets = CruiseTargets()) -> GainSchedule:
    """Cruise designs across speeds [m/s] (increasing) for gain scheduling."""
    speeds = np.asarray(speeds, dtype=float)
    if speeds.ndim != 1 or len(speeds) < 2 or np.any(np.diff(speeds) <= 0):
        raise InputError(f"speeds = {speeds!r}: expected at least two increasing values")
    return GainSchedule(speeds, tuple(design_cruise(vehicle, float(v), h, targets) for v in speeds))


@dataclass
class CruiseAutopilot:
    """Cascaded PID cruise autopilot (see the module docstring).

    Built from :class:`AutopilotGains` (a design's, or a gains file's) and the trim they
    belong to; ``schedule`` re-interpolates the gains on the measured speed each sample.
    """

    gains: AutopilotGains
    trim: TrimPoint
    schedule: GainSchedule | None = None
    name: str = "pid"
    mode: str = field(default="cruise", init=False)
    pids: dict[str, PID] = field(init=False)
    saturated_steps: dict[str, int] = field(init=False)

    @classmethod
    def from_design(cls, design: CruiseDesign, schedule: GainSchedule | None = None) -> CruiseAutopilot:
        return cls(design.autopilot_gains(), design.trim, schedule)

    def __post_init__(self) -> None:
        g, v, h = self.gains, self.trim.vehicle, self.gains.h
        aw = g.settings.anti_windup
        u = self.trim.u_named
        th = math.radians(g.settings.theta_max_deg)
        self.pids = {}
        for name in g.gains:  # the gains' order (pitch, depth, heading, speed)
            lp = loop_named("cruise", name)
            if lp.drives_actuator:  # Table 3's limits; forward thrust only
                lim, u_trim = _limits(v, lp.command, aw, **({"lo": 0.0} if lp.command == "n" else {})), u[lp.command]
            else:  # the depth loop's pitch command: the settings' pitch limit, about the trim pitch
                inner = inner_loop("cruise", lp)
                lim, u_trim = PIDLimits(u_min=-th, u_max=th, anti_windup=aw), self.trim.x_named[inner.sensor]
            self.pids[name] = PID(g.gains[name], lim, h, u_trim)
        self.saturated_steps = {k: 0 for k in self.pids}

    def start(self, meas: Measurement, refs: References, u0: np.ndarray) -> None:
        """Bumpless engagement: each command starts from the actuator's current command.

        The depth and pitch loops start with their outputs equal to the current ones (the
        integral takes up the difference).  The heading and speed loops start with an empty
        integral and leave their current command at the rate limit: a heading reference
        that differs at engagement is a step to fly, and absorbing it into the integral (as
        the first output = current command would) left the glide heading loop, with its
        2-hour integral time, ignoring a 45 deg heading change for the whole first dive.
        """
        p = self.pids
        p["depth"].reset(float(meas.theta), refs.depth, meas.z)
        p["pitch"].reset(float(u0[_U["delta_h"]]), meas.theta, meas.theta)
        p["heading"].reset(y=meas.psi, u_prev=float(u0[_U["delta_v"]]))
        p["speed"].reset(y=meas.u, u_prev=float(u0[_U["n"]]))

    def step(self, t: float, meas: Measurement, refs: References) -> np.ndarray:
        """Commands (6,) from measurements and references (SI, radians)."""
        p = self.pids
        if self.schedule is not None:
            for k in p:
                p[k].gains = self.schedule.gains_at(k, meas.u)
            ff = self.schedule.feedforward_at(meas.u)
            p["pitch"].u_ff, p["heading"].u_ff = ff["delta_h"], ff["delta_v"]
            # The thrust feedforward is the trim thrust of the commanded speed: taken at the
            # measured speed it rose with the speed it drives (positive feedback), and a
            # 1.2 -> 2.0 m/s step overshot by 17 % (0.6 % unscheduled).
            p["speed"].u_ff = self.schedule.feedforward_at(refs.speed)["n"]
        theta_cmd = p["depth"].step(refs.depth, meas.z)
        # derivative terms from the rate gyros: theta_dot ~ q, psi_dot ~ r at small roll
        delta_h = p["pitch"].step(theta_cmd, meas.theta, meas.q)
        delta_v = p["heading"].step(heading_setpoint(meas.psi, refs.heading), meas.psi,
                                    meas.r)
        n = p["speed"].step(refs.speed, meas.u)
        for k, pid in p.items():
            self.saturated_steps[k] += int(pid.saturated)
        u = self.trim.u.copy()
        u[_U["n"]], u[_U["delta_h"]], u[_U["delta_v"]] = n, delta_h, delta_v
        return u

    @property
    def events(self) -> dict[str, object]:
        return {"saturated_s": {k: n * self.gains.h for k, n in self.saturated_steps.items()}}
