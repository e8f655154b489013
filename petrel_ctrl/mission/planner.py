"""Envelope maps and the mode planner: electrical energy per km over ground of steady
cruise (against speed) and steady glide (against glide angle and net buoyancy), in a
current, from the trim families; the mode and setting that minimise it.

A steady mode at horizontal speed V through the water, crabbing to hold the course through
a current, makes good ``ground_speed_along(course, c, V)`` [m/s] (:mod:`.guidance`); its
energy per km is its mean electrical power over that speed.  Cruise power is the
propeller's at the trim plus the hotel load (:func:`.energy.cruise_power`); a glide's is one
steady yo's energy over its duration (:func:`.energy.glide_yo_energy`: the pump at the
bottom of the yo band and the hotel load).  A mode that makes no way has no energy per km
(infinite: it never arrives).
"""

from __future__ import annotations

import functools
import math
from dataclasses import asdict, dataclass

import numpy as np
from scipy.optimize import brentq

from ..errors import InputError, TrimError
from ..params import Vehicle
from ..trim import trim_cruise, trim_glide
from ..validate import finite_real
from .energy import cruise_power, glide_yo_energy
from .guidance import ground_speed_along

__all__ = ["ModeOption", "Plan", "cruise_options", "glide_options", "plan", "crossover_head_current",
           "CRUISE_SPEEDS", "GLIDE_ANGLES_DEG", "GLIDE_M0"]

#: the families the planner searches (m/s; deg; kg).  Cruise from 0.8 m/s: the speeds the
#: cruise autopilots are designed and scheduled across (below it the rudders, whose force
#: goes with V^2, lose the authority the loops were tuned for), though a slower cruise
#: would cost less per km (propeller power ~ V^3 against a 2 W hotel load).
CRUISE_SPEEDS = tuple(np.round(np.arange(0.8, 2.01, 0.1), 2))
GLIDE_ANGLES_DEG = tuple(float(a) for a in range(22, 46, 2))
GLIDE_M0 = (0.3, 0.5, 0.7)


@dataclass(frozen=True)
class ModeOption:
    """One steady mode in a current: ``mode`` 'glide' or 'cruise'; ``setting`` its speed
    [m/s] (cruise) or glide angle [deg] and ``m0`` [kg] (glide); the horizontal speed through
    the water and made good over ground [m/s], its mean electrical power [W] and energy per
    km over ground [J/km] (inf when it makes no way)."""

    mode: str
    setting: float
    m0: float
    speed_water: float
    ground_speed: float
    power_W: float
    energy_per_km_J: float

    @property
    def feasible(self) -> bool:
        return math.isfinite(self.energy_per_km_J)


@dataclass(frozen=True)
class Plan:
    """The planner's answer: the best option overall and in each mode, every option, the
    current and course it was made for, and the head current above which thrust beats glide."""

    current_speed: float
    current_direction_deg: float
    heading_deg: float
    best: ModeOption | None
    best_cruise: ModeOption | None
    best_glide: ModeOption | None
    options: tuple[ModeOption, ...]
    crossover_head_current: float

    def as_dict(self) -> dict:
        return {"current_speed": self.current_speed, "current_direction_deg": self.current_direction_deg,
                "heading_deg": self.heading_deg, "crossover_head_current": self.crossover_head_current,
                "best": asdict(self.best) if self.best else None,
                "best_cruise": asdict(self.best_cruise) if self.best_cruise else None,
                "best_glide": asdict(self.best_glide) if self.best_glide else None,
                "options": [asdict(o) for o in self.options]}


def _current_ne(speed: float, direction_deg: float) -> np.ndarray:
    a = math.radians(direction_deg)
    return np.array([speed * math.cos(a), speed * math.sin(a)])


def _option(mode: str, setting: float, m0: float, v_water: float, power: float, course: float,
            current_ne: np.ndarray) -> ModeOption:
    vg = ground_speed_along(course, current_ne, v_water)
    e = power / vg * 1000.0 if vg > 1e-6 else math.inf
    return ModeOption(mode, setting, m0, v_water, vg, power, e)


@functools.lru_cache(maxsize=8)
def _cruise_family(vehicle: Vehicle, speeds: tuple[float, ...]) -> tuple[tuple[float, float], ...]:
    """(speed [m/s], electrical power [W]) of each level cruise trim."""
    out = []
    for v in speeds:
        try:
            out.append((float(v), cruise_power(trim_cruise(vehicle, float(v)))))
        except TrimError:
            continue
    return tuple(out)


