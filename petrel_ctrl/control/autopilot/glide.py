"""The glide autopilot (buoyancy and internal masses): pitch -> l_p, heading -> gamma_r, and
the sawtooth supervisor switching m0 between dive and climb at the yo band's edges."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from ...analysis import siso
from ...errors import TuningError
from ...frames import heading_setpoint
from ...linearization import linearize
from ...params import Vehicle
from ...signals import CONTROL_INDEX as _U
from ...signals import CONTROL_NAMES
from ...trim import TrimPoint, trim_glide
from ..interface import Measurement, References, sawtooth_phase, sawtooth_start
from ..pid import PID
from ..tuning import LoopTarget, TunedLoop, tune_pid
from .settings import AutopilotGains, AutopilotSettings, _limits
from .topology import LOOPS, gains_key, loop_named

__all__ = ["GlideTargets", "GlideDesign", "design_glide", "GlideAutopilot"]


@dataclass(frozen=True, kw_only=True)
class GlideTargets:
    """Loop targets of the glide autopilot."""

    # The pitch pendulum (zeta ~ 0.09 open loop) must be damped, not just left stable: an
    # integral-only loop with 85 deg of phase margin rang at zeta = 0.05 after every inflection.
    pitch: LoopTarget = LoopTarget(max_crossover=0.15, derivative_filter=10.0, min_damping=0.3)
    # gamma_r -> yaw rate has a right-half-plane zero near 0.04-0.12 1/s: stay below it.
    # RMS noise gain <= 2 rad of roll-mass angle per rad of heading (0.4 deg of command noise
    # for the 0.2 deg of heading noise): the PID with its derivative had 36 and moved the roll
    # mass 115 rad in the 2400 s sawtooth.
    # Gain margin 16 dB, not 6: the readings disagree on the turn, B's gamma_r -> psi gain is
    # 3.3x R1's (10.4 dB) at every frequency of the loop, so an R1 design with the default
    # margin (7.8 dB achieved) is unstable on B (a +-12 deg heading limit cycle, found by the
    # robustness campaign).  16 dB keeps 6 dB on the worse reading; the turn itself is
    # limited by the roll mass, so R1's heading RMS error is unchanged (12.9 deg).
    heading: LoopTarget = LoopTarget(max_crossover=0.02, derivative_filter=5.0, max_noise_gain=2.0,
                                     gain_margin_db=16.0)
    anti_windup: str = "back_calculation"
    gamma_r_max_deg: float = AutopilotSettings.gamma_r_max_deg  # the one default, the settings'


@dataclass(frozen=True)
class GlideDesign:
    """Tuned glide loops at the dive and climb trims of one glide angle."""

    dive: TrimPoint
    climb: TrimPoint
    h: float
    loops: dict[str, TunedLoop]  # 'pitch dive', 'pitch climb', 'heading dive', 'heading climb'
    targets: GlideTargets
    path_angle_deg: float = 30.0
    m0: float = 0.5

    def autopilot_gains(self) -> AutopilotGains:
        pa, m0 = math.radians(self.path_angle_deg), self.m0
        return AutopilotGains("glide", self.h, {"dive": {"path_angle": -pa, "m0": m0},
                                                "climb": {"path_angle": pa, "m0": m0}},
                              {k: l.gains for k, l in self.loops.items()},
                              AutopilotSettings(gamma_r_max_deg=self.targets.gamma_r_max_deg,
                                                anti_windup=self.targets.anti_windup))


def design_glide(vehicle: Vehicle, path_angle_deg: float, m0: float, h: float,
                 targets: GlideTargets = GlideTargets()) -> GlideDesign:
    """Tune pitch and heading loops at the dive and climb trims (|path angle| [deg], |m0| [kg])."""
    dive = trim_glide(vehicle, -math.radians(path_angle_deg), m0=m0)
    climb = trim_glide(vehicle, math.radians(path_angle_deg), m0=m0)
    loops = {}
    for name, tp in (("dive", dive), ("climb", climb)):
        sys = linearize(tp, drop=("x", "y"), actuators=True)
        P, H = loop_named("glide", "pitch"), loop_named("glide", "heading")
        loops[gains_key(P, name)] = _tune_with_floor(siso(sys, P.command, P.sensor), targets.pitch, h,
                                                     f"pitch, {name} ({P.command} <- {P.sensor})")
        loops[gains_key(H, name)] = tune_pid(siso(sys, H.command, H.sensor), targets.heading, h=h,
                                             name=f"heading, {name} ({H.command} <- {H.sensor})")
    return GlideDesign(dive, climb, h, loops, targets, path_angle_deg, m0)


def _tune_with_floor(G, target: LoopTarget, h: float, name: str) -> TunedLoop:
    """:func:`tune_pid`, relaxing the target one step at a time when no design meets it:
    first the phase margin (by 5 deg, to 45), then the damping floor (by 0.05, to 0.1), and
    saying so in the explanation.  On reading B the glide pitch pendulum (zeta 0.08 open
    loop) is damped to 0.33 only with a 56 deg phase margin by the slow pitch battery."""
    pms = [target.phase_margin_deg - 5.0 * k for k in range(4)]
    floors = [round(target.min_damping - 0.05 * k, 2) for k in range(5) if target.min_damping - 0.05 * k >= 0.1 - 1e-9]
    last: TuningError | None = None
    for floor in floors:
        for pm in pms:
            try:
                loop = tune_pid(G, dataclasses.replace(target, min_damping=floor, phase_margin_deg=pm), h=h, name=name)
            except TuningError as exc:
                last = exc
                continue
            if (floor, pm) != (target.min_damping, target.phase_margin_deg):
                loop = dataclasses.replace(loop, explanation=(
                    f"{loop.explanation}; target relaxed to PM >= {pm:g} deg and damping >= {floor:g} "
                    f"(asked: {target.phase_margin_deg:g} deg, {target.min_damping:g}): no design of this "
                    "structure met it on this plant"))
            return loop
    assert last is not None
    raise last


@dataclass
class GlideAutopilot:
    """Sawtooth supervisor with pitch and heading PIDs (see the module docstring)."""

    gains: AutopilotGains
    dive: TrimPoint
    climb: TrimPoint
    depth_top: float
    depth_bottom: float
    name: str = "pid"
    mode: str = field(default="glide", init=False)
    phase: str = "dive"
    switches: list[dict[str, float]] = field(default_factory=list)
    pids: dict[str, PID] = field(init=False)
    saturated_steps: dict[str, int] = field(init=False)

    @classmethod
    def from_design(cls, design: GlideDesign, depth_top: float, depth_bottom: float) -> GlideAutopilot:
        return cls(design.autopilot_gains(), design.dive, design.climb, depth_top, depth_bottom)

    def __post_init__(self) -> None:
        gs, v, h = self.gains, self.dive.vehicle, self.gains.h
        aw = gs.settings.anti_windup
        g = math.radians(gs.settings.gamma_r_max_deg)
        self.pids = {}
        for ph, tp in (("dive", self.dive), ("climb", self.climb)):
            for lp in LOOPS["glide"]:
                # the roll mass within the settings' angle, inside Table 3
                bounds = (-g, g) if lp.command == "gamma_r" else ()
                self.pids[gains_key(lp, ph)] = PID(gs.gains[gains_key(lp, ph)], _limits(v, lp.command, aw, *bounds),
                                                   h, tp.u_named[lp.command])
        self.saturated_steps = {k: 0 for k in self.pids}

    def _trim(self) -> TrimPoint:
        return self.dive if self.phase == "dive" else self.climb

    def start(self, meas: Measurement, refs: References, u0: np.ndarray) -> None:
        self.phase = sawtooth_start(meas.z, self.depth_bottom)
        tp = self._trim()
        self.pids[f"pitch {self.phase}"].reset(float(u0[_U["lp"]]), tp.x_named["theta"], meas.theta)
        # a heading reference that differs at engagement is flown, not absorbed (see
        # CruiseAutopilot.start): empty integral, the command leaves u0 at the rate limit
        self.pids[f"heading {self.phase}"].reset(y=meas.psi, u_prev=float(u0[_U["gamma_r"]]))

    def step(self, t: float, meas: Measurement, refs: References) -> np.ndarray:
        z = meas.z
        new = sawtooth_phase(self.phase, z, self.depth_top, self.depth_bottom)
        if new != self.phase:
            last_lp = self.pids[f"pitch {self.phase}"].u_prev
            last_g = self.pids[f"heading {self.phase}"].u_prev
            self.phase = new
            # new trim feed-forward, approached at the actuators' rate limits
            self.pids[f"pitch {new}"].reset(y=meas.theta, u_prev=last_lp)
            self.pids[f"heading {new}"].reset(y=meas.psi, u_prev=last_g)
            self.switches.append({"t": t, "depth": z, "to": new})
        tp = self._trim()
        lp = self.pids[f"pitch {self.phase}"].step(tp.x_named["theta"], meas.theta, meas.q)
        gr = self.pids[f"heading {self.phase}"].step(heading_setpoint(meas.psi, refs.heading),
                                                     meas.psi, meas.r)
        for k in (f"pitch {self.phase}", f"heading {self.phase}"):
            self.saturated_steps[k] += int(self.pids[k].saturated)
        u = np.zeros(len(CONTROL_NAMES))
        u[_U["m0"]], u[_U["lp"]], u[_U["gamma_r"]] = tp.u_named["m0"], lp, gr
        return u

    @property
    def events(self) -> dict[str, object]:
        return {"saturated_s": {k: n * self.gains.h for k, n in self.saturated_steps.items()},
                "switches": list(self.switches)}
