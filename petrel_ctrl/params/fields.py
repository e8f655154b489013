"""Validated fields and TOML text: the mechanism shared by parameter and scenario files.

A field declared with :func:`ranged` carries its unit and valid interval; :func:`validate_fields`
checks a dataclass's fields against them (called from ``__post_init__``, so
:func:`dataclasses.replace` is checked too), naming the key, its value and the valid range."""

from __future__ import annotations

import dataclasses
import math
import tomllib
from collections.abc import Sequence
from dataclasses import field
from importlib import resources
from pathlib import Path
from typing import Any

from ..errors import ParameterError

__all__ = ["read_toml_text", "bundled_names", "named_toml", "check_keys", "parse_toml", "ranged", "validate_fields", "check_number"]


_INF = math.inf


def ranged(unit: str, lo: float = -_INF, hi: float = _INF, *, lo_open: bool = False,
           hi_open: bool = False, default: Any = dataclasses.MISSING, key: str | None = None,
           integer: bool = False) -> Any:
    """A dataclass field carrying its TOML unit string and its valid range: the one
    mechanism every TOML table of the workbench is checked by (:func:`validate_fields`).

    The ranges are those of a vehicle of PETREL's class (a 1-10 m underwater glider or
    AUV of up to a few tonnes) and of the model's sign conventions, wide enough for any
    design study and narrow enough to catch a typo of six orders of magnitude.  The
    cross-parameter conditions (inertia triangle inequalities, positions inside the hull,
    mass against displacement, a positive-definite added mass) are in
    :meth:`Vehicle.__post_init__`.

    ``key`` is the value's name in the file where it differs from ``section.field`` (a
    scenario's ``initial.speed`` is the field ``initial_speed``); ``integer`` rejects a
    float (a seed, a count).  A field whose default is None is optional: None is not checked.
    """
    meta = {"unit": unit, "range": (lo, hi, lo_open, hi_open), "key": key, "integer": integer}
    return field(default=default, metadata=meta)


_spec = ranged


def _interval(lo: float, hi: float, lo_open: bool, hi_open: bool) -> str:
    if hi == _INF:
        return f"a value {'>' if lo_open else '>='} {lo:g}"
    if lo == -_INF:
        return f"a value {'<' if hi_open else '<='} {hi:g}"
    return f"a value in {'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}"


def check_number(key: str, v: Any, unit: str, rng: tuple[float, float, bool, bool],
                 error: type[Exception] = ParameterError) -> None:
    """Check one value against its range (lo, hi, lo_open, hi_open), raising ``error`` with
    the key, the value, its unit and the range."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise error(f"{key} = {v!r}: expected a number")
    try:
        finite = math.isfinite(v)
    except OverflowError:  # an integer too large for a float
        finite = False
    if not finite:
        raise error(f"{key} = {v!r}: expected a finite number")
    lo, hi, lo_open, hi_open = rng
    if v < lo or v > hi or (lo_open and v == lo) or (hi_open and v == hi):
        u = "" if unit in ("1", "") else f" {unit}"
        raise error(f"{key} = {v!r}{u}: expected {_interval(lo, hi, lo_open, hi_open)}{u}")


def validate_fields(obj: Any, section: str, error: type[Exception] = ParameterError) -> None:
    """Check every :func:`ranged` field of a dataclass instance, raising ``error`` with the
    key as ``section.field``, the value, its unit and the valid range."""
    _validate_fields(obj, section, error=error)


def _validate_fields(obj: Any, section: str, sections: dict[str, str] | None = None,
                     error: type[Exception] = ParameterError) -> None:
    """Check every ranged field; ``sections`` names the TOML table of fields kept elsewhere."""
    for f in dataclasses.fields(obj):
        rng = f.metadata.get("range")
        if rng is None:
            continue
        value = getattr(obj, f.name)
        if value is None and f.default is None:  # an optional value left out
            continue
        where = (sections or {}).get(f.name, section)
        key = f.metadata.get("key") or (f"{where}.{f.name}" if where else f.name)
        if f.metadata.get("integer") and isinstance(value, float):
            raise error(f"{key} = {value!r}: expected an integer")
        if isinstance(value, tuple):
            for v in value:
                try:
                    check_number(key, v, f.metadata["unit"], rng)
                except ParameterError:  # the tuples are parameter files' only
                    lo, hi, lo_open, hi_open = rng
                    raise ParameterError(f"{key} = {value!r} {f.metadata['unit']}: expected each "
                                         f"{_interval(lo, hi, lo_open, hi_open)[2:]} {f.metadata['unit']}") from None
        else:
            check_number(key, value, f.metadata["unit"], rng, error)


def read_toml_text(path: Path, what: str, error: type[Exception]) -> str:
    """The text of a TOML file (UTF-8, a leading byte-order mark allowed, as some editors
    save), or ``error`` naming the file and what is wrong with it."""
    try:
        raw = path.read_bytes()
    except IsADirectoryError:
        raise error(f"{what} {str(path)!r} is a folder, not a file") from None
    except OSError as exc:
        raise error(f"{what} {str(path)!r} cannot be read: {exc.strerror}") from None
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise error(f"{what} {str(path)!r} is not UTF-8 text (byte {exc.start}: {raw[exc.start:exc.start + 1]!r}); "
                    "save it as UTF-8") from None


def check_keys(origin: str, where: str, table: Any, allowed: set[str], required: set[str],
               error: type[Exception]) -> None:
    """A TOML table's keys: ``error`` naming the file, the table and the unknown or missing
    keys (its values are the dataclass's to check)."""
    if not isinstance(table, dict):
        raise error(f"{origin}: [{where}] = {table!r}: expected a table")
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise error(f"{origin}: [{where}] unknown key(s) {unknown}; expected among {sorted(allowed)}")
    missing = sorted(required - set(table))
    if missing:
        raise error(f"{origin}: [{where}] missing key(s) {missing}")


def bundled_names(folder: str) -> tuple[str, ...]:
    """The names of the TOML files bundled in ``petrel_ctrl/data/<folder>/``, sorted (the
    files are the list: a name costs no import of the code that reads them)."""
    root = resources.files("petrel_ctrl").joinpath("data", folder)
    return tuple(sorted(p.name.removesuffix(".toml") for p in root.iterdir() if p.name.endswith(".toml")))


def named_toml(name_or_path: Any, bundled: Sequence[str], folder: str, what: str,
               error: type[Exception]) -> tuple[str, str, Path | None]:
    """The text of a bundled TOML file by name (``petrel_ctrl/data/<folder>/<name>.toml``)
    or of a file: (text, origin, the file's folder or None), or ``error`` naming both
    possibilities when it is neither."""
    s = str(name_or_path)
    if s in bundled:
        text = resources.files("petrel_ctrl").joinpath("data", folder, f"{s}.toml").read_text("utf-8")
        return text, f"bundled:{s}.toml", None
    p = Path(s)
    if not p.suffix and not p.exists():
        raise error(f"{what} {s!r}: not a bundled {what} {list(bundled)} and no such file")
    return read_toml_text(p, f"{what} file", error), s, p.parent


def parse_toml(text: str, origin: str, error: type[Exception]) -> dict[str, Any]:
    """TOML text as a table, or ``error`` naming the origin (bad syntax, or nesting deeper
    than the parser's recursion limit)."""
    if text.startswith("\ufeff"):
        text = text[1:]
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{origin}: not valid TOML: {exc}") from None
    except RecursionError:
        raise error(f"{origin}: not valid TOML: nested too deeply") from None
