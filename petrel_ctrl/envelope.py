"""The envelope the reports sweep: named trim families, each trimmed on its own.

A family that cannot be trimmed at all (no equilibrium for any of its values) is recorded
as failed with the solver's reason; the others are still returned, so a report on a vehicle
that has lost one kind of motion still analyses the rest and says what is missing.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .errors import TrimError
from .params import Vehicle
from .trim import Family, family

__all__ = ["FamilySpec", "FamilyFailure", "Envelope", "ENVELOPE", "trim_envelope"]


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