@functools.lru_cache(maxsize=8)
def _glide_family(vehicle: Vehicle, angles: tuple[float, ...], m0s: tuple[float, ...], depth_top: float,
                  depth_bottom: float) -> tuple[tuple[float, float, float, float], ...]:
    """(angle [deg], m0 [kg], horizontal water speed [m/s], mean power [W]) of each steady yo."""
    out = []
    for a in angles:
        for m0 in m0s:
            try:
                dive = trim_glide(vehicle, -math.radians(a), m0=m0)
                climb = trim_glide(vehicle, math.radians(a), m0=m0)
            except TrimError:
                continue
            yo = glide_yo_energy(dive, climb, depth_top, depth_bottom)
            out.append((float(a), float(m0), yo["distance_water_m"] / yo["duration_s"],
                        yo["total_J"] / yo["duration_s"]))
    return tuple(out)


def cruise_options(vehicle: Vehicle, current_ne: np.ndarray, course: float,
                   speeds: tuple[float, ...] = CRUISE_SPEEDS) -> list[ModeOption]:
    """Steady cruise at each speed [m/s] through ``current_ne`` [m/s] on ``course`` [rad]."""
    return [_option("cruise", v, 0.0, v, p, course, current_ne) for v, p in _cruise_family(vehicle, tuple(speeds))]


def glide_options(vehicle: Vehicle, current_ne: np.ndarray, course: float, depth_top: float = 10.0,
                  depth_bottom: float = 100.0, angles_deg: tuple[float, ...] = GLIDE_ANGLES_DEG,
                  m0s: tuple[float, ...] = GLIDE_M0) -> list[ModeOption]:
    """Steady yos at each glide angle [deg] and net buoyancy [kg] between the depths [m]."""
    fam = _glide_family(vehicle, tuple(angles_deg), tuple(m0s), float(depth_top), float(depth_bottom))
    return [_option("glide", a, m0, vh, p, course, current_ne) for a, m0, vh, p in fam]


def _best(opts: list[ModeOption]) -> ModeOption | None:
    ok = [o for o in opts if o.feasible]
    return min(ok, key=lambda o: o.energy_per_km_J) if ok else None


def crossover_head_current(vehicle: Vehicle, depth_top: float = 10.0, depth_bottom: float = 100.0) -> float:
    """The head current [m/s] above which the best cruise needs less energy per km than the
    best glide (0 if cruise is better in still water; nan if glide is better up to 1 m/s)."""
    def gap(c: float) -> float:
        cur = np.array([-c, 0.0])  # course north, current toward the south
        g = _best(glide_options(vehicle, cur, 0.0, depth_top, depth_bottom))
        k = _best(cruise_options(vehicle, cur, 0.0))
        eg = g.energy_per_km_J if g else math.inf
        ek = k.energy_per_km_J if k else math.inf
        # log ratio: finite across the glide's infinite energy once it makes no way
        return math.log(min(eg, 1e30)) - math.log(min(ek, 1e30))

    if gap(0.0) >= 0:
        return 0.0
    if gap(1.0) < 0:
        return math.nan
    return float(brentq(gap, 0.0, 1.0, xtol=1e-4))


def plan(vehicle: Vehicle, current_speed: float, current_direction_deg: float, heading_deg: float, *,
         depth_top: float = 10.0, depth_bottom: float = 100.0) -> Plan:
    """The mode and setting with the least energy per km over ground on the course
    ``heading_deg`` [deg] through a current of ``current_speed`` [m/s] flowing toward
    ``current_direction_deg`` [deg, clockwise from north], gliding between the depths [m]."""
    for name, v, lo, hi in (("current_speed", current_speed, 0.0, 1.0),
                            ("current_direction_deg", current_direction_deg, -360.0, 360.0),
                            ("heading_deg", heading_deg, -360.0, 360.0),
                            ("depth_top", depth_top, 0.0, 500.0), ("depth_bottom", depth_bottom, 1.0, 500.0)):
        finite_real(name, v, lo=lo, hi=hi)
    if not depth_top < depth_bottom:
        raise InputError(f"depth_top = {depth_top} m must be < depth_bottom = {depth_bottom} m")
    cur = _current_ne(current_speed, current_direction_deg)
    course = math.radians(heading_deg)
    cruise = cruise_options(vehicle, cur, course)
    glide = glide_options(vehicle, cur, course, depth_top, depth_bottom)
    bc, bg = _best(cruise), _best(glide)
    return Plan(current_speed, current_direction_deg, heading_deg, _best(cruise + glide), bc, bg,
                tuple(cruise + glide), crossover_head_current(vehicle, depth_top, depth_bottom))
