"""Closed-loop scenarios as TOML files a user can copy and edit.

Bundled in ``petrel_ctrl/data/scenarios/``: ``cruise_depth_step``, ``cruise_heading_step``,
``cruise_depth_heading``, ``cruise_speed_step`` (MPC scheduled by speed),
``cruise_infeasible_bounds`` (a diagnostic: hard MPC bounds no input can meet),
``glide_sawtooth`` and ``glide_sawtooth_current``.  Loading rejects
unknown keys, missing keys and out-of-range values, naming the key, the value and the
valid range.  Angles in files are in degrees (keys ending ``_deg``); everything else SI.

Layout::

    name, description, mode = "cruise" | "glide", duration [s], dt [s], seed
    [initial]    speed [m/s] (cruise), depth [m], heading_deg
    [reference]  depth = [[t, value], ...], heading_deg = [[t, value], ...], speed = [[t, v], ...]
                 (piecewise constant from each time on; cruise)
    [glide]      path_angle_deg, m0 [kg], depth_top, depth_bottom [m], heading_deg, yos
    [current]    speed_surface, direction_surface_deg, speed_deep, direction_deep_deg, depth_deep,
                 down [m/s] (NED, direction the water flows toward, clockwise from north;
                 down: a uniform vertical current, positive down)
    [noise]      depth [m], heading_deg, pitch_deg, roll_deg, speed [m/s], rate_degps (1-sigma)
    [spec]       settle_band (fraction of the step), max_overshoot_pct [% of the step], heading_tol_deg
    [limits]     pitch_max_deg: the pitch bound every controller flies under (see :class:`Limits`)
    [mpc]        depth_min, depth_max [m], hard_bounds, schedule, schedule_speeds, leashes
                 (MPC only: see :class:`MPCOptions`)
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from .errors import ScenarioError
from .params import check_keys, check_number, named_toml, parse_toml, ranged, validate_fields
from .validate import folder_name

__all__ = ["ScenarioError", "Scenario", "Current", "Noise", "Glide", "Spec", "Limits", "MPCOptions", "load_scenario",
           "BUNDLED_SCENARIOS",
           "loads_scenario", "bundled_scenario_text"]

#: cruise speeds a scenario may ask for [m/s] (initial, reference, MPC schedule)
_SPEED_RANGE = (0.3, 2.3)
_MPC_FLAGS = ("hard_bounds", "schedule")

BUNDLED_SCENARIOS = ("cruise_depth_step", "cruise_heading_step", "cruise_depth_heading",
                     "cruise_speed_step", "cruise_infeasible_bounds",
                     "glide_sawtooth", "glide_sawtooth_current")


@dataclass(frozen=True, kw_only=True)
class Current:
    """Current, NED: horizontal, linear in depth from the surface to ``depth_deep``; a
    uniform vertical part ``down`` [m/s, positive down] (upwelling < 0)."""

    speed_surface: float = ranged("m/s", 0.0, 1.0, default=0.0)
    direction_surface_deg: float = ranged("deg", -360.0, 360.0, default=0.0)
    speed_deep: float = ranged("m/s", 0.0, 1.0, default=0.0)
    direction_deep_deg: float = ranged("deg", -360.0, 360.0, default=0.0)
    depth_deep: float = ranged("m", 1.0, 1000.0, default=100.0)
    down: float = ranged("m/s", -0.5, 0.5, default=0.0)

    def __post_init__(self) -> None:
        validate_fields(self, "current", ScenarioError)

    def parameters(self) -> tuple[float, float, float, float, float, float]:
        """The profile parameters of :func:`petrel_ctrl.model.current_n`."""
        a, b = math.radians(self.direction_surface_deg), math.radians(self.direction_deep_deg)
        return (self.speed_surface * math.cos(a), self.speed_surface * math.sin(a),
                self.speed_deep * math.cos(b), self.speed_deep * math.sin(b), self.depth_deep, self.down)

    @property
    def any(self) -> bool:
        return self.speed_surface > 0 or self.speed_deep > 0 or self.down != 0


@dataclass(frozen=True, kw_only=True)
class Noise:
    """One-sigma white measurement noise (seeded)."""

    depth: float = ranged("m", 0.0, 5.0, default=0.0)
    heading_deg: float = ranged("deg", 0.0, 20.0, default=0.0)
    pitch_deg: float = ranged("deg", 0.0, 10.0, default=0.0)
    roll_deg: float = ranged("deg", 0.0, 10.0, default=0.0)
    speed: float = ranged("m/s", 0.0, 0.5, default=0.0)
    rate_degps: float = ranged("deg/s", 0.0, 10.0, default=0.0)

    def __post_init__(self) -> None:
        validate_fields(self, "noise", ScenarioError)

    def sigmas(self) -> dict[str, float]:
        """The one-sigma noise by measurement name (``z``, ``phi``, ``theta``, ``psi``, ``u``,
        ``q``, ``r``) in SI units and radians."""
        d = math.radians
        return {"z": self.depth, "phi": d(self.roll_deg), "theta": d(self.pitch_deg), "psi": d(self.heading_deg),
                "u": self.speed, "q": d(self.rate_degps), "r": d(self.rate_degps)}


@dataclass(frozen=True, kw_only=True)
class Glide:
    """Sawtooth between depth_top and depth_bottom at a glide angle, holding a heading."""

    path_angle_deg: float = ranged("deg", 22.0, 45.0)
    m0: float = ranged("kg", 0.05, 0.7)
    depth_top: float = ranged("m", 0.0, 500.0)
    depth_bottom: float = ranged("m", 1.0, 500.0)
    heading_deg: float = ranged("deg", -360.0, 360.0)
    yos: int = ranged("", 1, 20, integer=True)

    def __post_init__(self) -> None:
        validate_fields(self, "glide", ScenarioError)
        if not self.depth_top < self.depth_bottom:
            raise ScenarioError(f"glide.depth_top = {self.depth_top} must be < depth_bottom = {self.depth_bottom}")


@dataclass(frozen=True, kw_only=True)
class Spec:
    """Tracking specification the scenario is judged against."""

    settle_band: float = ranged("1", 0.001, 0.5, default=0.02)    # fraction of the step
    max_overshoot_pct: float = ranged("%", 0.0, 100.0, default=10.0)
    heading_tol_deg: float = ranged("deg", 0.1, 45.0, default=2.0)

    def __post_init__(self) -> None:
        validate_fields(self, "spec", ScenarioError)


#: the pitch bound of a scenario that states none [deg], by mode: cruise, the PID depth
#: loop's pitch-command limit (CruiseTargets); glide, wide of a 45 deg glide's ~40 deg pitch
DEFAULT_PITCH_MAX_DEG = {"cruise": 20.0, "glide": 50.0}


@dataclass(frozen=True, kw_only=True)
class Limits:
    """The limits every controller kind flies a scenario under (the ``[limits]`` table), so
    that controllers are compared like for like.

    ``pitch_max_deg`` (|theta|; default :data:`DEFAULT_PITCH_MAX_DEG`, 20 in cruise, 50 in
    glide): in cruise the PID depth loop's pitch-command limit, the MPC's soft pitch bound
    and the bound inside which the LQI's depth-rate governor keeps its path angle; in glide
    the MPC's soft bound (the glide PID and LQI hold the trim's path angle and have no pitch
    bound of their own).  The actuators' limits and rates are the vehicle's (Table 3), the
    same for every controller.
    """

    pitch_max_deg: float | None = ranged("deg", 5.0, 80.0, default=None)

    def __post_init__(self) -> None:
        validate_fields(self, "limits", ScenarioError)


@dataclass(frozen=True, kw_only=True)
class MPCOptions:
    """The MPC's output bounds and options (the ``[mpc]`` table; the PID autopilots ignore it).

    ``depth_min``, ``depth_max`` [m] and the scenario's pitch bound (:class:`Limits`, the
    same for every controller) bound the predicted outputs, softly unless ``hard_bounds`` (a diagnostic:
    the QP can then be infeasible, and the controller runs on its fallback).  ``schedule``
    (cruise): one model per trim speed of ``schedule_speeds`` [m/s], the one nearest the
    measured speed in use.  ``depth_leash`` [m] and ``heading_leash_deg`` (cruise): the
    reference governor's largest distance between the depth (heading) target and the
    estimated depth (heading) (see :class:`petrel_ctrl.control.mpc.MPCAutopilot`);
    ``heading_leash_level_deg`` (optional) the heading's in level flight.  ``qp_backend``:
    the solver of the steps whose unconstrained optimum breaks a bound, 'osqp' (after the
    active-set iteration) or 'daqp' (:mod:`petrel_ctrl.control.mpc.dense_qp`).
    """

    depth_min: float = ranged("m", 0.0, 500.0, default=0.5)
    depth_max: float = ranged("m", 1.0, 1000.0, default=300.0)
    hard_bounds: bool = False
    schedule: bool = False
    schedule_speeds: tuple[float, ...] = (1.0, 1.25, 1.5, 1.75, 2.0, 2.25)
    #: reference governor (cruise): the depth target is kept within this distance [m] of the
    #: estimated depth, so the linear model is asked only for what it can predict
    depth_leash: float = ranged("m", 1.0, 100.0, default=8.0)
    #: (cruise) the heading target is kept within this angle [deg] of the estimated heading
    #: (180: never binds, a heading step is asked at once).  Measured (under the 30 deg pitch
    #: bound that was the MPC's default before the bound became every controller's) on the robust_cruise
    #: campaign's 36 cases (of 900) whose pitch went more than 1 deg past the soft bound, 30
    #: of them on reading B (a heading step met in the 30 deg dive of a depth step), and 24
    #: others: leash 180 / 20 / 10 / 5 deg, 36 / 29 / 7 / 0 of the 36 more than 1 deg past,
    #: at most 7.6 / 4.8 / 1.7 / 0.5 deg; on the 24 others the median heading-step overshoot
    #: 8.8 / 5.7 / 3.3 / 1.6 % and settling time 12 / 12 / 17 / 28 s.  5 deg holds the bound,
    #: at the price of a slower turn (cruise_heading_step's 90 deg at 1.5 m/s: about
    #: 2.2 deg/s, rise 33 s)
    heading_leash_deg: float = ranged("deg", 1.0, 180.0, default=5.0)
    #: (cruise) the heading leash [deg] in level flight (estimated |pitch| below 5 deg;
    #: ``heading_leash_deg`` beyond 15 deg, linear in between); unset: ``heading_leash_deg``
    #: at every pitch.  Measured on 110 robust_cruise cases (80 with the largest depth steps
    #: and heading changes >= 30 deg, 30 level turns), 5 deg leash alone / level 12 / level
    #: 20 deg: at most 0.45 deg past the pitch bound in each; level turns' median settling
    #: 29 / 15.5 / 11.5 s; the spec met in 110 / 105 / 102 (the faster, more banked turn dips
    #: the depth by up to 0.9 m against the spec's 0.5 m).  Unset by default: a trade-off
    #: to choose, not a fix
    heading_leash_level_deg: float | None = ranged("deg", 1.0, 180.0, default=None)
    #: the QP solver of the constrained steps; 'daqp' is faster (horizon 40, cruise_depth_heading:
    #: p99 0.9 ms, max 3.7 ms, against 1.5 and 34 ms; analyses/bench_mpc.py) but not yet the
    #: default: the curated campaigns were flown with 'osqp'
    qp_backend: str = "osqp"

    def __post_init__(self) -> None:
        validate_fields(self, "mpc", ScenarioError)
        if self.qp_backend not in ("osqp", "daqp"):
            raise ScenarioError(f"mpc.qp_backend = {self.qp_backend!r}: expected 'osqp' or 'daqp'")
        for k in _MPC_FLAGS:
            if not isinstance(getattr(self, k), bool):
                raise ScenarioError(f"mpc.{k} = {getattr(self, k)!r}: expected true or false")
        sp = self.schedule_speeds
        if not isinstance(sp, tuple) or len(sp) < 2:
            raise ScenarioError(f"mpc.schedule_speeds = {sp!r}: expected a list of >= 2 speeds")
        for v in sp:
            check_number("mpc.schedule_speeds", v, "m/s", (*_SPEED_RANGE, False, False), ScenarioError)
        if list(sp) != sorted(set(sp)):
            raise ScenarioError(f"mpc.schedule_speeds = {list(sp)}: expected increasing speeds")
        if not self.depth_min < self.depth_max:
            raise ScenarioError(f"mpc.depth_min = {self.depth_min} must be < depth_max = {self.depth_max}")


@dataclass(frozen=True, kw_only=True)
class Scenario:
    """A closed-loop scenario (see the module docstring for the file layout)."""

    name: str
    description: str
    mode: str
    duration: float = ranged("s", 1.0, 86400.0)
    dt: float = ranged("s", 0.01, 5.0)
    seed: int = ranged("", 0, 2**32 - 1, integer=True)
    #: [m/s]; None in glide (the glide's speed follows from its trim)
    initial_speed: float | None = ranged("m/s", *_SPEED_RANGE, default=None, key="initial.speed")
    initial_depth: float = ranged("m", 0.0, 500.0, key="initial.depth")
    initial_heading_deg: float = ranged("deg", -360.0, 360.0, key="initial.heading_deg")
    depth_ref: tuple[tuple[float, float], ...]
    heading_ref_deg: tuple[tuple[float, float], ...]
    speed_ref: tuple[tuple[float, float], ...]
    glide: Glide | None
    current: Current
    noise: Noise
    spec: Spec
    limits: Limits = Limits()
    mpc: MPCOptions = MPCOptions()

    def __post_init__(self) -> None:
        validate_fields(self, "", ScenarioError)
        for k in ("duration", "dt", "initial_speed", "initial_depth", "initial_heading_deg"):
            v = getattr(self, k)
            if isinstance(v, int):  # ``duration = 600`` in a file: checked, then held as a float
                object.__setattr__(self, k, float(v))
        if self.mode == "cruise" and self.initial_speed is None:
            raise ScenarioError("initial.speed: a cruise scenario needs its initial speed")

    @property
    def pitch_bound_deg(self) -> float:
        """The pitch bound |theta| every controller flies this scenario under [deg]: its
        ``[limits] pitch_max_deg``, else :data:`DEFAULT_PITCH_MAX_DEG` of its mode."""
        if self.limits.pitch_max_deg is not None:
            return self.limits.pitch_max_deg
        return DEFAULT_PITCH_MAX_DEG[self.mode]

    @staticmethod
    def reference_at(table: tuple[tuple[float, float], ...], t: float) -> float:
        """Piecewise-constant reference value at time t [s]."""
        v = table[0][1]
        for tk, vk in table:
            if t >= tk:
                v = vk
        return v




def _mpc_options(origin: str, data: Any, mode: str) -> MPCOptions:
    data = dict(data)
    if "pitch_max_deg" in data:
        raise ScenarioError(f"{origin}: mpc.pitch_max_deg: the pitch bound is the same for every controller "
                            f"now: write it as [limits] pitch_max_deg (= {data['pitch_max_deg']!r})")
    if isinstance(data.get("schedule_speeds"), list):
        data["schedule_speeds"] = tuple(data["schedule_speeds"])
    if data.get("schedule") is True and mode != "cruise":
        raise ScenarioError(f"{origin}: mpc.schedule is for mode = 'cruise' only (the glide MPC "
                            "switches its dive and climb models)")
    return _from_table(MPCOptions, origin, "mpc", data)


_REF_RANGES = {"depth": (0.0, 500.0), "heading_deg": (-720.0, 720.0), "speed": _SPEED_RANGE}


def _num(origin: str, key: str, v: Any, rng: tuple[float, float | None]) -> Any:
    """One value of a reference table (lower bound, upper bound or None), checked as a
    ranged field is."""
    lo, hi = rng
    try:
        check_number(key, v, "", (lo, math.inf if hi is None else hi, False, False), ScenarioError)
    except ScenarioError as exc:
        raise ScenarioError(f"{origin}: {exc}") from None
    return v


def _from_table(cls: type, origin: str, section: str, data: Any) -> Any:
    """A scenario table as its dataclass: unknown and missing keys named here, each value
    checked by the dataclass's own ranged fields (the mechanism of the parameter files)."""
    fields = {f.name: f for f in dataclasses.fields(cls)}
    required = {n for n, f in fields.items() if f.default is dataclasses.MISSING}
    check_keys(origin, section, data, set(fields), required, ScenarioError)
    try:
        return cls(**data)
    except ScenarioError as exc:
        raise ScenarioError(f"{origin}: {exc}") from None


