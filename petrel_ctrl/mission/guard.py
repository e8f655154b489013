"""The surface guard (``[guidance] min_depth`` [m]): the shallowest depth a mission may fly
at outside an ascent, a surface hold and the dive away from the surface (until it first
reaches the guard's depth), and the handover rule that plans for it.

A glide leg handing over to thrust waits until the vehicle dives (pitch below level) unless
it is :data:`HANDOVER_DEPTH_MARGIN` below the guard, so the propeller's thrust drives it
down, not up: handed over at the top of its last climb, pitched up 26 deg, the propeller
took glide_then_sprint from 10 m to 1.75 m in 30 s (8.25 m).  The supervisor reports each
excursion as it happens and the metrics judge the flown track (:func:`guard_metrics`), both
by one rule, :class:`GuardWatch`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from .spec import CruiseLeg, GlideLeg, Leg

__all__ = ["GUARD_EXEMPT", "HANDOVER_DEPTH_MARGIN", "handover_ready", "GuardWatch", "excursion_event",
           "guard_metrics"]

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


class GuardWatch:
    """The guard's one rule, sample by sample (the supervisor's events and the track's
    metrics both ask it): a sample is exempt in :data:`GUARD_EXEMPT`'s states and, leaving
    them, until the vehicle first reaches the guard's depth; a judged sample is above the
    guard if its true depth is shallower than ``min_depth`` [m] (never, for no guard: 0)."""

    def __init__(self, min_depth: float) -> None:
        self.min_depth = float(min_depth)
        self.departing = False  # left the surface, the guard's depth not reached yet

    def above(self, state: str, z: float) -> bool | None:
        """None if the sample is exempt, else whether true depth ``z`` [m] is above the guard."""
        if state in GUARD_EXEMPT:
            self.departing = True  # at, or on the way to, the surface
            return None
        if z >= self.min_depth:
            self.departing = False
        if self.departing:
            return None
        return self.min_depth > 0.0 and z < self.min_depth


def excursion_event(state: str, z: float, min_depth: float, leg_index: int) -> str:
    """The text of an excursion above the guard: true depth ``z`` [m] in ``state``."""
    return f"surface guard: depth {z:.2f} m, above the minimum {min_depth:g} m, in {state} (leg {leg_index + 1})"


def guard_metrics(min_depth: float, states: Sequence[str], state: np.ndarray, z: np.ndarray,
                  dt: float) -> dict[str, Any]:
    """The guard judged on a flown track: the shallowest true depth [m] outside the exempt
    states, the excursions above ``min_depth`` and their time [s].  ``state``: each
    sample's index into ``states``; ``z`` [m]; ``dt`` [s] per sample."""
    watch = GuardWatch(min_depth)
    judged = [watch.above(states[int(s)], float(zk)) for s, zk in zip(state, z)]
    k = np.array([j is not None for j in judged], dtype=bool)
    above = np.array([bool(j) for j in judged], dtype=bool)
    starts = int(np.count_nonzero(above[1:] & ~above[:-1]) + bool(above[0])) if len(above) else 0
    return {"min_depth_m": min_depth, "shallowest_m": float(z[k].min()) if k.any() else None,
            "excursions": starts, "time_above_s": float(np.count_nonzero(above) * dt)}
