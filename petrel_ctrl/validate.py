"""The argument checks every layer uses: one vocabulary for "a finite real", "an integer in
range", "a positive value", "real arrays" and "frequencies", each raising an error that
names the argument, its value and what was expected (scipy's ``_ivp/common.py``
``validate_tol`` is the model).

What counts as a number: an ``int`` or ``float`` or a NumPy real scalar; never a ``bool``
(``True`` is 1 to Python, a mistake to a user), a string that reads as a number (``'1.5'``),
a complex, or an integer too large for a float (a 400-digit integer is not a depth).  The
``error`` argument says which :class:`~petrel_ctrl.errors.PetrelError` a caller raises
(an :class:`~petrel_ctrl.errors.InputError` by default).
"""

from __future__ import annotations

import math
import numbers
import re
from typing import Any

import numpy as np

from .errors import InputError

__all__ = ["finite_real", "integer_in", "positive", "real_array", "frequencies", "interval_text", "folder_name"]

#: a name that becomes part of a results folder's name: no separators, no leading dot
_FOLDER_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.+-]{0,99}")

_INF = math.inf


def interval_text(lo: float = -_INF, hi: float = _INF, lo_open: bool = False, hi_open: bool = False,
                  unit: str = "") -> str:
    """The valid interval in words: 'a value in [0, 1]', 'a value > 0 m', ..."""
    u = f" {unit}" if unit not in ("", "1") else ""
    if lo == -_INF and hi == _INF:
        return "a finite number" + u
    if hi == _INF:
        return f"a value {'>' if lo_open else '>='} {lo:g}{u}"
    if lo == -_INF:
        return f"a value {'<' if hi_open else '<='} {hi:g}{u}"
    return f"a value in {'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}{u}"


def _is_real(v: Any) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, (bool, np.bool_))


def finite_real(name: str, v: Any, *, lo: float = -_INF, hi: float = _INF, lo_open: bool = False,
                hi_open: bool = False, unit: str = "", error: type[Exception] = InputError) -> float:
    """``v`` as a float if it is a finite real number in the interval, else ``error`` naming
    ``name``, the value and the interval (``unit`` is only for the message)."""
    want = interval_text(lo, hi, lo_open, hi_open, unit)
    if not _is_real(v):
        raise error(f"{name} = {v!r}: expected {want}")
    try:
        x = float(v)
    except OverflowError:  # an integer too large for a float
        raise error(f"{name} = {_short(v)}: expected {want}") from None
    if not math.isfinite(x) or x < lo or x > hi or (lo_open and x == lo) or (hi_open and x == hi):
        raise error(f"{name} = {_short(v)}{' ' + unit if unit not in ('', '1') else ''}: expected {want}")
    return x


def positive(name: str, v: Any, *, unit: str = "", error: type[Exception] = InputError) -> float:
    """``v`` as a float if it is a finite real > 0 (see :func:`finite_real`)."""
    return finite_real(name, v, lo=0.0, lo_open=True, unit=unit, error=error)


def integer_in(name: str, v: Any, lo: int, hi: int, *, unit: str = "",
               error: type[Exception] = InputError) -> int:
    """``v`` as an int if it is an integer (not a float, even 40.0; not a bool) in
    [lo, hi], else ``error`` naming ``name``, the value and the range."""
    if not isinstance(v, numbers.Integral) or isinstance(v, (bool, np.bool_)) or not lo <= v <= hi:
        u = f" {unit}" if unit else ""
        raise error(f"{name} = {_short(v)}: expected an integer in [{lo}, {hi}]{u}")
    return int(v)


def real_array(name: str, v: Any, *, ndim: int | None = 1, lo: float = -_INF, hi: float = _INF,
               lo_open: bool = False, unit: str = "", error: type[Exception] = InputError) -> np.ndarray:
    """``v`` (a number or a nested sequence of them) as a float array of ``ndim``
    dimensions (a scalar counts as one element when ``ndim`` is 1; None: any) whose
    elements are finite reals in the interval, else ``error`` naming ``name``."""
    each = interval_text(lo, hi, lo_open, False, unit).replace("a value", "values")
    want = f"{f'a {ndim}-D array' if ndim is not None else 'an array'} of {each.replace('a finite number', 'finite numbers')}"
    try:
        a = np.asarray(v, dtype=object)
    except (TypeError, ValueError):  # a ragged nesting NumPy refuses
        raise error(f"{name} = {_short(v)}: expected {want}") from None
    if ndim == 1:
        a = np.atleast_1d(a)
    if (ndim is not None and a.ndim != ndim) or a.size == 0 or not all(_is_real(x) for x in a.flat):
        raise error(f"{name} = {_short(v)}: expected {want}")
    try:
        out = a.astype(float)
    except OverflowError:
        raise error(f"{name} = {_short(v)}: expected {want}") from None
    bad = ~np.isfinite(out) | (out < lo) | (out > hi) | ((out == lo) if lo_open else False)
    if np.any(bad):
        raise error(f"{name} = {_short(v)}: expected {want} (element {int(np.flatnonzero(bad)[0])} is not)")
    return out


def frequencies(name: str, v: Any, *, error: type[Exception] = InputError) -> np.ndarray:
    """``v`` as a 1-D float array of finite frequencies > 0 [rad/s] (see :func:`real_array`)."""
    return real_array(name, v, lo=0.0, lo_open=True, unit="rad/s", error=error)


def _short(v: Any) -> str:
    """A value's repr, cut to 60 characters (a 400-digit integer is not printed whole)."""
    r = repr(v)
    return r if len(r) <= 60 else r[:40] + f"... ({len(r)} characters)"


def folder_name(name: str, v: Any, *, error: type[Exception] = InputError) -> str:
    """``v`` if it can name a results folder (letters, digits and ``_ . + -``, starting with a
    letter or digit, at most 100 characters, no ``..``), else ``error`` naming ``name`` and
    the value: a scenario, mission or campaign name is part of where its results go, and
    one like ``../outside`` or with a separator would write outside that folder."""
    if not isinstance(v, str) or not _FOLDER_NAME.fullmatch(v) or ".." in v:
        raise error(f"{name} = {_short(v)}: expected letters, digits and _ . + - (starting with a letter or digit, "
                    "at most 100 characters, no '..'): it names the results' folder")
    return v
