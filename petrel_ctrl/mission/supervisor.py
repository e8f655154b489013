"""The mission supervisor: an explicit finite-state machine that sequences a mission's legs,
switches between glide and thrust with modelled transitions, and steers by LOS guidance.

States (:data:`STATES`) and what moves between them::

    to_glide  --actuators at the glide trim-->            dive | climb
    dive      --depth_bottom (the glide autopilot)-->     climb
    climb     --depth_top-->                              dive
    to_thrust --actuators at the cruise trim, speed up--> cruise
    dive | climb | cruise --leg done-->                   the next leg's state
    dive | climb --no progress (min_progress)-->          to_thrust (the leg is flown on thrust)
    any flying state --surface leg-->                     ascend
    ascend    --depth <= surface_depth-->                 surface
    surface   --hold over, actuators prepared-->          the next leg's state, or done

A transition glide -> thrust commands the cruise trim: the buoyancy engine to neutral, the
pitch battery and roll mass to their cruise positions, the propeller up to its trim speed;
the rudders are engaged (the cruise autopilot started) when every actuator is within 2 % of
its range of the target and the speed within 20 % of the leg's.  Thrust -> glide commands the
dive trim (propeller off, rudders centred, buoyancy to the glide's m0).  Every command the
supervisor gives moves by at most the actuator's rate limit over one sample from the last
(the actuator cannot follow faster), so a switch never makes a command jump: a controller
that engages on other trims, or the glide autopilot's m0 step at an inflection, becomes the
ramp the actuator makes anyway.  Controllers start bumpless from the last command (their
``start(meas, refs, u0)``: PID integrators from the current state and trim, the MPC's
estimator from the current measurement).

The surface guard (:mod:`.guard`): each excursion above ``[guidance] min_depth`` outside an
ascent and a surface hold is an event, and a glide hands over to thrust only once it dives.

The dive/climb inflection is decided by the glide autopilot (its band is the leg's) and
recorded here as a transition of the machine, where the yos are counted.

The surface: the model has no free surface, so the surface hold is kinematic: the body is
held at rest at z = 0, level, drifting with the surface current, while the buoyancy engine,
pitch battery and roll mass go to the next leg's starting trim (a glider pumps at the
surface before it dives); the fixes at surfacing and at departure feed the navigator.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..control.interface import Controller, Measurement, References
from ..params import Vehicle
from ..signals import CONTROL_NAMES, STATE_INDEX
from ..frames import heading_setpoint
from ..trim import TrimPoint, trim_cruise, trim_glide
from .guard import GuardWatch, excursion_event, handover_ready
from .design import GLIDE_TURN_FRACTION, glide_turn_rate, leg_controller, leg_request
from .guidance import ilos_rate, los_heading, rate_limited_heading
from .navigation import Navigator
from .spec import CruiseLeg, GlideLeg, Leg, Mission, SurfaceLeg

__all__ = ["STATES", "MissionSupervisor"]

STATES = ("to_glide", "dive", "climb", "to_thrust", "cruise", "ascend", "surface", "done")
#: how close to its target an actuator must be to end a transition, as a fraction of its range
_AT_TARGET = 0.02
#: the speed a thrust transition must reach, as a fraction of the leg's
_SPEED_UP = 0.8


@dataclass
class MissionSupervisor:
    """The state machine of a mission (see the module docstring), stepped once a sample.

    ``vehicle`` is the design model (controllers, trims, guidance speeds); the plant is the
    closed loop's.  ``step`` returns the six commands; ``pinned`` says the body is held at the
    surface this sample (the closed loop then holds it).
    """

    vehicle: Vehicle
    mission: Mission
    navigator: Navigator
    state: str = "dive"
    leg_index: int = 0
    controller: Controller | None = None
    transitions: list[dict[str, Any]] = field(default_factory=list)
    mode_changes: list[dict[str, Any]] = field(default_factory=list)
    waypoints: list[dict[str, Any]] = field(default_factory=list)
    events: list[dict[str, Any]] = field(default_factory=list)
    done: bool = False

    def __post_init__(self) -> None:
        self.h = self.mission.dt
        self.rate = np.array(self.vehicle.actuators.rate)
        lo, hi = np.array(self.vehicle.limits.lower), np.array(self.vehicle.limits.upper)
        self._tol = _AT_TARGET * (hi - lo)
        self._leg: Leg = self.mission.legs[0]
        self._active = "glide"      # the mode the vehicle flies in: glide | cruise | surface
        self._target_u: np.ndarray | None = None
        self._u_out: np.ndarray | None = None
        self._psi_ref = math.nan
        self._wp_from = np.zeros(2)
        self._leg_t0 = 0.0
        self._leg_p0 = np.zeros(2)
        self._yos = 0
        self._y_int = 0.0           # ILOS integral state [m]
        self._speed_leg: Leg | None = None  # the leg _speed_h [m/s] was solved for
        self._speed_h = math.nan
        self._progress: list[tuple[float, float]] = []
        self._hold_until = math.inf
        self._next_state = ""
        self.refs = References(depth=math.nan, heading=math.nan, speed=math.nan)
        self._handover_why: str | None = None
        self._above = False
        self._watch = GuardWatch(self.mission.guidance.min_depth)
        self.pinned = False
        self.cross_track = math.nan
        self.crab = 0.0

    # --- the machine's bookkeeping ------------------------------------------------------
    def _go(self, t: float, new: str, reason: str, z: float) -> None:
        self.transitions.append({"t": t, "from": self.state, "to": new, "leg": self.leg_index,
                                 "reason": reason, "depth": z})
        self.state = new

    def start(self, t: float, x: np.ndarray, meas: Measurement, u0: np.ndarray, initial_mode: str) -> None:
        """Engage at the mission's start, trimmed in ``initial_mode`` with commands ``u0``."""
        self._u_out = np.asarray(u0, dtype=float).copy()
        self._active = initial_mode
        self._psi_ref = meas.psi
        self.state = "dive" if initial_mode == "glide" else "cruise"
        self._begin_leg(t, x, meas, 0, self.mission.legs[0], reason="mission start")

    # --- legs ---------------------------------------------------------------------------
    def _begin_leg(self, t: float, x: np.ndarray, meas: Measurement, i: int, leg: Leg, reason: str) -> None:
        self.leg_index, self._leg = i, leg
        self._handover_why = None
        self._leg_t0, self._leg_p0 = t, self.navigator.position_ne.copy()
        self._yos, self._progress, self._y_int, self._to_go = 0, [], 0.0, math.inf
        if isinstance(leg, (GlideLeg, CruiseLeg)) and leg.waypoint is not None:
            prev = self.mission.legs[i - 1] if 0 < i <= len(self.mission.legs) else None
            wp_prev = getattr(prev, "waypoint", None) if prev is not None and prev is not leg else None
            self._wp_from = np.array(wp_prev) if wp_prev is not None else self.navigator.position_ne.copy()
        z = float(x[STATE_INDEX["z"]])
        if isinstance(leg, SurfaceLeg):
            self._begin_ascent(t, meas, z, reason)
        elif isinstance(leg, GlideLeg):
            if self._active == "glide":
                self._engage(t, meas, reason)
            else:
                self._begin_transition(t, meas, "to_glide", z, reason)
        else:
            if self._active == "cruise":
                self._engage(t, meas, reason)
            else:
                self._begin_transition(t, meas, "to_thrust", z, reason)

    def _leg_trim(self, leg: GlideLeg | CruiseLeg, z: float) -> TrimPoint:
        if isinstance(leg, CruiseLeg):
            return trim_cruise(self.vehicle, leg.speed, depth=leg.depth)
        climb = z >= leg.depth_bottom
        sign = 1.0 if climb else -1.0
        return trim_glide(self.vehicle, sign * math.radians(leg.path_angle_deg), m0=leg.m0, depth=leg.depth_top)

    def _begin_transition(self, t: float, meas: Measurement, kind: str, z: float, reason: str) -> None:
        leg = self._leg
        assert isinstance(leg, (GlideLeg, CruiseLeg))
        self._target_u = self._leg_trim(leg, z).u.copy()
        self.controller = None
        self.mode_changes.append({"kind": "glide -> thrust" if kind == "to_thrust" else
                                  ("thrust -> glide" if self._active == "cruise" else "surface -> glide"),
                                  "leg": self.leg_index, "t_start": t, "depth_start": z})
        self._go(t, kind, reason, z)

    def _engage(self, t: float, meas: Measurement, reason: str) -> None:
        """Start the leg's controller, bumpless from the last command."""
        leg = self._leg
        assert isinstance(leg, (GlideLeg, CruiseLeg)) and self._u_out is not None
        self.controller = leg_controller(self.vehicle, leg_request(self.mission, leg, self.h), leg.controller)
        self._active = "cruise" if isinstance(leg, CruiseLeg) else "glide"
        self._psi_ref = meas.psi
        refs = self._references(meas)
        self.controller.start(meas, refs, self._u_out.copy())
        new = "cruise" if isinstance(leg, CruiseLeg) else getattr(self.controller, "phase", "dive")
        if self.state in ("to_glide", "to_thrust") and self.mode_changes:
            self.mode_changes[-1].update(t_end=t, depth_end=meas.z)
        self._go(t, new, reason, meas.z)

    def _begin_ascent(self, t: float, meas: Measurement, z: float, reason: str) -> None:
        leg = self._leg
        assert isinstance(leg, SurfaceLeg)
        g = self.mission.guidance
        if z <= g.surface_depth:
            self._surface(t, meas, reason)
            return
        if self._active == "glide":
            prev = next((lg for lg in reversed(self.mission.legs[: self.leg_index]) if isinstance(lg, GlideLeg)),
                        GlideLeg(yos=1, heading_deg=0.0))
            # a climb to the surface: the band's bottom just below the surface, so the
            # autopilot starts (and stays) in its climb
            req = leg_request(self.mission, prev, self.h, band=(g.surface_depth, g.surface_depth + 0.5))
            self.controller = leg_controller(self.vehicle, req, leg.controller)
        elif self.controller is None:
            raise RuntimeError("ascent from a transition: no controller")  # not reachable: legs start flying
        self._ascent_kind = self._active
        assert self._u_out is not None
        self.controller.start(meas, self._ascent_refs(meas), self._u_out.copy())
        self.mode_changes.append({"kind": f"ascent ({self._active})", "leg": self.leg_index, "t_start": t,
                                  "depth_start": z})
        self._go(t, "ascend", reason, z)

    def _ascent_refs(self, meas: Measurement) -> References:
        return References(depth=0.0, heading=self._psi_ref, speed=getattr(self.refs, "speed", math.nan)
                          if self._active == "cruise" else math.nan)

    def _surface(self, t: float, meas: Measurement, reason: str) -> None:
        leg = self._leg
        assert isinstance(leg, SurfaceLeg)
        if self.state == "ascend" and self.mode_changes:
            self.mode_changes[-1].update(t_end=t, depth_end=meas.z)
        self._fix_pending = "surfacing"
        self._hold_until = t + leg.hold
        nxt = self.mission.legs[self.leg_index + 1] if self.leg_index + 1 < len(self.mission.legs) else None
        # prepare the buoyancy engine and the masses for what comes next; the propeller
        # and the rudders stay still at the surface
        u = np.zeros(len(CONTROL_NAMES))
        if isinstance(nxt, (GlideLeg, CruiseLeg)):
            tp = self._leg_trim(nxt, 0.0)
            for n in ("m0", "lp", "gamma_r"):
                u[CONTROL_NAMES.index(n)] = tp.u_named[n]
        else:
            assert self._u_out is not None
            u[CONTROL_NAMES.index("m0")] = self._u_out[CONTROL_NAMES.index("m0")]
        self._target_u = u
        self.controller = None
        self._active = "surface"
        self.mode_changes.append({"kind": "surface hold", "leg": self.leg_index, "t_start": t, "depth_start": meas.z})
        self._go(t, "surface", reason, meas.z)

    # --- guidance -------------------------------------------------------------------------
    def _horizontal_speed(self, leg: GlideLeg | CruiseLeg) -> float:
        """The leg's horizontal speed through the water [m/s] (its dive trim's in glide),
        solved once per leg: guidance asks for it every sample."""
        if self._speed_leg is not leg:
            if isinstance(leg, CruiseLeg):
                self._speed_h = leg.speed
            else:
                tp = self._leg_trim(leg, 0.0)
                self._speed_h = float(tp.outputs["speed"]) * math.cos(float(tp.outputs["path_angle"]))
            self._speed_leg = leg
        return self._speed_h

    def _references(self, meas: Measurement) -> References:
        leg = self._leg
        assert isinstance(leg, (GlideLeg, CruiseLeg))
        g = self.mission.guidance
        if leg.waypoint is None:
            target = math.radians(leg.heading_deg or 0.0)
            self.cross_track, self.crab = math.nan, 0.0
        else:
            cur = self.navigator.current_ne if g.current_compensation else None
            speed = self._horizontal_speed(leg)
            cmd = los_heading(self.navigator.position_ne, self._wp_from, np.array(leg.waypoint), g.lookahead, cur,
                              speed, g.integral_gain * self._y_int)
            target, self.cross_track, self.crab = cmd.heading, cmd.cross_track, cmd.crab
            self._to_go = cmd.along_track_to_go
            # conditional integration: only near the path, so a turn onto a new leg (the
            # cross-track error large while the heading comes round) does not wind it up
            if abs(cmd.cross_track) < 0.5 * g.lookahead:
                self._y_int += self.h * ilos_rate(cmd.cross_track, self._y_int, g.lookahead, g.integral_gain,
                                                  speed)
        if isinstance(leg, GlideLeg):
            if not math.isfinite(self._psi_ref):
                self._psi_ref = meas.psi
            rate = math.radians(g.glide_heading_rate_degps)
            turn = glide_turn_rate(self.vehicle, leg.path_angle_deg, leg.m0)
            if math.isfinite(turn):
                rate = min(rate, GLIDE_TURN_FRACTION * turn)
            self._psi_ref = rate_limited_heading(self._psi_ref, target, rate, self.h)
            return References(depth=math.nan, heading=self._psi_ref, speed=math.nan)
        # the equivalent nearest the heading (the autopilot turns the short way to it anyway),
        # so the recorded reference is continuous with the unwrapped heading
        self._psi_ref = target = heading_setpoint(meas.psi, target)
        return References(depth=leg.depth, heading=target, speed=leg.speed)

    # --- the sample ------------------------------------------------------------------------
    def _leg_over(self, t: float, meas: Measurement) -> str | None:
        leg = self._leg
        assert isinstance(leg, (GlideLeg, CruiseLeg))
        pos = self.navigator.position_ne
        if leg.waypoint is not None:
            d = float(np.hypot(*(np.array(leg.waypoint) - pos)))
            if d <= leg.acceptance_radius:
                self.waypoints.append({"leg": self.leg_index, "label": leg.label, "t": t, "waypoint": leg.waypoint,
                                       "acceptance_radius_m": leg.acceptance_radius, "navigated_distance_m": d,
                                       "reached_by_navigation": True})
                return f"waypoint {leg.waypoint} reached ({d:.0f} m, by the navigation estimate)"
            if getattr(self, "_to_go", math.inf) < -leg.acceptance_radius:
                # past the waypoint's abeam line by more than the radius and never inside it:
                # missed; the mission goes on rather than circling
                self.waypoints.append({"leg": self.leg_index, "label": leg.label, "t": t, "waypoint": leg.waypoint,
                                       "acceptance_radius_m": leg.acceptance_radius, "navigated_distance_m": d,
                                       "reached_by_navigation": False})
                self.events.append({"t": t, "event": f"leg {leg.label!r}: waypoint {leg.waypoint} missed by "
                                                     f"{d:.0f} m (navigation estimate); going on"})
                return f"waypoint {leg.waypoint} missed ({d:.0f} m abeam)"
        if leg.distance is not None and float(np.hypot(*(pos - self._leg_p0))) >= leg.distance:
            return f"distance {leg.distance:g} m made good"
        if isinstance(leg, CruiseLeg) and leg.duration is not None and t - self._leg_t0 >= leg.duration:
            return f"duration {leg.duration:g} s flown"
        if isinstance(leg, GlideLeg) and leg.yos is not None and self._yos >= leg.yos:
            return f"{leg.yos} yo(s) completed"
        return None

    def _no_progress(self, t: float) -> bool:
        """A glide leg that makes less than its min_progress toward its waypoint over its
        progress window (navigation estimate)."""
        leg = self._leg
        if not isinstance(leg, GlideLeg) or leg.min_progress is None or leg.waypoint is None:
            return False
        d = float(np.hypot(*(np.array(leg.waypoint) - self.navigator.position_ne)))
        self._progress.append((t, d))
        t0, d0 = self._progress[0]
        while len(self._progress) > 1 and self._progress[1][0] <= t - leg.progress_window:
            self._progress.pop(0)
            t0, d0 = self._progress[0]
        return t - t0 >= leg.progress_window - 1e-9 and (d0 - d) / (t - t0) < leg.min_progress

    def _next_leg(self, t: float, x: np.ndarray, meas: Measurement, reason: str) -> None:
        i = self.leg_index + 1
        if i >= len(self.mission.legs):
            self._go(t, "done", reason, meas.z)
            self.done = True
            return
        self._begin_leg(t, x, meas, i, self.mission.legs[i], reason)

    def _at_target(self, meas: Measurement) -> bool:
        assert self._target_u is not None
        return bool(np.all(np.abs(meas.act - self._target_u) <= self._tol))

    def step(self, t: float, x: np.ndarray, meas: Measurement) -> np.ndarray:
        """The commands (6,) for the sample at ``t`` [s]: ``x`` is the true state (for the
        surface's fixes and hold; the controllers see only ``meas``)."""
        assert self._u_out is not None
        self.pinned = False
        s = self.state
        self._guard(t, float(x[STATE_INDEX["z"]]))
        if s in ("to_glide", "to_thrust"):
            leg = self._leg
            ready = self._at_target(meas)
            if s == "to_thrust":
                assert isinstance(leg, CruiseLeg)
                ready = ready and meas.u >= _SPEED_UP * leg.speed
            timed_out = t - self.mode_changes[-1]["t_start"] >= self.mission.guidance.transition_timeout
            if ready or timed_out:
                self.mode_changes[-1]["timed_out"] = bool(timed_out and not ready)
                if timed_out and not ready:
                    self.events.append({"t": t, "event": f"{s} timed out: engaging the controller anyway"})
                self._engage(t, meas, "transition complete" if ready else "transition timed out")
                return self.step(t, x, meas)
            return self._slew(self._target_u)
        if s == "surface":
            self.pinned = True
            if getattr(self, "_fix_pending", "") == "surfacing":
                self.navigator.fix(t, x[[STATE_INDEX["x"], STATE_INDEX["y"]]], underwater=True)
                self._fix_pending = ""
            if t >= self._hold_until and self._at_target(meas):
                self.mode_changes[-1].update(t_end=t, depth_end=meas.z)
                self.navigator.fix(t, x[[STATE_INDEX["x"], STATE_INDEX["y"]]], underwater=False)
                self.pinned = False
                self._next_leg(t, x, meas, "surface hold over, ready to leave")
                if self.done:
                    return self._u_out.copy()
                return self.step(t, x, meas)
            return self._slew(self._target_u)
        if s == "ascend":
            if meas.z <= self.mission.guidance.surface_depth:
                self._surface(t, meas, "surfaced")
                return self.step(t, x, meas)
            assert self.controller is not None
            return self._slew(self.controller.step(t, meas, self._ascent_refs(meas)))
        if s == "done":
            return self._u_out.copy()
        # flying a leg: dive, climb or cruise (a leg over whose handover waits flies on)
        why = self._handover_why or self._leg_over(t, meas)
        nxt = self.mission.legs[self.leg_index + 1] if self.leg_index + 1 < len(self.mission.legs) else None
        if why is not None and handover_ready(self._leg, nxt, meas.theta, meas.z, self.mission.guidance.min_depth):
            self._next_leg(t, x, meas, why)
            return self.step(t, x, meas) if not self.done else self._u_out.copy()
        self._handover_why = why
        if self._no_progress(t):
            leg = self._leg
            assert isinstance(leg, GlideLeg)
            depth = float(min(max(meas.z, leg.depth_top), leg.depth_bottom))
            fallback = CruiseLeg(depth=depth, speed=leg.fallback_speed, waypoint=leg.waypoint,
                                 acceptance_radius=leg.acceptance_radius, controller=leg.controller,
                                 label=f"{leg.label} (on thrust)")
            self.events.append({"t": t, "event": f"leg {leg.label!r}: less than {leg.min_progress:g} m/s toward "
                                                 f"the waypoint over {leg.progress_window:g} s; flying it on thrust "
                                                 f"at {leg.fallback_speed:g} m/s"})
            wp_from = self._wp_from.copy()
            self._begin_leg(t, x, meas, self.leg_index, fallback, "no progress gliding: thrust")
            self._wp_from = wp_from
            return self.step(t, x, meas)
        assert self.controller is not None
        refs = self._references(meas)
        self.refs = refs
        u = self.controller.step(t, meas, refs)
        phase = getattr(self.controller, "phase", s) if s != "cruise" else "cruise"
        if phase != s:
            if s == "climb" and phase == "dive":
                self._yos += 1
            self._go(t, phase, "inflection", meas.z)
        return self._slew(u)

    def _guard(self, t: float, z: float) -> None:
        """An event when the true depth ``z`` [m] goes above the surface guard (:mod:`.guard`)."""
        above = bool(self._watch.above(self.state, z))
        if above and not self._above:
            self.events.append({"t": t, "event": excursion_event(self.state, z, self._watch.min_depth,
                                                                 self.leg_index)})
        self._above = above

    def _slew(self, u: np.ndarray) -> np.ndarray:
        """The command moved from the last by at most one sample of the actuator rate limit."""
        assert self._u_out is not None
        step = np.clip(np.asarray(u, dtype=float) - self._u_out, -self.rate * self.h, self.rate * self.h)
        self._u_out = self._u_out + step
        return self._u_out.copy()

    @property
    def flying_mode(self) -> str:
        """'glide', 'cruise' or 'surface': what the vehicle is doing (a transition counts as
        the mode it goes to)."""
        if self.state in ("to_glide", "dive", "climb"):
            return "glide"
        if self.state in ("to_thrust", "cruise"):
            return "cruise"
        if self.state == "ascend":
            return getattr(self, "_ascent_kind", "glide")
        return "surface"

