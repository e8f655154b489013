"""Vehicle parameter sets: frozen dataclasses loaded from TOML and validated.

A parameter file holds the paper's Tables 1-3 and the model readings of docs/model.md
(sec. 10) as ``{value, unit, source}`` entries.  :func:`load` rejects unknown and missing
keys, wrong units, non-finite numbers, non-positive masses, inertias, lengths and areas,
limits with ``min > max`` and unknown model readings, naming the key, its value and what
was expected.  The same checks run in ``__post_init__``, so a set varied with
:func:`dataclasses.replace` is validated too.

Units are SI (kg, m, s, rad) except the propeller speed, in rev/s as in Table 3.

Submodules: :mod:`.fields` (the validation mechanism shared with scenario files: ranged
fields, number checks, TOML text), :mod:`.vehicle` (the parameter tables and
:class:`Vehicle`), :mod:`.loading` (file layout, :func:`load`, the bundled sets).
"""

from __future__ import annotations

from .fields import bundled_names, check_keys, check_number, named_toml, parse_toml, ranged, read_toml_text, validate_fields
from .loading import BUNDLED_SETS, bundled, bundled_text, load, loads
from .vehicle import (
    ActuatorDynamics,
    AddedMass,
    ControlLimits,
    Energy,
    Environment,
    Geometry,
    MassProperties,
    ModelReadings,
    ParameterSource,
    Propeller,
    Vehicle,
    Viscous,
)

__all__ = [
    "Environment", "MassProperties", "Geometry", "AddedMass", "Propeller", "Viscous",
    "ModelReadings", "ControlLimits", "ActuatorDynamics", "Energy", "ParameterSource", "Vehicle",
    "load", "bundled", "BUNDLED_SETS", "read_toml_text", "named_toml", "check_keys", "parse_toml", "ranged",
    "validate_fields", "check_number", "loads", "bundled_text", "bundled_names"
]
