"""The surface guard (``[guidance] min_depth`` [m]): the shallowest depth a mission may fly
at outside an ascent, a surface hold and the dive away from the surface (until it first
reaches the guard's depth), and the handover rule that plans for it.

A glide leg handing over to thrust waits until the vehicle dives (pitch below level) unless
it is :data:`HANDOVER_DEPTH_MARGIN` below the guard, so the propeller's thrust drives it
down, not up: handed over at the top of its last climb, pitched up 26 deg, the propeller
took glide_then_sprint from 10 m to 1.75 m in 30 s (8.25 m).  The supervisor reports each
excursion as it happens (:func:`excursion_event`); the metrics judge the flown track
(:func:`guard_metrics`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from .spec import CruiseLeg, GlideLeg, Leg

__all__ = ["GUARD_EXEMPT", "HANDOVER_DEPTH_MARGIN", "handover_ready", "excursion_event", "guard_metrics"]

#: the states in which the vehicle may be above the guard (it is going to, or at, the surface)
GUARD_EXEMPT = ("ascend", "surface", "done")
#: a glide hands over to thrust while climbing only this far [m] below the guard (the
#: climbing handover of glide_then_sprint rose 8.25 m before the cruise autopilot engaged)
HANDOVER_DEPTH_MARGIN = 15.0


def handover_ready(leg: Leg, next_leg: Leg | None, theta: float, z: float, min_depth: float) -> bool:
    """Whether a leg that is over may hand over now: always, unless a glide hands over to a
    thrust leg while not diving (pitch ``theta`` >= 0 [rad]) within the margin of the guard
    (measured depth ``z`` [m])."""
    if not isinstance(leg, GlideLeg) or not isinstance(next_leg, CruiseLeg):
        return True
    return theta < 0.0 or z >= min_depth + HANDOVER_DEPTH_MARGIN


def excursion_event(state: str, z: float, min_depth: float, leg_index: int, departing: bool = False) -> str | None:
    """The event's text if true depth ``z`` [m] is above the guard in ``state``, else None
    (``departing``: the vehicle has left the surface and not yet reached the guard's depth)."""
    if state in GUARD_EXEMPT or departing or min_depth <= 0.0 or z >= min_depth:
        return None
    return f"surface guard: depth {z:.2f} m, above the minimum {min_depth:g} m, in {state} (leg {leg_index + 1})"


def guard_metrics(min_depth: float, states: Sequence[str], state: np.ndarray, z: np.ndarray,
                  dt: float) -> dict[str, Any]:
    """The guard judged on a flown track: the shallowest true depth [m] outside the exempt
    states, the excursions above ``min_depth`` and their time [s].  ``state``: each
    sample's index into ``states``; ``z`` [m]; ``dt`` [s] per sample."""
    k = ~np.isin(state, [states.index(s) for s in GUARD_EXEMPT])
    # leaving the surface, the vehicle is exempt until it first reaches the guard's depth
    i, n = 0, len(k)
    while i < n:
        if k[i]:
            i += 1
            continue
        while i < n and not k[i]:
            i += 1
        while i < n and z[i] < min_depth:
            k[i] = False
            i += 1
    above = k & (z < min_depth) if min_depth > 0 else np.zeros_like(k)
    starts = int(np.count_nonzero(above[1:] & ~above[:-1]) + bool(above[0])) if len(above) else 0
    return {"min_depth_m": min_depth, "shallowest_m": float(z[k].min()) if k.any() else None,
            "excursions": starts, "time_above_s": float(np.count_nonzero(above) * dt)}