def _keys(origin: str, section: str, data: dict[str, Any], allowed: set[str], required: set[str]) -> dict[str, Any]:
    """A table's keys checked (unknown, missing); its values are checked by the dataclass
    they go into."""
    check_keys(origin, section or "top level", data, allowed, required, ScenarioError)
    return dict(data)


def _ref(origin: str, key: str, v: Any) -> tuple[tuple[float, float], ...]:
    if not isinstance(v, list) or not v or not all(isinstance(p, list) and len(p) == 2 for p in v):
        raise ScenarioError(f"{origin}: reference.{key} = {v!r}: expected [[time_s, value], ...]")
    out = []
    for t, val in v:
        _num(origin, f"reference.{key} time", t, (0.0, None))
        _num(origin, f"reference.{key}", val, _REF_RANGES[key])
        out.append((float(t), float(val)))
    if [p[0] for p in out] != sorted(p[0] for p in out) or out[0][0] != 0.0:
        raise ScenarioError(f"{origin}: reference.{key}: times must start at 0 and increase")
    return tuple(out)


def loads_scenario(text: str, origin: str = "<string>") -> Scenario:
    """Parse and validate scenario text (see :func:`load_scenario`)."""
    data = parse_toml(text, origin, ScenarioError)
    sections = {"initial", "reference", "glide", "current", "noise", "spec", "limits", "mpc"}
    for sec in sections & set(data):
        if not isinstance(data[sec], dict):
            raise ScenarioError(f"{origin}: [{sec}] = {data[sec]!r}: expected a table")
    top = {k: v for k, v in data.items() if k not in sections}
    for k in ("name", "description", "mode"):
        if not isinstance(top.pop(k, None), str):
            raise ScenarioError(f"{origin}: {k} is missing or not a string")
    mode = data["mode"]
    if mode not in ("cruise", "glide"):
        raise ScenarioError(f"{origin}: mode = {mode!r}: expected 'cruise' or 'glide'")
    t = _keys(origin, "", top, {"duration", "dt", "seed"}, {"duration", "dt", "seed"})
    ini = _keys(origin, "initial", data.get("initial", {}), {"speed", "depth", "heading_deg"},
                {"depth", "heading_deg"} | ({"speed"} if mode == "cruise" else set()))
    refs = data.get("reference", {})
    if not isinstance(refs, dict):
        raise ScenarioError(f"{origin}: [reference] must be a table")
    unknown = sorted(set(refs) - set(_REF_RANGES))
    if unknown:
        raise ScenarioError(f"{origin}: [reference] unknown key(s) {unknown}; expected among {sorted(_REF_RANGES)}")
    glide = None
    if mode == "glide":
        if "glide" not in data:
            raise ScenarioError(f"{origin}: a glide scenario needs a [glide] table")
        glide = _from_table(Glide, origin, "glide", data["glide"])
    elif "glide" in data:
        raise ScenarioError(f"{origin}: [glide] is for mode = 'glide' only")
    if mode == "cruise" and "depth" not in refs:
        raise ScenarioError(f"{origin}: a cruise scenario needs reference.depth")
    speed0 = ini.get("speed")
    parts = dict(
        glide=glide,
        current=_from_table(Current, origin, "current", data.get("current", {})),
        noise=_from_table(Noise, origin, "noise", data.get("noise", {})),
        spec=_from_table(Spec, origin, "spec", data.get("spec", {})),
        limits=_from_table(Limits, origin, "limits", data.get("limits", {})),
        mpc=_mpc_options(origin, data.get("mpc", {}), mode),
    )
    try:
        return Scenario(
            # a file's name names its results' folder (reports/closed_loop/<name>-<controller>/);
            # the scenarios a mission builds per leg are named freely
            name=folder_name("name", data["name"], error=ScenarioError), description=str(data["description"]),
            mode=mode,
            duration=t["duration"], dt=t["dt"], seed=t["seed"],
            initial_speed=speed0, initial_depth=ini["depth"], initial_heading_deg=ini["heading_deg"],
            depth_ref=_ref(origin, "depth", refs["depth"]) if "depth" in refs else ((0.0, ini["depth"]),),
            heading_ref_deg=_ref(origin, "heading_deg", refs["heading_deg"]) if "heading_deg" in refs
            else ((0.0, ini["heading_deg"]),),
            # a glide has no speed reference; (0, 0) keeps the table's shape
            speed_ref=_ref(origin, "speed", refs["speed"]) if "speed" in refs else ((0.0, speed0 or 0.0),),
            **parts,
        )
    except ScenarioError as exc:
        if str(exc).startswith(origin):
            raise
        raise ScenarioError(f"{origin}: {exc}") from None


def load_scenario(name_or_path: str | Path) -> Scenario:
    """A bundled scenario by name, or a scenario file.

    Raises
    ------
    ScenarioError
        Unknown name, unreadable file, or an invalid key or value (named in the message).
    """
    text, origin, _ = named_toml(name_or_path, BUNDLED_SCENARIOS, "scenarios", "scenario", ScenarioError)
    return loads_scenario(text, origin=origin)


def bundled_scenario_text(name: str) -> str:
    """Text of a bundled scenario file (to copy and edit); a name that is none of
    :data:`BUNDLED_SCENARIOS` is a :class:`ScenarioError` naming them."""
    if name not in BUNDLED_SCENARIOS:
        raise ScenarioError(f"scenario {name!r}: not a bundled scenario; expected one of {list(BUNDLED_SCENARIOS)}")
    return resources.files("petrel_ctrl").joinpath("data", "scenarios", f"{name}.toml").read_text("utf-8")
