"""The envelope the reports sweep: named trim families, each trimmed on its own.

A family that cannot be trimmed at all (no equilibrium for any of its values) is recorded
as failed with the solver's reason; the others are still returned, so a report on a vehicle
that has lost one kind of motion still analyses the rest and says what is missing.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .errors import TrimError
from .params import Vehicle
from .signals import CONTROL_NAMES, CONTROL_UNITS
from .trim import Family, TrimPoint, family, solve

__all__ = ["FamilySpec", "FamilyFailure", "Envelope", "ENVELOPE", "trim_envelope", "Edge", "find_edge",
           "explain_trim_failure", "limits_text"]


@dataclass(frozen=True, kw_only=True)
class FamilySpec:
    """One family of the envelope: ``family(vehicle, kind, sweep, values(quick), **fixed)``.

    ``mode`` is the operating mode whose inputs and design channels apply ('cruise' or
    'glide'); ``values`` gives the swept values (SI, radians) for a full or a quick sweep.
    """

    name: str
    kind: str
    sweep: str
    mode: str
    values: Callable[[bool], np.ndarray]
    fixed: tuple[tuple[str, float], ...] = ()
    description: str = ""


@dataclass(frozen=True)
class FamilyFailure:
    """A family of the envelope with no trim point, and why."""

    name: str
    spec: FamilySpec
    reason: str


@dataclass(frozen=True)
class Envelope:
    """The trimmed families and the ones that failed, in :data:`ENVELOPE` order."""

    families: dict[str, Family]
    failed: dict[str, FamilyFailure]

    @property
    def complete(self) -> bool:
        """True when every family of the envelope has at least one trim point."""
        return not self.failed

    @property
    def n_points(self) -> int:
        return sum(len(f.points) for f in self.families.values())


def _lin(a: float, b: float, full: int, quick: int) -> Callable[[bool], np.ndarray]:
    return lambda q: np.linspace(a, b, quick if q else full)


def _geom(a: float, b: float, full: int, quick: int) -> Callable[[bool], np.ndarray]:
    return lambda q: np.geomspace(a, b, quick if q else full)


def _angles_deg(a: float, b: float, full: int, quick: int) -> Callable[[bool], np.ndarray]:
    return lambda q: np.radians(np.linspace(a, b, quick if q else full))


#: The envelope of the reports.  The glide families sweep 10-60 deg although no steady glide
#: is shallower than ~21 deg with Table 2 (docs/model.md sec. 11): the shallow end is
#: reported as skipped, which is itself a finding the report shows.
ENVELOPE: tuple[FamilySpec, ...] = (
    FamilySpec(name="cruise", kind="cruise", sweep="speed", mode="cruise", values=_lin(0.5, 2.0, 31, 5),
               description="level cruise, speed 0.5-2.0 m/s, neutral ballast"),
    FamilySpec(name="cruise heavy", kind="cruise", sweep="speed", mode="cruise",
               values=_lin(0.5, 2.0, 31, 5), fixed=(("m0", 0.3),),
               description="level cruise 0.3 kg heavy (a ballast error the rudders must carry)"),
    FamilySpec(name="glide down", kind="glide", sweep="path_angle", mode="glide",
               values=lambda q: -_angles_deg(10, 60, 26, 6)(q), fixed=(("m0", 0.5),),
               description="straight dives at |m0| = 0.5 kg, path angle 10-60 deg"),
    FamilySpec(name="glide up", kind="glide", sweep="path_angle", mode="glide",
               values=_angles_deg(10, 60, 26, 6), fixed=(("m0", 0.5),),
               description="straight climbs at |m0| = 0.5 kg, path angle 10-60 deg"),
    FamilySpec(name="turn", kind="turn", sweep="radius", mode="cruise", values=_geom(100, 5, 31, 5),
               fixed=(("n", 13.3),), description="level turns at n = 13.3 rev/s, radius 100 m down to 5 m"),
    FamilySpec(name="spiral", kind="spiral", sweep="radius", mode="glide", values=_geom(2000, 100, 31, 5),
               fixed=(("m0", 0.5), ("lp", 0.01)),
               description="glide spirals at m0 = 0.5 kg, lp = 0.01 m, radius 2 km down to 100 m"),
)


def trim_envelope(vehicle: Vehicle, *, quick: bool = False,
                  specs: tuple[FamilySpec, ...] = ENVELOPE) -> Envelope:
    """Trim every family of ``specs`` (fewer points with ``quick``), each on its own.

    A family with no trim point is listed in ``failed`` with the solver's reason; it never
    takes the other families with it.
    """
    families: dict[str, Family] = {}
    failed: dict[str, FamilyFailure] = {}
    for spec in specs:
        try:
            families[spec.name] = family(vehicle, spec.kind, spec.sweep, spec.values(quick), **dict(spec.fixed))
        except TrimError as exc:
            failed[spec.name] = FamilyFailure(spec.name, spec, str(exc))
    return Envelope(families, failed)


# --- the edge of the envelope, in physical words --------------------------------------------


@dataclass(frozen=True)
class Edge:
    """Where a trim kind stops existing along one spec value.

    ``value`` is the last value (SI, radians) with an equilibrium, found by bisection to
    ``tol`` from ``good`` towards the value that failed; ``point`` is its trim, whose active
    limits say which control ran out (none: the motion itself ends, e.g. a lift-to-drag
    limit).
    """

    key: str
    value: float
    point: TrimPoint


def find_edge(vehicle: Vehicle, kind: str, spec: Mapping[str, Any], key: str, good: float,
              tol: float, iterations: int = 40) -> Edge | None:
    """Bisect ``spec[key]`` between the failing value and ``good`` (which must trim).

    Returns None when ``good`` does not trim either (then the edge is not along ``key``).
    """
    def at(v: float) -> TrimPoint | None:
        try:
            return solve(vehicle, kind, **{**spec, key: v})
        except TrimError:
            return None

    ok = at(good)
    if ok is None:
        return None
    lo, hi = good, float(spec[key])
    for _ in range(iterations):
        if abs(hi - lo) <= tol:
            break
        mid = 0.5 * (lo + hi)
        tp = at(mid)
        if tp is None:
            hi = mid
        else:
            lo, ok = mid, tp
    return Edge(key, lo, ok)


def limits_text(tp: TrimPoint) -> str:
    """Which controls the edge point has at (within 5 % of the range of) a Table 3 limit."""
    near = []
    for name, unit, val, lo, hi in zip(CONTROL_NAMES, CONTROL_UNITS, tp.u, tp.vehicle.limits.lower,
                                       tp.vehicle.limits.upper):
        if min(val - lo, hi - val) <= 0.05 * (hi - lo):
            show = (lambda x: f"{math.degrees(x):.3g} deg") if unit == "rad" else (lambda x: f"{x:.3g} {unit}")
            near.append(f"{name} = {show(val)}, limit {show(hi if hi - val < val - lo else lo)}")
    return (f"{'; '.join(near)}" if near else "no control at a limit: the steady motion itself ends there")


def explain_trim_failure(vehicle: Vehicle, kind: str, spec: Mapping[str, Any]) -> str | None:
    """A physical explanation of why ``solve(vehicle, kind, **spec)`` found no equilibrium:
    the envelope edge along the spec value that was asked for, and the nearest spec that
    trims; None when the failure is not at an edge this function knows.

    Glides: the shallowest path angle (no steady glide is shallower than about
    2 sqrt(|X0| / Z_alpha), the lift-to-drag limit of docs/model.md sec. 11) or the steepest;
    cruise: the fastest and slowest speeds; turns and spirals: the tightest radius.
    """
    spec = dict(spec)
    deg = math.degrees
    if kind == "glide" and "path_angle" in spec:
        req = spec["path_angle"]
        good = math.copysign(math.radians(30.0), req)
        e = find_edge(vehicle, kind, spec, "path_angle", good, math.radians(0.05))
        if e is None:
            return None
        side = "shallowest" if abs(req) < abs(good) else "steepest"
        what = f"|m0| = {abs(spec['m0']):g} kg" if "m0" in spec else f"speed {spec.get('speed', 0):g} m/s"
        why = ("its lift-to-drag limit: no steady glide is shallower than about "
               f"2 sqrt(|X0| / Z_alpha) = {deg(2 * math.sqrt(abs(vehicle.viscous.X0) / vehicle.viscous.Z_alpha)):.3g} deg"
               if side == "shallowest" else limits_text(e.point))
        return (f"the {side} steady {'dive' if req < 0 else 'climb'} of this model at {what} has a path angle "
                f"of about {deg(e.value):.3g} deg ({why}); {deg(req):.3g} deg is beyond it. Nearest feasible: "
                f"path angle {deg(e.value):.3g} deg, speed {e.point.outputs['speed']:.3g} m/s, "
                f"lp {e.point.u[1]:.3g} m")
    if kind == "cruise" and "speed" in spec:
        req = spec["speed"]
        e = find_edge(vehicle, kind, spec, "speed", 1.5, 1e-3)
        if e is None:
            return None
        side = "fastest" if req > 1.5 else "slowest"
        return (f"the {side} level cruise of this model{' with m0 = %g kg' % spec['m0'] if spec.get('m0') else ''} "
                f"is about {e.value:.3g} m/s ({limits_text(e.point)}); {req:.3g} m/s is beyond it. "
                f"Nearest feasible: speed {e.value:.3g} m/s at n = {e.point.u[3]:.3g} rev/s")
    if kind in ("spiral", "turn") and "radius" in spec:
        req = spec["radius"]
        good = math.copysign(500.0 if kind == "spiral" else 50.0, req)
        if abs(req) > abs(good):
            return None
        e = find_edge(vehicle, kind, spec, "radius", good, 0.5)
        if e is None:
            return None
        ctrl = {"spiral": "gamma_r", "turn": "delta_v"}[kind]
        k = ("m0", "lp", "gamma_r", "n", "delta_h", "delta_v").index(ctrl)
        given = ", ".join(f"{n} = {v:g}" for n, v in spec.items() if n != "radius")
        return (f"the tightest steady {kind} of this model at {given} has a radius of about {abs(e.value):.4g} m "
                f"({limits_text(e.point)}); {abs(req):.4g} m is tighter. Nearest feasible: radius "
                f"{abs(e.value):.4g} m with {ctrl} = {deg(e.point.u[k]):.3g} deg")
    return None
