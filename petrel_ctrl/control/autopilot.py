"""PID autopilots for PETREL, designed from the linear models.

**Cruise** (propeller and rudders): depth -> pitch command -> delta_h (cascade), heading ->
delta_v, speed -> n.  **Glide** (buoyancy and internal masses): pitch -> l_p, heading ->
gamma_r (bank to turn), and a sawtooth supervisor that commands m0 = +|m0| (dive) until
the lower depth of the yo band and -|m0| (climb) until the upper one, holding the
commanded glide angle through the pitch of the glide trim at that angle.

Loops are tuned by :func:`petrel_ctrl.control.tuning.tune_pid` on the linear model with
the first-order actuators included (the loop sees the commanded actuator), inner loops
first.  Crossovers are capped per loop by what the actuators can follow (rate limits:
20 deg/s rudders, 0.01 m/s pitch battery) and, in glide, by the right-half-plane zero of
gamma_r -> yaw rate.  Each controller's output is limited to Table 3 and to its
actuator's rate limit, so the plant never receives an out-of-range command.

A cruise design can be gain-scheduled across a trim family on the measured speed:
gains are interpolated linearly between the design speeds and held at the end values
outside them (the schedule records its range).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from ..analysis import siso
from ..errors import GainsError, InputError, TuningError
from ..frames import heading_setpoint
from .interface import Measurement, References
from ..linearization import linearize
from ..params import Vehicle
from ..signals import CONTROL_INDEX as _U
from ..signals import CONTROL_NAMES
from ..trim import TrimPoint, trim_cruise, trim_glide
from .pid import ANTI_WINDUP, PID, PIDGains, PIDLimits
from .tuning import LoopTarget, TunedLoop, close_loop_on, tune_pid

__all__ = [
    "AutopilotSettings",
    "AutopilotGains",
    "save_gains",
    "load_gains",
    "CruiseTargets",
    "CruiseDesign",
    "design_cruise",
    "GainSchedule",
    "schedule_cruise",
    "CruiseAutopilot",
    "GlideTargets",
    "GlideDesign",
    "design_glide",
    "GlideAutopilot",
]


@dataclass(frozen=True, kw_only=True)
class AutopilotSettings:
    """How an autopilot limits and protects its loops (defined once, here).

    Attributes
    ----------
    theta_max_deg : float
        Cruise: the depth loop's pitch-command limit [deg], 1-80.
    gamma_r_max_deg : float
        Glide: the heading loop's roll-mass command limit [deg], 1-90.
    anti_windup : {'back_calculation', 'conditional', 'none'}
    """

    theta_max_deg: float = 20.0
    gamma_r_max_deg: float = 60.0
    anti_windup: str = "back_calculation"

    def __post_init__(self) -> None:
        for name, lo, hi in (("theta_max_deg", 1.0, 80.0), ("gamma_r_max_deg", 1.0, 90.0)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not lo <= v <= hi:
                raise InputError(f"autopilot setting {name} = {v!r}: expected a number in [{lo:g}, {hi:g}] deg")
        if self.anti_windup not in ANTI_WINDUP:
            raise InputError(f"autopilot setting anti_windup = {self.anti_windup!r}: expected one of {list(ANTI_WINDUP)}")


@dataclass(frozen=True)
class AutopilotGains:
    """What an autopilot runs on: its mode, trim spec(s), sample time and loop gains.

    ``trims``: {'cruise': {'speed': V}} or {'dive': {...}, 'climb': {...}} as trim-function
    keywords (SI, radians); ``gains``: loop name -> PIDGains; ``settings``: the
    :class:`AutopilotSettings`.  Written and read by :func:`save_gains` / :func:`load_gains`.
    """

    mode: str
    h: float
    trims: dict[str, dict[str, float]]
    gains: dict[str, PIDGains]
    settings: AutopilotSettings = AutopilotSettings()


_GAIN_KEYS = ("kp", "ki", "kd", "t_f", "b", "t_y")
#: keys a gains file may leave out (files written before the measurement low-pass existed)
_GAIN_DEFAULTS = {"t_y": 0.0}
_LOOPS = {"cruise": ("pitch", "depth", "heading", "speed"),
          "glide": ("pitch dive", "pitch climb", "heading dive", "heading climb")}
_TRIMS = {"cruise": ("cruise",), "glide": ("dive", "climb")}
#: the trim-function keywords each trim spec of a gains file gives (SI, radians)
_TRIM_KEYS = {"cruise": ("speed",), "glide": ("path_angle", "m0")}


def save_gains(g: AutopilotGains, path: str) -> None:
    """Write gains as JSON (the file ``petrel-ctrl sim --gains`` reads)."""
    import json

    data = {"mode": g.mode, "h": g.h, "trims": g.trims, "settings": dataclasses.asdict(g.settings),
            "gains": {k: {n: getattr(v, n) for n in _GAIN_KEYS} for k, v in g.gains.items()}}
    with open(path, "w", encoding="utf-8") as fh:
        json.dump(data, fh, indent=2, default=float)
        fh.write("\n")


def load_gains(path: str) -> AutopilotGains:
    """Read a gains file written by :func:`save_gains`.

    Raises
    ------
    GainsError
        The file cannot be read or is not JSON, or a key is missing, unknown or of the wrong
        type; the message names the file, the key and what is expected.
    """
    import json

    where = f"gains file {path!r}"
    try:
        with open(path, encoding="utf-8-sig") as fh:
            d = json.load(fh)
    except OSError as exc:
        raise GainsError(f"{where} cannot be read: {exc.strerror or exc}") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise GainsError(f"{where} is not JSON: {exc}") from None

    def need(obj: object, key: str, kind: type | tuple[type, ...], what: str, at: str) -> object:
        if not isinstance(obj, dict):
            raise GainsError(f"{where}: {at or 'the top level'} must be an object, got {type(obj).__name__}")
        if key not in obj:
            raise GainsError(f"{where}: missing key {(at + '.' if at else '') + key!r} ({what})")
        v = obj[key]
        if isinstance(v, bool) or not isinstance(v, kind):
            raise GainsError(f"{where}: {(at + '.' if at else '') + key} = {v!r}: expected {what}")
        return v

    mode = need(d, "mode", str, "'cruise' or 'glide'", "")
    if mode not in _LOOPS:
        raise GainsError(f"{where}: mode = {mode!r}: expected 'cruise' or 'glide'")
    h = float(need(d, "h", (int, float), "the sample time [s], a number > 0", ""))
    if not (math.isfinite(h) and h > 0):
        raise GainsError(f"{where}: h = {h!r}: expected the sample time [s], a number > 0")
    trims_in = need(d, "trims", dict, "an object of trim specs", "")
    trims = {}
    for k in _TRIMS[mode]:
        spec = need(trims_in, k, dict, "a trim spec object", "trims")
        extra = sorted(set(spec) - set(_TRIM_KEYS[mode]))
        if extra:
            raise GainsError(f"{where}: trims.{k} has unknown key(s) {extra}; expected {list(_TRIM_KEYS[mode])}")
        trims[k] = {n: float(need(spec, n, (int, float), "a number (SI, radians)", f"trims.{k}"))
                    for n in _TRIM_KEYS[mode]}
    raw = need(d, "settings", dict, "an object", "")
    unknown = sorted(set(raw) - {f.name for f in dataclasses.fields(AutopilotSettings)})
    if unknown:
        raise GainsError(f"{where}: settings has unknown key(s) {unknown}; expected "
                         f"{[f.name for f in dataclasses.fields(AutopilotSettings)]}")
    try:
        settings = AutopilotSettings(**raw)
    except InputError as exc:
        raise GainsError(f"{where}: {exc}") from None
    loops = need(d, "gains", dict, "an object of loop gains", "")
    unknown = sorted(set(loops) - set(_LOOPS[mode]))
    if unknown:
        raise GainsError(f"{where}: gains has unknown loop(s) {unknown}; a {mode} file has {list(_LOOPS[mode])}")
    gains = {}
    for loop in _LOOPS[mode]:
        g = need(loops, loop, dict, f"the {loop} loop's gains {list(_GAIN_KEYS)}", "gains")
        extra = sorted(set(g) - set(_GAIN_KEYS))
        if extra:
            raise GainsError(f"{where}: gains.{loop} has unknown key(s) {extra}; expected {list(_GAIN_KEYS)}")
        g = {**_GAIN_DEFAULTS, **g}
        vals = {k: float(need(g, k, (int, float), "a number", f"gains.{loop}")) for k in _GAIN_KEYS}
        try:
            gains[loop] = PIDGains(**vals)
        except InputError as exc:
            raise GainsError(f"{where}: gains.{loop}: {exc}") from None
    return AutopilotGains(mode, h, trims, gains, settings)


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
    pitch = tune_pid(siso(sys, "delta_h", "theta"), targets.pitch, h=h, name="pitch (delta_h <- theta)")
    outer = close_loop_on(sys, "delta_h", "theta", pitch.controller, "theta_cmd")
    depth = tune_pid(siso(outer, "theta_cmd", "z"), targets.depth, h=h, name="depth (theta_cmd <- z)",
                     max_crossover=pitch.crossover / targets.separation)
    heading = tune_pid(siso(sys, "delta_v", "psi"), targets.heading, h=h, name="heading (delta_v <- psi)")
    spd = tune_pid(siso(sys, "n", "u"), targets.speed, h=h, name="speed (n <- u)")
    return CruiseDesign(tp, h, {"pitch": pitch, "depth": depth, "heading": heading, "speed": spd}, targets)


@dataclass(frozen=True)
class GainSchedule:
    """Cruise designs at several speeds; gains interpolated on the measured speed."""

    speeds: np.ndarray
    designs: tuple[CruiseDesign, ...]

    def gains_at(self, loop: str, speed: float) -> PIDGains:
        """Linear interpolation of kp, ki, kd, t_f in speed; end values outside the range."""
        v = float(np.clip(speed, self.speeds[0], self.speeds[-1]))
        g = [d.loops[loop].gains for d in self.designs]
        interp = {k: float(np.interp(v, self.speeds, [getattr(x, k) for x in g])) for k in ("kp", "ki", "kd", "t_f")}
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


def _limits(vehicle: Vehicle, name: str, anti_windup: str, lo: float | None = None, hi: float | None = None) -> PIDLimits:
    i = CONTROL_NAMES.index(name)
    lo_t, hi_t = vehicle.limits.bounds(name)
    return PIDLimits(u_min=lo_t if lo is None else max(lo, lo_t), u_max=hi_t if hi is None else min(hi, hi_t),
                     rate_max=vehicle.actuators.rate[i], anti_windup=anti_windup)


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
        self.pids = {
            "pitch": PID(g.gains["pitch"], _limits(v, "delta_h", aw), h, u["delta_h"]),
            "depth": PID(g.gains["depth"], PIDLimits(u_min=-th, u_max=th, anti_windup=aw), h,
                         self.trim.x_named["theta"]),
            "heading": PID(g.gains["heading"], _limits(v, "delta_v", aw), h, u["delta_v"]),
            "speed": PID(g.gains["speed"], _limits(v, "n", aw, lo=0.0), h, u["n"]),
        }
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
        p["heading"].reset(None, y=meas.psi, u_prev=float(u0[_U["delta_v"]]))
        p["speed"].reset(None, y=meas.u, u_prev=float(u0[_U["n"]]))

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
    heading: LoopTarget = LoopTarget(max_crossover=0.02, derivative_filter=5.0, max_noise_gain=2.0)
    anti_windup: str = "back_calculation"
    gamma_r_max_deg: float = 60.0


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
        loops[f"pitch {name}"] = _tune_with_floor(siso(sys, "lp", "theta"), targets.pitch, h,
                                                  f"pitch, {name} (lp <- theta)")
        loops[f"heading {name}"] = tune_pid(siso(sys, "gamma_r", "psi"), targets.heading, h=h,
                                            name=f"heading, {name} (gamma_r <- psi)")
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
            self.pids[f"pitch {ph}"] = PID(gs.gains[f"pitch {ph}"], _limits(v, "lp", aw), h, tp.u_named["lp"])
            self.pids[f"heading {ph}"] = PID(gs.gains[f"heading {ph}"],
                                             _limits(v, "gamma_r", aw, -g, g), h, tp.u_named["gamma_r"])
        self.saturated_steps = {k: 0 for k in self.pids}

    def _trim(self) -> TrimPoint:
        return self.dive if self.phase == "dive" else self.climb

    def start(self, meas: Measurement, refs: References, u0: np.ndarray) -> None:
        self.phase = "dive" if meas.z < self.depth_bottom else "climb"
        tp = self._trim()
        self.pids[f"pitch {self.phase}"].reset(float(u0[_U["lp"]]), tp.x_named["theta"], meas.theta)
        # a heading reference that differs at engagement is flown, not absorbed (see
        # CruiseAutopilot.start): empty integral, the command leaves u0 at the rate limit
        self.pids[f"heading {self.phase}"].reset(None, y=meas.psi, u_prev=float(u0[_U["gamma_r"]]))

    def step(self, t: float, meas: Measurement, refs: References) -> np.ndarray:
        z = meas.z
        new = "climb" if (self.phase == "dive" and z >= self.depth_bottom) else \
            "dive" if (self.phase == "climb" and z <= self.depth_top) else self.phase
        if new != self.phase:
            last_lp = self.pids[f"pitch {self.phase}"].u_prev
            last_g = self.pids[f"heading {self.phase}"].u_prev
            self.phase = new
            # new trim feed-forward, approached at the actuators' rate limits
            self.pids[f"pitch {new}"].reset(None, y=meas.theta, u_prev=last_lp)
            self.pids[f"heading {new}"].reset(None, y=meas.psi, u_prev=last_g)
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
