"""Observations of the vehicle in steady motion, for identification: one TOML file.

A file is a list of cases, each a steady motion at given controls with what was measured,
and of time series (``[[series]]``: a CSV file beside it, and the channels' sigmas; see
:mod:`petrel_ctrl.identify.series`):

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
magnitudes.  A series:

    [[series]]
    name = "dive 1"
    file = "dive1.csv"                           # t, the controls, the measured channels
    sigma = { z = 0.05, theta_deg = 0.2, speed = 0.01 }

Every error names the file, the case and the key.
"""

from __future__ import annotations

import csv
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ParameterError
from ..params import check_keys, named_toml, parse_toml
from ..signals import CONTROL_NAMES
from ..validate import finite_real

__all__ = ["QUANTITIES", "SteadyCase", "Observations", "load_observations", "loads_observations",
           "BUNDLED_OBSERVATIONS", "ObservationError", "CHANNELS", "Series", "read_series_csv", "write_series_csv"]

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
    #: time series
    series: tuple[Series, ...] = ()

    @property
    def n_observations(self) -> int:
        return sum(len(c.observed) for c in self.cases)

    def without(self, case_name: str) -> Observations:
        return Observations(self.name, self.description, tuple(c for c in self.cases if c.name != case_name),
                            self.origin, self.series)


#: measurable channels of a series and their units
CHANNELS: dict[str, str] = {"z": "m", "theta_deg": "deg", "phi_deg": "deg", "psi_deg": "deg", "speed": "m/s"}


@dataclass(frozen=True)
class Series:
    """One time series: t (N+1,) [s], controls (N+1, 6) [Table 3 units, held from each
    sample to the next], channels name -> (values (N+1,), sigma)."""

    name: str
    t: np.ndarray
    controls: np.ndarray
    channels: dict[str, tuple[np.ndarray, float]]

    def __post_init__(self) -> None:
        n = len(self.t)
        if n < 3 or np.any(np.diff(self.t) <= 0) or not np.allclose(np.diff(self.t), self.t[1] - self.t[0], rtol=1e-6):
            raise ObservationError(f"series '{self.name}': t must be at least 3 evenly spaced increasing samples")
        if self.controls.shape != (n, 6) or not np.all(np.isfinite(self.controls)):
            raise ObservationError(f"series '{self.name}': controls must be finite, shape ({n}, 6)")
        if not self.channels:
            raise ObservationError(f"series '{self.name}': no measured channel; expected some of {list(CHANNELS)}")
        for c, (y, s) in self.channels.items():
            if c not in CHANNELS:
                raise ObservationError(f"series '{self.name}': unknown channel {c!r}; expected {list(CHANNELS)}")
            if len(y) != n or not np.all(np.isfinite(y)):
                raise ObservationError(f"series '{self.name}': channel {c} must have {n} finite values")
            if not s > 0:
                raise ObservationError(f"series '{self.name}': sigma of {c} = {s}: expected > 0 [{CHANNELS[c]}]")

    @property
    def dt(self) -> float:
        return float(self.t[1] - self.t[0])


def read_series_csv(path: Path, name: str, sigma: Mapping[str, float]) -> Series:
    """A series from a CSV file with a header: ``t``, any of the six controls (missing: 0),
    and the measured channels named in ``sigma`` (channel -> one-sigma)."""
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = list(csv.DictReader(fh))
    except OSError as exc:
        raise ObservationError(f"series '{name}': {path} cannot be read: {exc.strerror}") from None
    if not rows or "t" not in rows[0]:
        raise ObservationError(f"series '{name}': {path} needs a header with a 't' column and at least one row")

    def col(c: str) -> np.ndarray:
        try:
            return np.array([float(r[c]) for r in rows])
        except (KeyError, TypeError, ValueError):
            raise ObservationError(f"series '{name}': {path}: column {c!r} missing or not numeric") from None
    unknown = sorted(set(sigma) - set(CHANNELS))
    if unknown:
        raise ObservationError(f"series '{name}': sigma for unknown channels {unknown}; expected {list(CHANNELS)}")
    u = np.column_stack([col(c) if c in rows[0] else np.zeros(len(rows)) for c in CONTROL_NAMES])
    return Series(name, col("t"), u, {c: (col(c), float(s)) for c, s in sigma.items()})


def write_series_csv(series: Series, path: Path) -> Path:
    """Write a series as :func:`read_series_csv` reads it."""
    cols = ["t", *CONTROL_NAMES, *series.channels]
    data = np.column_stack([series.t, series.controls, *[y for y, _ in series.channels.values()]])
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        w.writerows([[f"{v:.10g}" for v in row] for row in data])
    return path


def _num(where: str, v: Any) -> float:
    return finite_real(where, v, error=ObservationError)


def _case(origin: str, k: int, data: Any) -> SteadyCase:
    where = f"{origin}: case[{k}]"
    check_keys(origin, f"case {k}", data, {"name", "controls", "observed"}, {"name", "observed"}, ObservationError)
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


def _series(origin: str, k: int, data: Any, base: Path | None) -> Series:
    where = f"{origin}: series[{k}]"
    check_keys(origin, f"series {k}", data, {"name", "file", "sigma"}, set(), ObservationError)
    name, file, sigma = data.get("name"), data.get("file"), data.get("sigma")
    if not isinstance(name, str) or not name or not isinstance(file, str) or not isinstance(sigma, dict) or not sigma:
        raise ObservationError(f"{where}: expected name (text), file (a CSV path) and sigma (a table of channels)")
    if base is None:
        raise ObservationError(f"{where}: a series file needs an observation file on disk (its CSV is beside it)")
    return read_series_csv(base / file, name, {c: _num(f"{where}.sigma.{c}", v) for c, v in sigma.items()})


def loads_observations(text: str, origin: str = "<string>", base: Path | None = None) -> Observations:
    """Observations from TOML text (see the module docstring); ``base``: the folder series
    files are read from."""
    data = parse_toml(text, origin, ObservationError)
    check_keys(origin, "top level", data, {"name", "description", "case", "series"}, set(), ObservationError)
    cases = data.get("case", [])
    series = data.get("series", [])
    if not isinstance(cases, list) or not isinstance(series, list) or not (cases or series):
        raise ObservationError(f"{origin}: no [[case]] or [[series]] tables; an observation file needs at least one")
    parsed = tuple(_case(origin, k, c) for k, c in enumerate(cases))
    parsed_series = tuple(_series(origin, k, s, base) for k, s in enumerate(series))
    names = [c.name for c in parsed]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise ObservationError(f"{origin}: case names {dup} appear more than once")
    return Observations(str(data.get("name", Path(origin).stem)), str(data.get("description", "")), parsed, origin,
                        parsed_series)


def load_observations(name_or_path: str | Path) -> Observations:
    """A bundled observation set by name (:data:`BUNDLED_OBSERVATIONS`) or a TOML file."""
    text, origin, folder = named_toml(name_or_path, BUNDLED_OBSERVATIONS, "observations", "observation set",
                                      ObservationError)
    return loads_observations(text, origin, folder)
