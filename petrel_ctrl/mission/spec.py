"""Mission files: a hybrid mission as a list of legs, in TOML a user can copy and edit.

Bundled in ``petrel_ctrl/data/missions/``: ``survey_lawnmower`` (glide legs along survey
lines, thrust turns at the line ends), ``transit_against_current`` (a glide leg that cannot
make way against a 0.4 m/s current, and the switch to thrust), ``glide_then_sprint``.
Loading rejects unknown and missing keys and out-of-range values, naming the key, the value
and the valid range.  Angles in files are in degrees (keys ending ``_deg``); positions are
north and east [m] of the launch point (NED); everything else SI.

Layout::

    name, description, dt [s], seed, controller = a registered kind ("pid", "mpc", ...), navigation = "dead_reckoning" | "exact"
    [initial]   mode = "glide" | "cruise", depth [m], heading_deg, speed [m/s] (cruise),
                path_angle_deg, m0 [kg] (glide: the trimmed straight dive it starts in)
    [current]   as in a scenario file (petrel_ctrl.scenario.Current)
    [noise]     as in a scenario file (petrel_ctrl.scenario.Noise)
    [guidance]  lookahead [m], integral_gain, glide_heading_rate_degps, current_compensation, transition_timeout [s],
                surface_depth [m]
    [[leg]]     kind = "glide": path_angle_deg, m0, depth_top, depth_bottom; heading_deg or waypoint;
                             yos or distance (or the waypoint); acceptance_radius; min_progress [m/s],
                             progress_window [s], fallback_speed [m/s] (switch to thrust when the
                             glide makes less than min_progress toward its waypoint)
                kind = "cruise": depth, speed; heading_deg or waypoint; duration or distance (or the
                             waypoint); acceptance_radius
                kind = "surface": hold [s] (ascend, then drift at the surface for a position fix)
                kind = "waypoints": mode = "glide" | "cruise", points = [[north, east], ...],
                             acceptance_radius, and the keys of a leg of that mode (no heading,
                             yos, distance or duration): one leg per point
                every leg: controller = a registered kind ("pid", "mpc", ...) (default: the mission's)
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from .. import kinds
from ..errors import ScenarioError
from ..params import check_keys, named_toml, parse_toml, ranged, validate_fields
from ..scenario import Current, Noise
from ..validate import finite_real, folder_name

__all__ = ["MissionError", "Mission", "Initial", "Guidance", "GlideLeg", "CruiseLeg", "SurfaceLeg", "Leg",
           "load_mission", "loads_mission", "bundled_mission_text", "BUNDLED_MISSIONS"]

BUNDLED_MISSIONS = ("survey_lawnmower", "transit_against_current", "glide_then_sprint")
_CONTROLLERS = kinds.NAMES
_NAVIGATION = ("dead_reckoning", "exact")


class MissionError(ScenarioError):
    """A mission file or mission value is invalid (names the key, value and valid range)."""


def _controller(where: str, v: Any) -> str:
    if v not in _CONTROLLERS:
        raise MissionError(f"{where}controller = {v!r}: expected one of {list(_CONTROLLERS)}")
    return v


def _point(where: str, v: Any) -> tuple[float, float] | None:
    if v is None:
        return None
    if not isinstance(v, (list, tuple)) or len(v) != 2:
        raise MissionError(f"{where} = {v!r}: expected [north, east] in m")
    north, east = (finite_real(f"{where}[{k}]", c, lo=-1e6, hi=1e6, unit="m", error=MissionError)
                   for k, c in zip(("north", "east"), v))
    return (north, east)


@dataclass(frozen=True, kw_only=True)
class Initial:
    """Where and how the mission starts: at the launch point (north = east = 0), trimmed."""

    mode: str = "glide"
    depth: float = ranged("m", 0.0, 500.0)
    heading_deg: float = ranged("deg", -360.0, 360.0, default=0.0)
    speed: float = ranged("m/s", 0.5, 2.2, default=1.2)           # cruise
    path_angle_deg: float = ranged("deg", 22.0, 45.0, default=30.0)  # glide
    m0: float = ranged("kg", 0.05, 0.7, default=0.5)               # glide

    def __post_init__(self) -> None:
        validate_fields(self, "initial", MissionError)
        if self.mode not in ("glide", "cruise"):
            raise MissionError(f"initial.mode = {self.mode!r}: expected 'glide' or 'cruise'")


@dataclass(frozen=True, kw_only=True)
class Guidance:
    """Line-of-sight guidance and supervisor settings.

    ``lookahead`` [m]: the LOS lookahead distance (Fossen 2021, sec. 12.4); a few vehicle
    lengths in cruise, the yo's horizontal scale in glide.  ``integral_gain``: ILOS's sigma
    (0: plain LOS), which removes the cross-track offset of a current the estimate misses.  ``glide_heading_rate_degps``: the
    largest rate of the heading reference in glide [deg/s]: the roll-mass loop's
    right-half-plane zero (gamma_r -> yaw rate) limits the glide's turn to ~0.015-0.02 rad/s,
    and a faster reference only winds it up; the supervisor further caps it at half the
    steady spiral's turn rate at the largest roll-mass angle, what the vehicle can turn at
    all (R1: 0.0016 rad/s at 30 deg and 0.5 kg).  ``current_compensation``: steer the crab angle
    asin(c_perp / V) of the estimated current.  ``transition_timeout`` [s]: a mode transition
    that has not reached its end state by then engages the next controller anyway (and says
    so in the events).  ``surface_depth`` [m]: the depth at which an ascent counts as surfaced.
    ``min_depth`` [m]: the surface guard, the shallowest depth the vehicle may reach outside an
    ascent and a surface hold (every excursion above it is an event and in the metrics; 0:
    no guard); no leg may be planned above it.
    """

    lookahead: float = ranged("m", 5.0, 5000.0, default=100.0)
    integral_gain: float = ranged("1", 0.0, 5.0, default=0.5)
    glide_heading_rate_degps: float = ranged("deg/s", 0.1, 10.0, default=1.0)
    current_compensation: bool = True
    transition_timeout: float = ranged("s", 10.0, 3600.0, default=300.0)
    surface_depth: float = ranged("m", 0.2, 10.0, default=1.0)
    min_depth: float = ranged("m", 0.0, 50.0, default=3.0)

    def __post_init__(self) -> None:
        validate_fields(self, "guidance", MissionError)
        if not isinstance(self.current_compensation, bool):
            raise MissionError(f"guidance.current_compensation = {self.current_compensation!r}: expected true or false")


@dataclass(frozen=True, kw_only=True)
class GlideLeg:
    """A sawtooth between depth_top and depth_bottom on a heading or toward a waypoint, for
    ``yos`` yos, a ``distance`` over ground [m], or until the waypoint is reached."""

    path_angle_deg: float = ranged("deg", 22.0, 45.0, default=30.0)
    m0: float = ranged("kg", 0.05, 0.7, default=0.5)
    depth_top: float = ranged("m", 0.0, 500.0, default=10.0)
    depth_bottom: float = ranged("m", 1.0, 500.0, default=100.0)
    heading_deg: float | None = ranged("deg", -360.0, 360.0, default=None)
    waypoint: tuple[float, float] | None = None
    yos: int | None = ranged("", 1, 100, integer=True, default=None)
    distance: float | None = ranged("m", 1.0, 1e6, default=None)
    acceptance_radius: float = ranged("m", 1.0, 5000.0, default=100.0)
    min_progress: float | None = ranged("m/s", 0.0, 1.0, default=None)
    progress_window: float = ranged("s", 60.0, 7200.0, default=600.0)
    fallback_speed: float = ranged("m/s", 0.5, 2.2, default=1.2)
    controller: str = "pid"
    label: str = ""
    kind: str = dataclasses.field(default="glide", init=False)

    def __post_init__(self) -> None:
        validate_fields(self, "leg", MissionError)
        if not self.depth_top < self.depth_bottom:
            raise MissionError(f"leg {self.label!r}: depth_top = {self.depth_top} must be < depth_bottom = "
                               f"{self.depth_bottom}")
        _steering(self)
        if self.yos is None and self.distance is None and self.waypoint is None:
            raise MissionError(f"leg {self.label!r}: a glide leg ends after yos, a distance or at its waypoint; "
                               "give one")
        _controller(f"leg {self.label!r}: ", self.controller)


@dataclass(frozen=True, kw_only=True)
class CruiseLeg:
    """Level flight on the propeller at a depth and speed, on a heading or toward a waypoint,
    for a ``duration`` [s], a ``distance`` over ground [m], or until the waypoint is reached."""

    depth: float = ranged("m", 0.0, 500.0)
    speed: float = ranged("m/s", 0.5, 2.2, default=1.2)
    heading_deg: float | None = ranged("deg", -360.0, 360.0, default=None)
    waypoint: tuple[float, float] | None = None
    duration: float | None = ranged("s", 1.0, 86400.0, default=None)
    distance: float | None = ranged("m", 1.0, 1e6, default=None)
    acceptance_radius: float = ranged("m", 1.0, 5000.0, default=30.0)
    controller: str = "pid"
    label: str = ""
    kind: str = dataclasses.field(default="cruise", init=False)

    def __post_init__(self) -> None:
        validate_fields(self, "leg", MissionError)
        _steering(self)
        if self.duration is None and self.distance is None and self.waypoint is None:
            raise MissionError(f"leg {self.label!r}: a cruise leg ends after a duration, a distance or at its "
                               "waypoint; give one")
        _controller(f"leg {self.label!r}: ", self.controller)


@dataclass(frozen=True, kw_only=True)
class SurfaceLeg:
    """Ascend to the surface, take a position fix, drift for ``hold`` [s], take another."""

    hold: float = ranged("s", 0.0, 86400.0, default=60.0)
    controller: str = "pid"
    label: str = ""
    kind: str = dataclasses.field(default="surface", init=False)

    def __post_init__(self) -> None:
        validate_fields(self, "leg", MissionError)
        _controller(f"leg {self.label!r}: ", self.controller)


Leg = GlideLeg | CruiseLeg | SurfaceLeg


def _steering(leg: GlideLeg | CruiseLeg) -> None:
    if (leg.heading_deg is None) == (leg.waypoint is None):
        raise MissionError(f"leg {leg.label!r}: give heading_deg or waypoint (exactly one); got "
                           f"heading_deg = {leg.heading_deg!r}, waypoint = {leg.waypoint!r}")


@dataclass(frozen=True, kw_only=True)
class Mission:
    """A hybrid mission (see the module docstring for the file layout)."""

    name: str
    description: str
    dt: float = ranged("s", 0.1, 2.0)
    seed: int = ranged("", 0, 2**32 - 1, integer=True, default=0)
    navigation: str = "dead_reckoning"
    initial: Initial
    current: Current = Current()
    noise: Noise = Noise()
    guidance: Guidance = Guidance()
    legs: tuple[Leg, ...]

    def __post_init__(self) -> None:
        validate_fields(self, "", MissionError)
        folder_name("name", self.name, error=MissionError)  # reports/missions/<name>_<controller>/
        if self.navigation not in _NAVIGATION:
            raise MissionError(f"navigation = {self.navigation!r}: expected one of {list(_NAVIGATION)}")
        if not self.legs:
            raise MissionError("a mission needs at least one [[leg]]")
        floor = self.guidance.min_depth
        for i, leg in enumerate(self.legs):
            top = leg.depth_top if isinstance(leg, GlideLeg) else getattr(leg, "depth", None)
            if top is not None and top < floor:
                raise MissionError(f"leg {i + 1} ({leg.label}): {'depth_top' if isinstance(leg, GlideLeg) else 'depth'} "
                                   f"= {top!r} m is above guidance.min_depth = {floor:g} m (the surface guard); "
                                   "plan it deeper or lower the guard")

    def with_controller(self, controller: str) -> Mission:
        """The mission with every leg flown by ``controller`` (a registered kind's name)."""
        _controller("", controller)
        return dataclasses.replace(self, legs=tuple(dataclasses.replace(leg, controller=controller)
                                                    for leg in self.legs))


_LEG_CLASSES: dict[str, type] = {"glide": GlideLeg, "cruise": CruiseLeg, "surface": SurfaceLeg}


def _dataclass_from(cls: type, origin: str, section: str, data: dict[str, Any]) -> Any:
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    required = {n for n, f in fields.items() if f.default is dataclasses.MISSING}
    check_keys(origin, section, data, set(fields) - {"label"}, required, MissionError)
    try:
        return cls(**data)
    except (MissionError, ScenarioError) as exc:
        raise MissionError(f"{origin}: {section}: {exc}") from None
    except TypeError as exc:  # a key of the wrong kind for the dataclass
        raise MissionError(f"{origin}: {section}: {exc}") from None


def _legs(origin: str, raw: Any, default_controller: str) -> tuple[Leg, ...]:
    if not isinstance(raw, list) or not raw or not all(isinstance(t, dict) for t in raw):
        raise MissionError(f"{origin}: expected one or more [[leg]] tables")
    legs: list[Leg] = []
    for i, table in enumerate(raw, start=1):
        t = dict(table)
        where = f"leg {i}"
        kind = t.pop("kind", None)
        t.setdefault("controller", default_controller)
        if kind == "waypoints":
            mode = t.pop("mode", None)
            if mode not in ("glide", "cruise"):
                raise MissionError(f"{origin}: {where}: mode = {mode!r}: expected 'glide' or 'cruise'")
            points = t.pop("points", None)
            if not isinstance(points, list) or not points:
                raise MissionError(f"{origin}: {where}: points = {points!r}: expected [[north, east], ...]")
            for bad in ("heading_deg", "waypoint", "yos", "distance", "duration"):
                if bad in t:
                    raise MissionError(f"{origin}: {where}: {bad} is not a key of a waypoints leg (it ends at "
                                       "each point)")
            for j, p in enumerate(points, start=1):
                wp = _point(f"{origin}: {where}: points[{j}]", p)
                leg = _dataclass_from(_LEG_CLASSES[mode], origin, where, {**t, "waypoint": wp})
                legs.append(dataclasses.replace(leg, label=f"{i}.{j} {mode} to ({wp[0]:g}, {wp[1]:g})"))
            continue
        if kind not in _LEG_CLASSES:
            raise MissionError(f"{origin}: {where}: kind = {kind!r}: expected one of "
                               f"{[*_LEG_CLASSES, 'waypoints']}")
        if "waypoint" in t:
            t["waypoint"] = _point(f"{origin}: {where}: waypoint", t["waypoint"])
        leg = _dataclass_from(_LEG_CLASSES[kind], origin, where, t)
        legs.append(dataclasses.replace(leg, label=f"{i} {kind}"))
    return tuple(legs)


def loads_mission(text: str, origin: str = "<string>") -> Mission:
    """Parse and validate mission text (see :func:`load_mission`)."""
    data = parse_toml(text, origin, MissionError)
    tables = {"initial", "current", "noise", "guidance"}
    for sec in tables & set(data):
        if not isinstance(data[sec], dict):
            raise MissionError(f"{origin}: [{sec}] = {data[sec]!r}: expected a table")
    top = {k: v for k, v in data.items() if k not in tables | {"leg"}}
    check_keys(origin, "top level", top, {"name", "description", "dt", "seed", "controller", "navigation"},
               {"name", "description", "dt"}, MissionError)
    for k in ("name", "description"):
        if not isinstance(top[k], str):
            raise MissionError(f"{origin}: {k} = {top[k]!r}: expected a string")
    controller = _controller(f"{origin}: ", top.pop("controller", "pid"))
    if "initial" not in data:
        raise MissionError(f"{origin}: a mission needs an [initial] table")
    parts = {
        "initial": _dataclass_from(Initial, origin, "initial", data["initial"]),
        "current": _dataclass_from(Current, origin, "current", data.get("current", {})),
        "noise": _dataclass_from(Noise, origin, "noise", data.get("noise", {})),
        "guidance": _dataclass_from(Guidance, origin, "guidance", data.get("guidance", {})),
    }
    legs = _legs(origin, data.get("leg"), controller)
    try:
        return Mission(**top, **parts, legs=legs)
    except (MissionError, ScenarioError) as exc:
        raise MissionError(f"{origin}: {exc}") from None


def load_mission(name_or_path: str | Path) -> Mission:
    """A bundled mission by name (:data:`BUNDLED_MISSIONS`), or a mission file.

    Raises
    ------
    MissionError
        Unknown name, unreadable file, or an invalid key or value (named in the message).
    """
    text, origin, _ = named_toml(name_or_path, BUNDLED_MISSIONS, "missions", "mission", MissionError)
    return loads_mission(text, origin=origin)


def bundled_mission_text(name: str) -> str:
    """Text of a bundled mission file (to copy and edit)."""
    if name not in BUNDLED_MISSIONS:
        raise MissionError(f"bundled mission {name!r}: unknown; expected one of {list(BUNDLED_MISSIONS)}")
    return resources.files("petrel_ctrl").joinpath("data", "missions", f"{name}.toml").read_text("utf-8")
