"""The cruise PID gain schedule across the speed envelope: its loops at any speed, as the
autopilot flies them, and whether it holds the disk-margin floor everywhere.

A :class:`~petrel_ctrl.control.autopilot.GainSchedule` interpolates each loop's gains
linearly in the measured speed between its design speeds (its nodes).  Between two nodes
the autopilot flies gains no design was tuned for, on a plant no design saw, so a schedule
is judged on a grid finer than its nodes: at each speed the loops are closed with the
interpolated gains on the plant linearised at that speed's level cruise trim (sampled at
the autopilot's rate), and analysed as the design review does (:mod:`petrel_ctrl.loops`):
the disk margin at every loop break (each plant input and each measurement, one at a
time), the multi-loop margins, and the closed loop's stability.

:func:`dense_speeds` refines a grid (each interval split in ``factor``); :func:`schedule_margins`
gives one :class:`SpeedRow` per speed; :class:`ScheduleCheck` is the verdict over the
grid, 'incomplete' where any speed could not be analysed.

Units: speeds in m/s, margins as the disk margin alpha [-].
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .. import autopilots
from ..control.autopilot import AutopilotGains, GainSchedule
from ..errors import InputError
from ..kinds import pid as pid_kind
from ..loops.checks import DISK_FLOOR
from ..loops.sensitivity import analyse_loop
from ..params import Vehicle
from ..request import DesignRequest
from ..validate import finite_real, integer_in

__all__ = ["SpeedRow", "ScheduleCheck", "dense_speeds", "schedule_gains", "schedule_margins", "check_schedule",
           "nominal_schedule"]


@dataclass(frozen=True)
class SpeedRow:
    """The scheduled loops at one speed [m/s]: the verdict ('stable', 'unstable' or
    'incomplete' with the reason), the smallest loop-at-a-time disk margin and the break
    where it is (e.g. 'output z'), and the multi-loop margins at the inputs and outputs."""

    speed: float
    verdict: str
    min_break_margin: float
    min_break: str
    multiloop_input: float
    multiloop_output: float
    spectral_radius: float
    reason: str = ""

    def summary(self) -> dict[str, object]:
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class ScheduleCheck:
    """The schedule over a speed grid against ``floor`` (the review's pass floor, 0.5): it
    holds where every row is stable with every loop break at or above the floor."""

    nodes: tuple[float, ...]
    floor: float
    rows: tuple[SpeedRow, ...]

    @property
    def verdict(self) -> str:
        """'pass', 'fail' (a speed unstable or under the floor), or 'incomplete' (a speed
        not analysed, or no speed at all)."""
        if not self.rows or any(r.verdict == "incomplete" for r in self.rows):
            return "incomplete"
        ok = all(r.verdict == "stable" and r.min_break_margin >= self.floor for r in self.rows)
        return "pass" if ok else "fail"

    @property
    def worst(self) -> SpeedRow | None:
        """The analysed row of least loop-break margin (an unstable one first)."""
        done = [r for r in self.rows if r.verdict != "incomplete"]
        if not done:
            return None
        return min(done, key=lambda r: (r.verdict == "stable", r.min_break_margin))

    def summary(self) -> dict[str, object]:
        w = self.worst
        return {"verdict": self.verdict, "floor": self.floor, "nodes_mps": list(self.nodes),
                "speeds": len(self.rows), "worst_speed_mps": None if w is None else w.speed,
                "worst_break": None if w is None else w.min_break,
                "worst_break_margin": None if w is None else w.min_break_margin,
                "min_multiloop_input": min((r.multiloop_input for r in self.rows), default=None),
                "min_multiloop_output": min((r.multiloop_output for r in self.rows), default=None),
                "rows": [r.summary() for r in self.rows]}


def dense_speeds(speeds: Sequence[float], factor: int = 3) -> tuple[float, ...]:
    """``speeds`` (increasing, m/s) with each interval split into ``factor`` equal parts:
    ``factor`` times as dense, the given speeds kept."""
    factor = integer_in("factor", factor, 1, 1000)
    v = np.asarray([finite_real("speeds", s) for s in speeds], dtype=float)
    if v.ndim != 1 or len(v) < 2 or np.any(np.diff(v) <= 0):
        raise InputError(f"speeds = {list(speeds)!r}: expected at least two increasing speeds [m/s]")
    out = [float(a + (b - a) * k / factor) for a, b in zip(v[:-1], v[1:]) for k in range(factor)]
    return (*out, float(v[-1]))


def nominal_schedule(vehicle: Vehicle, req: DesignRequest) -> GainSchedule:
    """The schedule ``sim``'s scheduled PID flies: the nominal cruise design at each of the
    workbench's node speeds (:func:`petrel_ctrl.autopilots.pid_autopilot`)."""
    return autopilots.cruise_schedule(vehicle, req.dt)


def schedule_gains(schedule: GainSchedule, req: DesignRequest, speed: float) -> AutopilotGains:
    """The gains the scheduled autopilot flies at ``speed`` [m/s], as a gains file at the
    cruise trim of that speed (so that :mod:`petrel_ctrl.kinds.pid` closes its loops)."""
    d0 = schedule.designs[0]
    gains = {k: schedule.gains_at(k, speed) for k in d0.loops}
    return AutopilotGains("cruise", req.dt, {"cruise": {"speed": float(speed)}}, gains,
                          d0.autopilot_gains().settings)


def _row(vehicle: Vehicle, plant: Vehicle, schedule: GainSchedule, req: DesignRequest, speed: float) -> SpeedRow:
    here = dataclasses.replace(req, speed=float(speed))
    try:
        [loop] = pid_kind.design_loops(vehicle, here, plant, gains=schedule_gains(schedule, here, speed))
        a = analyse_loop(loop.plant, loop.controller)
    except Exception as exc:  # noqa: BLE001  a speed without a trim or an analysis is reported, not fatal
        return SpeedRow(float(speed), "incomplete", math.nan, "", math.nan, math.nan, math.nan,
                        f"{type(exc).__name__}: {exc}"[:300])
    breaks = [(c.disk.alpha, f"{c.at} {c.channel}") for c in (*a.inputs, *a.outputs)]
    alpha, where = min(breaks)
    return SpeedRow(float(speed), a.verdict, float(alpha), where, float(a.multiloop_input.alpha),
                    float(a.multiloop_output.alpha), float(a.spectral_radius))


def schedule_margins(vehicle: Vehicle, schedule: GainSchedule, req: DesignRequest, speeds: Sequence[float], *,
                     plant_vehicle: Vehicle | None = None) -> tuple[SpeedRow, ...]:
    """The schedule's loops at each of ``speeds`` [m/s] (module docstring): designed on
    ``vehicle`` (its trim at each speed places the design's feedforward), closed on
    ``plant_vehicle`` (default ``vehicle``).  ``req`` is a cruise request (its sample
    time, depth, noise and limits)."""
    if req.mode != "cruise":
        raise InputError(f"{req.origin} is a {req.mode} request: the gain schedule is the cruise autopilot's")
    pv = vehicle if plant_vehicle is None else plant_vehicle
    return tuple(_row(vehicle, pv, schedule, req, finite_real("speed", s)) for s in speeds)


def check_schedule(vehicle: Vehicle, schedule: GainSchedule, req: DesignRequest, speeds: Sequence[float], *,
                   plant_vehicle: Vehicle | None = None, floor: float = DISK_FLOOR[0]) -> ScheduleCheck:
    """:func:`schedule_margins` judged against the disk-margin ``floor`` [-]."""
    floor = finite_real("floor", floor)
    if not 0 < floor < 1:
        raise InputError(f"floor = {floor!r}: expected a disk margin in (0, 1)")
    rows = schedule_margins(vehicle, schedule, req, speeds, plant_vehicle=plant_vehicle)
    return ScheduleCheck(tuple(float(v) for v in schedule.speeds), float(floor), rows)
