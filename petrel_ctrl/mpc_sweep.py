"""MPC tuning sweep: horizon and effort weight against tracking, effort and solve time.

For each horizon N and effort scale k (multiplying the input-change weights r_du), the
MPC flies a closed-loop scenario on the nonlinear model; each run gives its tracking
(depth and heading RMSE, settling time), its effort (rudder and thrust travel) and its
solver cost (median and 95th-percentile solve time).  The trade-off is what a designer
reads to pick the weights: more effort weight, smoother and slower; a longer horizon,
costlier solves.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

import numpy as np

from . import closed_loop
from .errors import InputError
from .control import mpc
from .params import Vehicle
from .scenario import Scenario

__all__ = ["sweep"]


def sweep(vehicle: Vehicle, sc: Scenario, horizons: Sequence[int], effort_scales: Sequence[float],
          duration: float | None = None) -> list[dict[str, Any]]:
    """One closed-loop run per (horizon, effort scale); a row of metrics each (SI units)."""
    if sc.mode != "cruise":
        raise InputError(f"tune mpc sweeps cruise scenarios; {sc.name!r} is a {sc.mode} scenario")
    base = mpc.MPCWeights()
    rows = []
    for N in horizons:
        for k in effort_scales:
            if not k > 0:
                raise InputError(f"effort scale {k!r}: expected > 0")
            w = dataclasses.replace(base, horizon=int(N), r_du=tuple(k * x for x in base.r_du))
            ctrl = mpc.mpc_autopilot(vehicle, sc, w)
            res = closed_loop.run(vehicle, sc, ctrl, duration=duration)
            m, st = res.metrics, np.array(ctrl.solve_times) * 1e3
            tr = m["actuator_travel"]
            rows.append({
                "horizon": int(N), "effort_scale": float(k),
                "depth_rmse_m": m["depth_rmse_m"], "heading_rmse_deg": m["heading_rmse_deg"],
                "depth_settling_s": m.get("depth_step", {}).get("settling_time_s"),
                "heading_settling_s": m.get("heading_step", {}).get("settling_time_s"),
                "rudder_travel_rad": tr["delta_h_rad"] + tr["delta_v_rad"], "thrust_travel_rps": tr["n_revps"],
                "median_solve_ms": float(np.median(st)), "p95_solve_ms": float(np.percentile(st, 95)),
                "not_solved": ctrl.counts["not_solved"], "wall_time_s": m["wall_time_s"],
            })
    return rows
