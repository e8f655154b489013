"""Vehicle parameter sets: frozen dataclasses loaded from TOML and validated.

A parameter file holds the paper's Tables 1-3 and the model readings of docs/model.md
(sec. 10) as ``{value, unit, source}`` entries.  :func:`load` rejects unknown and missing
keys, wrong units, non-finite numbers, non-positive masses, inertias, lengths and areas,
limits with ``min > max`` and unknown model readings, naming the key, its value and what
was expected.  The same checks run in ``__post_init__``, so a set varied with
:func:`dataclasses.replace` is validated too.

Units are SI (kg, m, s, rad) except the propeller speed, in rev/s as in Table 3.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from .errors import ParameterError
from .signals import CONTROL_NAMES, CONTROL_UNITS

__all__ = [
    "Environment",
    "MassProperties",
    "Geometry",
    "AddedMass",
    "Propeller",
    "Viscous",
    "ModelReadings",
    "ControlLimits",
    "ActuatorDynamics",
    "ParameterSource",
    "Vehicle",
    "load",
    "bundled",
    "BUNDLED_SETS",
]

#: Parameter sets shipped in ``petrel_ctrl/data`` (name -> file).
BUNDLED_SETS = {"petrel": "petrel.toml", "petrel_turn_calibrated": "petrel_turn_calibrated.toml"}


def _spec(unit: str, check: str = "finite") -> Any:
    """Field carrying the TOML unit string and the check applied to its value."""
    return field(metadata={"unit": unit, "check": check})


def _validate_fields(obj: Any, section: str) -> None:
    for f in dataclasses.fields(obj):
        check = f.metadata.get("check")
        if check is None:
            continue
        value = getattr(obj, f.name)
        values = value if isinstance(value, tuple) else (value,)
        key = f"{section}.{f.name}"
        for v in values:
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise ParameterError(f"{key} = {value!r}: expected a number")
            if not math.isfinite(v):
                raise ParameterError(f"{key} = {value!r}: expected a finite number")
            if check == "positive" and not v > 0.0:
                raise ParameterError(f"{key} = {value!r}: expected a value > 0")
            if check == "nonnegative" and not v >= 0.0:
                raise ParameterError(f"{key} = {value!r}: expected a value >= 0")


@dataclass(frozen=True, kw_only=True)
class Environment:
    """Water density and gravity (docs/model.md sec. 9); g = 0 is allowed (zero-gravity checks)."""

    rho: float = _spec("kg/m^3", "positive")
    g: float = _spec("m/s^2", "nonnegative")

    def __post_init__(self) -> None:
        _validate_fields(self, "environment")


@dataclass(frozen=True, kw_only=True)
class MassProperties:
    """Masses [kg], positions along body axes [m] and own inertias [kg m^2] (Table 1).

    ``J_*`` are principal moments about each body's own centre of mass in body axes.
    """

    m_h: float = _spec("kg", "positive")
    m_w: float = _spec("kg", "positive")
    m_p: float = _spec("kg", "positive")
    m_r: float = _spec("kg", "positive")
    m_displaced: float = _spec("kg", "positive")
    l_b: float = _spec("m")
    lp0: float = _spec("m")
    l_rx: float = _spec("m")
    l_rr: float = _spec("m", "positive")
    z_w: float = _spec("m")
    J_h: tuple[float, float, float] = _spec("kg m^2", "positive")
    J_w: tuple[float, float, float] = _spec("kg m^2", "positive")
    J_p: tuple[float, float, float] = _spec("kg m^2", "positive")
    J_r: tuple[float, float, float] = _spec("kg m^2", "positive")

    def __post_init__(self) -> None:
        _validate_fields(self, "mass")
        for name in ("J_h", "J_w", "J_p", "J_r"):
            if len(getattr(self, name)) != 3:
                raise ParameterError(
                    f"inertia.{name} = {getattr(self, name)!r}: expected 3 principal moments"
                )

    @property
    def m_fixed(self) -> float:
        """Vehicle mass without ballast, m_h + m_w + m_p + m_r [kg] (eq. 9)."""
        return self.m_h + self.m_w + self.m_p + self.m_r

    @property
    def x_w(self) -> float:
        """x of the bottom-heavy mass [m]: puts r_G on k3 at neutral controls (docs/model.md sec. 3)."""
        return -(self.m_p * self.lp0 + self.m_r * self.l_rx) / self.m_w


@dataclass(frozen=True, kw_only=True)
class Geometry:
    """Characteristic length and area of the hull, propeller diameter (Table 1)."""

    l: float = _spec("m", "positive")
    A: float = _spec("m^2", "positive")
    D: float = _spec("m", "positive")

    def __post_init__(self) -> None:
        _validate_fields(self, "geometry")


@dataclass(frozen=True, kw_only=True)
class AddedMass:
    """Added-mass entries of Table 2 (positive-definite convention, docs/model.md sec. 5)."""

    l11: float = _spec("kg", "positive")
    l22: float = _spec("kg", "positive")
    l33: float = _spec("kg", "positive")
    l44: float = _spec("kg m^2", "positive")
    l55: float = _spec("kg m^2", "positive")
    l66: float = _spec("kg m^2", "positive")
    l26: float = _spec("kg m")
    l35: float = _spec("kg m")

    def __post_init__(self) -> None:
        _validate_fields(self, "added_mass")


@dataclass(frozen=True, kw_only=True)
class Propeller:
    """Thrust and torque coefficients of eq. (11)."""

    C_F: float = _spec("1", "positive")
    C_T: float = _spec("1")

    def __post_init__(self) -> None:
        _validate_fields(self, "propeller")


@dataclass(frozen=True, kw_only=True)
class Viscous:
    """Linear viscous derivatives of Table 2 (eq. 19; per rad, rates nondimensional)."""

    X0: float = _spec("1")
    Y_beta: float = _spec("1/rad")
    Y_dv: float = _spec("1/rad")
    Y_p: float = _spec("1")
    Y_r: float = _spec("1")
    Z_alpha: float = _spec("1/rad")
    Z_dh: float = _spec("1/rad")
    Z_q: float = _spec("1")
    K_beta: float = _spec("1/rad")
    K_dv: float = _spec("1/rad")
    K_p: float = _spec("1")
    K_r: float = _spec("1")
    M_alpha: float = _spec("1/rad")
    M_dh: float = _spec("1/rad")
    M_q: float = _spec("1")
    N_beta: float = _spec("1/rad")
    N_dv: float = _spec("1/rad")
    N_p: float = _spec("1")
    N_r: float = _spec("1")

    def __post_init__(self) -> None:
        _validate_fields(self, "viscous")


_READING_CHOICES: dict[str, tuple[Any, ...]] = {
    "am_coriolis": ("none", "no_munk", "full"),
    "am_offdiag": ("entries", "derivatives", "drop"),
    "am_axes": ("standard", "swapped"),
    "rate_nd": (0.5, 1.0),
    "moment_len": ("l", "none"),
    "force_frame": ("body", "wind"),
    "y_sign": (-1, 1),
    "z_sign": (-1, 1),
    "roll_unit": ("r", "p+r"),
    "roll_inertia_rotates": (True, False),
    "prop_torque_sign": (-1, 1),
}


@dataclass(frozen=True, kw_only=True)
class ModelReadings:
    """Readings of the garbled equations (docs/model.md sec. 10), selectable per parameter set.

    Attributes
    ----------
    am_coriolis : {'none', 'no_munk', 'full'}
        A5. ``none``: eq. (20) literal, only -M_A nu6_dot. ``no_munk``: plus the Kirchhoff
        added-mass Coriolis terms without the Munk moment. ``full``: Kirchhoff (Fossen).
    am_offdiag : {'entries', 'derivatives', 'drop'}
        A6. l26, l35 as matrix entries, as derivatives (both flip sign), or dropped.
    am_axes : {'standard', 'swapped'}
        A7. Table 2 read in NED labels or in y-up labels (l22<->l33, l55<->l66, l26<->-l35).
    rate_nd : {0.5, 1.0}
        A2. Nondimensional rate p' = p l rate_nd / V.
    moment_len : {'l', 'none'}
        A3. Moments q A l C or q A C.
    force_frame : {'body', 'wind'}
        A4. Eq. (19) components in body axes, or wind axes rotated by R_BW.
    y_sign, z_sign : {-1, 1}
        A1. Sign applied to the Table 2 Y and Z rows.
    rudder_factor : float
        Scale of the vertical-rudder derivatives (e.g. 0.5 with one rudder out of water).
    roll_unit : {'r', 'p+r'}
        A14. The roll mass alone swings on l_rr, or the pitch battery with it.
    roll_inertia_rotates : bool
        Rotate the swinging masses' own inertia by Rx(gamma_r).
    prop_torque_sign : {-1, 1}
        A16. Sign of the propeller reaction torque about k1.
    """

    am_coriolis: str
    am_offdiag: str
    am_axes: str
    rate_nd: float
    moment_len: str
    force_frame: str
    y_sign: int
    z_sign: int
    rudder_factor: float
    roll_unit: str
    roll_inertia_rotates: bool
    prop_torque_sign: int

    def __post_init__(self) -> None:
        for key, choices in _READING_CHOICES.items():
            value = getattr(self, key)
            # bool is an int in Python: keep True from passing as the sign 1.
            ok = any(type(value) is type(c) and value == c for c in choices) or (
                isinstance(choices[0], float) and type(value) is int and value in choices
            )
            if not ok:
                raise ParameterError(
                    f"model.{key} = {value!r}: unknown model reading; expected one of {list(choices)}"
                )
        rf = self.rudder_factor
        if isinstance(rf, bool) or not isinstance(rf, (int, float)) or not (0.0 <= rf <= 2.0):
            raise ParameterError(
                f"model.rudder_factor = {rf!r}: expected a number in [0, 2]"
            )


@dataclass(frozen=True, kw_only=True)
class ControlLimits:
    """Table 3 ranges of the six controls, in :data:`CONTROL_NAMES` order."""

    lower: tuple[float, ...]
    upper: tuple[float, ...]

    def __post_init__(self) -> None:
        for i, name in enumerate(CONTROL_NAMES):
            lo, hi = self.lower[i], self.upper[i]
            if not (math.isfinite(lo) and math.isfinite(hi)):
                raise ParameterError(f"limits.{name} = [{lo}, {hi}]: expected finite limits")
            if lo > hi:
                raise ParameterError(
                    f"limits.{name}: min = {lo} > max = {hi}; expected min <= max"
                )

    def bounds(self, name: str) -> tuple[float, float]:
        """(min, max) of control ``name`` in its unit."""
        i = CONTROL_NAMES.index(name)
        return self.lower[i], self.upper[i]


@dataclass(frozen=True, kw_only=True)
class ActuatorDynamics:
    """First-order, rate-limited actuators: time constants [s], rate limits [unit/s]."""

    tau: tuple[float, ...]
    rate: tuple[float, ...]

    def __post_init__(self) -> None:
        for i, name in enumerate(CONTROL_NAMES):
            for what, v in (("tau", self.tau[i]), ("rate", self.rate[i])):
                if not (math.isfinite(v) and v > 0.0):
                    raise ParameterError(f"actuators.{name}.{what} = {v!r}: expected a value > 0")


@dataclass(frozen=True, kw_only=True)
class ParameterSource:
    """Where one value came from; ``targets`` lists results it was fitted to, if any."""

    key: str
    unit: str
    source: str
    identified: bool = False
    targets: tuple[str, ...] = ()


@dataclass(frozen=True, kw_only=True)
class Vehicle:
    """A complete, validated PETREL parameter set.

    Vary it with :func:`dataclasses.replace`, e.g.
    ``replace(v, model=replace(v.model, am_coriolis="full"))``; the parts re-validate.
    """

    name: str
    reading: str
    description: str
    environment: Environment
    mass: MassProperties
    geometry: Geometry
    added_mass: AddedMass
    propeller: Propeller
    viscous: Viscous
    model: ModelReadings
    limits: ControlLimits
    actuators: ActuatorDynamics
    reading_targets: tuple[str, ...] = ()
    sources: tuple[ParameterSource, ...] = ()

    def calibration_targets(self) -> frozenset[str]:
        """Published results ("<case>/<quantity>") this set was fitted or chosen to match."""
        fitted = {t for s in self.sources if s.identified for t in s.targets}
        return frozenset(fitted | set(self.reading_targets))

    def source_of(self, key: str) -> ParameterSource:
        """Provenance of ``key`` ("section.name")."""
        for s in self.sources:
            if s.key == key:
                return s
        raise KeyError(key)


# --- loading -----------------------------------------------------------------------------

_VALUE_SECTIONS: dict[str, type] = {
    "environment": Environment,
    "mass": MassProperties,
    "inertia": MassProperties,
    "geometry": Geometry,
    "added_mass": AddedMass,
    "propeller": Propeller,
    "viscous": Viscous,
}
_INERTIA_KEYS = ("J_h", "J_w", "J_p", "J_r")
_TOP_KEYS = {"name", "reading", "description", "reading_targets", "model", "limits", "actuators"}


def _section_keys(section: str) -> dict[str, str]:
    """Expected keys of a value section -> unit string."""
    cls = _VALUE_SECTIONS[section]
    keys = {f.name: f.metadata["unit"] for f in dataclasses.fields(cls)}
    if section == "mass":
        return {k: u for k, u in keys.items() if k not in _INERTIA_KEYS}
    if section == "inertia":
        return {k: u for k, u in keys.items() if k in _INERTIA_KEYS}
    return keys


def _expect_keys(where: str, table: Any, required: set[str], optional: set[str] = set()) -> None:
    if not isinstance(table, dict):
        raise ParameterError(f"{where} = {table!r}: expected a table")
    unknown = sorted(set(table) - required - optional)
    if unknown:
        raise ParameterError(
            f"{where}: unknown key(s) {unknown}; expected {sorted(required | optional)}"
        )
    missing = sorted(required - set(table))
    if missing:
        raise ParameterError(f"{where}: missing key(s) {missing}")


def _number(where: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(f"{where} = {value!r}: expected a number")
    if not math.isfinite(value):
        raise ParameterError(f"{where} = {value!r}: expected a finite number")
    return float(value)


def _source(where: str, entry: dict[str, Any], unit: str) -> ParameterSource:
    if entry["unit"] != unit:
        raise ParameterError(f"{where}.unit = {entry['unit']!r}: expected {unit!r}")
    targets = entry.get("targets", [])
    if not isinstance(targets, list) or not all(isinstance(t, str) for t in targets):
        raise ParameterError(f"{where}.targets = {targets!r}: expected a list of strings")
    identified = entry.get("identified", False)
    if not isinstance(identified, bool):
        raise ParameterError(f"{where}.identified = {identified!r}: expected true or false")
    return ParameterSource(
        key=where, unit=unit, source=str(entry["source"]), identified=identified,
        targets=tuple(targets),
    )


def _build(data: dict[str, Any], origin: str) -> Vehicle:
    _expect_keys(origin, data, _TOP_KEYS | set(_VALUE_SECTIONS))
    sources: list[ParameterSource] = []
    values: dict[str, dict[str, Any]] = {}
    for section in _VALUE_SECTIONS:
        expected = _section_keys(section)
        table = data[section]
        _expect_keys(section, table, set(expected))
        values[section] = {}
        for key, unit in expected.items():
            where = f"{section}.{key}"
            entry = table[key]
            _expect_keys(where, entry, {"value", "unit", "source"}, {"identified", "targets"})
            raw = entry["value"]
            if key in _INERTIA_KEYS:
                if not isinstance(raw, list) or len(raw) != 3:
                    raise ParameterError(f"{where}.value = {raw!r}: expected 3 principal moments")
                val: Any = tuple(_number(f"{where}.value", v) for v in raw)
            else:
                val = _number(f"{where}.value", raw)
            values[section][key] = val
            sources.append(_source(where, entry, unit))

    lower, upper, tau, rate = [], [], [], []
    _expect_keys("limits", data["limits"], set(CONTROL_NAMES))
    _expect_keys("actuators", data["actuators"], set(CONTROL_NAMES))
    for name, unit in zip(CONTROL_NAMES, CONTROL_UNITS):
        lim = data["limits"][name]
        _expect_keys(f"limits.{name}", lim, {"min", "max", "unit", "source"})
        lower.append(_number(f"limits.{name}.min", lim["min"]))
        upper.append(_number(f"limits.{name}.max", lim["max"]))
        sources.append(_source(f"limits.{name}", lim, unit))
        act = data["actuators"][name]
        _expect_keys(f"actuators.{name}", act, {"tau", "rate", "unit", "source"})
        tau.append(_number(f"actuators.{name}.tau", act["tau"]))
        rate.append(_number(f"actuators.{name}.rate", act["rate"]))
        sources.append(_source(f"actuators.{name}", act, unit))

    reading_fields = {f.name for f in dataclasses.fields(ModelReadings)}
    _expect_keys("model", data["model"], reading_fields)
    targets = data["reading_targets"]
    if not isinstance(targets, list) or not all(isinstance(t, str) for t in targets):
        raise ParameterError(f"reading_targets = {targets!r}: expected a list of strings")

    return Vehicle(
        name=str(data["name"]),
        reading=str(data["reading"]),
        description=str(data["description"]),
        environment=Environment(**values["environment"]),
        mass=MassProperties(**values["mass"], **values["inertia"]),
        geometry=Geometry(**values["geometry"]),
        added_mass=AddedMass(**values["added_mass"]),
        propeller=Propeller(**values["propeller"]),
        viscous=Viscous(**values["viscous"]),
        model=ModelReadings(**data["model"]),
        limits=ControlLimits(lower=tuple(lower), upper=tuple(upper)),
        actuators=ActuatorDynamics(tau=tuple(tau), rate=tuple(rate)),
        reading_targets=tuple(targets),
        sources=tuple(sources),
    )


def load(path: str | Path | None = None) -> Vehicle:
    """Load and validate a parameter file.

    Parameters
    ----------
    path : str or Path, optional
        A TOML file in the layout of ``petrel_ctrl/data/petrel.toml``. ``None`` loads the
        bundled PETREL set (reading R1).

    Returns
    -------
    Vehicle

    Raises
    ------
    ParameterError
        The file is missing, is not TOML, or a key is unknown, missing or out of range;
        the message names the key, the value and what was expected.
    """
    if path is None:
        return bundled("petrel")
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise ParameterError(f"parameter file {str(p)!r} cannot be read: {exc.strerror}") from None
    return loads(text, origin=str(p))


def loads(text: str, origin: str = "<string>") -> Vehicle:
    """Parse and validate parameter-file text (see :func:`load`)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{origin}: not valid TOML: {exc}") from None
    try:
        return _build(data, origin)
    except ParameterError as exc:
        raise ParameterError(f"{origin}: {exc}") from None


def bundled(name: str = "petrel") -> Vehicle:
    """One of the parameter sets shipped with the package (see :data:`BUNDLED_SETS`)."""
    if name not in BUNDLED_SETS:
        raise ParameterError(f"bundled set {name!r}: unknown; expected one of {sorted(BUNDLED_SETS)}")
    text = resources.files("petrel_ctrl").joinpath("data", BUNDLED_SETS[name]).read_text("utf-8")
    return loads(text, origin=f"bundled:{BUNDLED_SETS[name]}")


def bundled_text(name: str = "petrel") -> str:
    """Text of a bundled parameter file, e.g. to copy and edit."""
    return resources.files("petrel_ctrl").joinpath("data", BUNDLED_SETS[name]).read_text("utf-8")
