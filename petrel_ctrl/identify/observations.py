"""Observations of the vehicle in steady motion, for identification: one TOML file.

A file is a list of cases, each a steady motion at given controls with what was measured:

    name = "paper"
    description = "..."

    [[case]]
    name = "4.3 zigzag dive"
    controls = { m0 = 0.5, lp = 0.05 }          # Table 3 units; missing controls are 0
    [case.observed]                              # value and one-sigma, SI and degrees
    pitch_deg = [27.02, 1.35]
    speed = [0.48, 0.024]

Observed quantities (:data:`QUANTITIES`): ``speed`` [m/s], ``pitch_deg``, ``roll_deg``,
``attack_deg``, ``path_angle_deg`` [deg], ``vertical_speed`` [m/s], ``turn_diameter`` [m].
Values are magnitudes (as the paper publishes them): the model's are compared as
magnitudes.  Every error names the file, the case and the key.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from ..errors import ParameterError
from ..params import parse_toml, read_toml_text
from ..signals import CONTROL_NAMES

__all__ = ["QUANTITIES", "SteadyCase", "Observations", "load_observations", "loads_observations",
           "BUNDLED_OBSERVATIONS", "ObservationError"]

#: observable quantities of a steady motion and their units
QUANTITIES: dict[str, str] = {
    "speed": "m/s", "pitch_deg": "deg", "roll_deg": "deg", "attack_deg": "deg", "path_angle_deg": "deg",
    "vertical_speed": "m/s", "turn_diameter": "m",
}
BUNDLED_OBSERVATIONS = ("paper",)


class ObservationError(ParameterError):
    """A bad observation file (a :class:`ParameterError`: the CLI prints it on one line)."""


@dataclass(frozen=True)
class SteadyCase:
    """One steady motion: controls (6,) in :data:`CONTROL_NAMES` order [Table 3 units] and
    the observed quantities, name -> (value, sigma) (magnitudes)."""

    name: str
    controls: tuple[float, ...]
    observed: tuple[tuple[str, float, float], ...]

    @property
    def quantities(self) -> tuple[str, ...]:
        return tuple(q for q, _, _ in self.observed)


@dataclass(frozen=True)
class Observations:
    """A set of steady cases (see the module docstring)."""

    name: str
    description: str
    cases: tuple[SteadyCase, ...]
    origin: str = ""

    @property
    def n_observations(self) -> int:
        return sum(len(c.observed) for c in self.cases)

    def without(self, case_name: str) -> Observations:
        return Observations(self.name, self.description, tuple(c for c in self.cases if c.name != case_name),
                            self.origin)


def _num(where: str, v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ObservationError(f"{where} = {v!r}: expected a finite number")
    return float(v)


def _case(origin: str, k: int, data: Any) -> SteadyCase:
    where = f"{origin}: case[{k}]"
    if not isinstance(data, dict):
        raise ObservationError(f"{where}: expected a table")
    unknown = sorted(set(data) - {"name", "controls", "observed"})
    if unknown:
        raise ObservationError(f"{where}: unknown keys {unknown}; expected name, controls, observed")
    name = data.get("name")
    if not isinstance(name, str) or not name:
        raise ObservationError(f"{where}.name: expected a non-empty string")
    where = f"{origin}: case '{name}'"
    ctrl = data.get("controls", {})
    if not isinstance(ctrl, dict):
        raise ObservationError(f"{where}.controls: expected a table of control values")
    bad = sorted(set(ctrl) - set(CONTROL_NAMES))
    if bad:
        raise ObservationError(f"{where}.controls: unknown {bad}; expected among {list(CONTROL_NAMES)}")
    u = tuple(_num(f"{where}.controls.{n}", ctrl[n]) if n in ctrl else 0.0 for n in CONTROL_NAMES)
    obs = data.get("observed")
    if not isinstance(obs, dict) or not obs:
        raise ObservationError(f"{where}.observed: expected a table of quantity = [value, sigma]")
    out = []
    for q, vs in obs.items():
        if q not in QUANTITIES:
            raise ObservationError(f"{where}.observed.{q}: unknown quantity; expected one of {list(QUANTITIES)}")
        if not (isinstance(vs, list) and len(vs) == 2):
            raise ObservationError(f"{where}.observed.{q} = {vs!r}: expected [value, sigma] [{QUANTITIES[q]}]")
        v, s = _num(f"{where}.observed.{q} value", vs[0]), _num(f"{where}.observed.{q} sigma", vs[1])
        if v < 0:
            raise ObservationError(f"{where}.observed.{q} value = {v}: expected a magnitude >= 0")
        if not s > 0:
            raise ObservationError(f"{where}.observed.{q} sigma = {s}: expected > 0 [{QUANTITIES[q]}]")
        out.append((q, v, s))
    return SteadyCase(name, u, tuple(out))


def loads_observations(text: str, origin: str = "<string>") -> Observations:
    """Observations from TOML text (see the module docstring)."""
    data = parse_toml(text, origin, ObservationError)
    unknown = sorted(set(data) - {"name", "description", "case"})
    if unknown:
        raise ObservationError(f"{origin}: unknown keys {unknown}; expected name, description, [[case]]")
    cases = data.get("case")
    if not isinstance(cases, list) or not cases:
        raise ObservationError(f"{origin}: no [[case]] tables; an observation file needs at least one case")
    parsed = tuple(_case(origin, k, c) for k, c in enumerate(cases))
    names = [c.name for c in parsed]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise ObservationError(f"{origin}: case names {dup} appear more than once")
    return Observations(str(data.get("name", Path(origin).stem)), str(data.get("description", "")), parsed, origin)


def load_observations(name_or_path: str | Path) -> Observations:
    """A bundled observation set by name (:data:`BUNDLED_OBSERVATIONS`) or a TOML file."""
    if str(name_or_path) in BUNDLED_OBSERVATIONS:
        ref = resources.files("petrel_ctrl") / "data" / "observations" / f"{name_or_path}.toml"
        return loads_observations(ref.read_text("utf-8"), f"{name_or_path} (bundled)")
    p = Path(name_or_path)
    if not p.exists():
        raise ObservationError(f"observations {str(name_or_path)!r}: no such file, and not a bundled set "
                               f"({', '.join(BUNDLED_OBSERVATIONS)})")
    return loads_observations(read_toml_text(p, "observation file", ObservationError), str(p))
