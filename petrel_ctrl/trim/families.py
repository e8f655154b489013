"""Trim families by continuation along a sweep (speed, path angle, a control), and the
dispatcher from a kind's name to its solver."""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..errors import TrimError
from ..params import Vehicle
from .kinds import equilibrium, trim_cruise, trim_glide, trim_spiral, trim_turn
from .point import Family, TrimPoint

__all__ = ["family", "solve", "KINDS"]


# --- families ------------------------------------------------------------------------------

_ANGLE_SWEEPS = ("path_angle", "delta_v", "gamma_r")
_FAMILY_KINDS = {
    "cruise": (trim_cruise, ("speed", "n")),
    "glide": (trim_glide, ("path_angle",)),
    "turn": (trim_turn, ("radius", "delta_v")),
    "spiral": (trim_spiral, ("radius", "gamma_r")),
}


def _sweep_values(values: Any) -> np.ndarray:
    """``values`` as a 1-D float array, or a TrimError naming them.  Each item must itself be
    a finite real number: NumPy would read ``"0.3"`` or ``True`` as one, and a sweep given a
    string or a flag is a caller's mistake to report, not to guess at."""
    try:
        items = list(values)
    except TypeError:  # a bare number, None
        items = []
    # bool is a numbers.Real (NumPy's bool_ is not one)
    if not items or not all(isinstance(v, numbers.Real) and not isinstance(v, bool) and math.isfinite(v)
                            for v in items):
        raise TrimError(f"family: values = {values!r}: expected a non-empty list of finite numbers")
    return np.array(items, dtype=float)


def family(
    vehicle: Vehicle, kind: str, sweep: str, values: Sequence[float], **fixed: Any
) -> Family:
    """Trim points along a sweep of one spec value, by continuation from the neighbour.

    Parameters
    ----------
    vehicle : Vehicle
    kind : {'cruise', 'glide', 'turn', 'spiral'}
    sweep : str
        The swept argument of the trim function: cruise ``speed`` or ``n``; glide
        ``path_angle``; turn ``radius`` or ``delta_v``; spiral ``radius`` or ``gamma_r``.
    values : sequence of float
        Values of the swept argument, in sweep order (SI units, radians).
    **fixed
        The other arguments of the trim function (e.g. ``speed=0.4`` for a glide family).

    Returns
    -------
    Family
        Values with no equilibrium before the first solvable one are ``skipped`` (with the
        reason); the sweep stops at the first value after that where a control the trim
        solves for reaches its limit (one fixed at a limit by the arguments does not stop
        it) or no equilibrium exists, with ``stop_reason`` saying which (an angle sweep's
        value in degrees).  Raises :class:`TrimError` only if no value can be trimmed.
    """
    if kind not in _FAMILY_KINDS:
        raise TrimError(f"family: kind = {kind!r}; expected one of {sorted(_FAMILY_KINDS)}")
    fn, sweeps = _FAMILY_KINDS[kind]
    if sweep not in sweeps:
        raise TrimError(f"family: a {kind} family sweeps one of {list(sweeps)}, not {sweep!r}")
    vals = _sweep_values(values)
    points: list[TrimPoint] = []
    skipped: list[tuple[float, str]] = []
    reason = None

    def where(val: float) -> str:  # the stopping value, an angle in degrees
        if sweep in _ANGLE_SWEEPS:
            return f"{sweep} = {math.degrees(val):.4g} deg"
        return f"{sweep} = {val:.6g}"

    for val in vals:
        kwargs = dict(fixed, **{sweep: float(val)})
        if kind == "cruise" and sweep == "speed":
            args: tuple = (kwargs.pop("speed"),)
        elif kind == "glide":
            args = (kwargs.pop("path_angle"),)
        else:
            args = ()
        try:
            try:
                tp = fn(vehicle, *args, guess=points[-1] if points else None, **kwargs)
            except TrimError:
                if not points:
                    raise
                tp = fn(vehicle, *args, **kwargs)  # a neighbour's guess can mislead; once more cold
        except TrimError as exc:
            if not points:
                skipped.append((float(val), str(exc)))
                continue
            reason = f"stopped at {where(val)}: {exc}"
            break
        # The envelope's edge is a control the trim solves for reaching its limit; one the
        # caller fixed there (a glide at m0 = its maximum) is as asked, on every point.
        at_limit = [a for a in tp.active_limits if a.split("=")[0] in tp.free]
        if at_limit:
            reason = f"stopped at {where(val)}: control limit reached ({', '.join(at_limit)})"
            break
        points.append(tp)
    if not points:
        raise TrimError(
            f"family: no {kind} equilibrium for any {sweep} in {vals.tolist()} with {fixed}; "
            f"first failure: {skipped[0][1] if skipped else reason}"
        )
    done = vals[len(skipped): len(skipped) + len(points)]
    return Family(kind=kind, sweep=sweep, values=done, points=tuple(points),
                  skipped=tuple(skipped), stop_reason=reason)



#: Trim kinds by name, for :func:`solve`.
KINDS = ("cruise", "glide", "turn", "spiral", "equilibrium")


def solve(vehicle: Vehicle, kind: str, **spec: Any) -> TrimPoint:
    """Dispatch to the trim function of ``kind`` with keyword arguments ``spec``.

    ``equilibrium`` takes the controls as keywords (``m0=0.5, lp=0.05``).  The argument
    names are those of :func:`trim_cruise`, :func:`trim_glide`, :func:`trim_turn`,
    :func:`trim_spiral` and :func:`equilibrium`.
    """
    if kind == "cruise":
        return trim_cruise(vehicle, spec.pop("speed", None), **spec)
    if kind == "glide":
        if "path_angle" not in spec:
            raise TrimError("glide trim: path_angle [rad] is required")
        return trim_glide(vehicle, spec.pop("path_angle"), spec.pop("speed", None), **spec)
    if kind == "turn":
        return trim_turn(vehicle, **spec)
    if kind == "spiral":
        return trim_spiral(vehicle, **spec)
    if kind == "equilibrium":
        depth = spec.pop("depth", 0.0)
        return equilibrium(vehicle, spec, depth=depth)
    raise TrimError(f"trim kind {kind!r}: expected one of {list(KINDS)}")
