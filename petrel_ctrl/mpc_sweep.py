"""MPC tuning sweep: horizon and effort weight against tracking, effort and solve time.

For each horizon N and effort scale k (multiplying the input-change weights r_du), the
MPC flies a closed-loop scenario on the nonlinear model; each run gives its tracking
(depth and heading RMSE, settling time), its effort (rudder and thrust travel) and its
solver cost (median and 95th-percentile solve time).  The trade-off is what a designer
reads to pick the weights: more effort weight, smoother and slower; a longer horizon,
costlier solves.  :func:`recommend` picks one: within 5 % of the fastest depth settling,
the least rudder travel, with the 95th-percentile solve under a tenth of the sample time.

On a depth step the settling time barely moves with the effort weight: the step is flown
at the MPC's pitch bound with its depth target on the reference governor's leash, so the
effort weight buys smoothness (rudder travel, 3.4 against 9.0 rad over x10 .. x0.1 on
100 s of cruise_depth_heading) rather than speed.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from . import autopilots, closed_loop
from .control import mpc
from .errors import InputError
from .params import Vehicle
from .scenario import Scenario

__all__ = ["sweep", "recommend", "tracking_key"]


def sweep(vehicle: Vehicle, sc: Scenario, horizons: Sequence[int], effort_scales: Sequence[float],
          duration: float | None = None,
          progress: Callable[[int, int], None] | None = None) -> list[dict[str, Any]]:
    """One closed-loop run per (horizon, effort scale); a row of metrics each (SI units).
    ``progress(done, total)`` after each run."""
    if sc.mode != "cruise":
        raise InputError(f"tune mpc sweeps cruise scenarios; {sc.name!r} is a {sc.mode} scenario")
    if not horizons or not effort_scales:
        raise InputError(f"horizons = {list(horizons)}, effort scales = {list(effort_scales)}: expected at least "
                         "one of each")
    base = mpc.MPCWeights()
    rows = []
    for N in horizons:
        for k in effort_scales:
            if not k > 0:
                raise InputError(f"effort scale {k!r}: expected > 0")
            w = dataclasses.replace(base, horizon=int(N), r_du=tuple(k * x for x in base.r_du))
            ctrl = autopilots.mpc_autopilot(vehicle, sc, w)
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
            if progress is not None:
                progress(len(rows), len(horizons) * len(effort_scales))
    return rows


def recommend(rows: Sequence[dict[str, Any]], h: float) -> dict[str, Any] | None:
    """The sweep's recommended row.

    Among runs with every QP solved and a 95th-percentile solve under a tenth of the sample
    time ``h`` [s], those whose tracking is within 5 % of the best, and of them the least
    rudder travel (then the shorter horizon).  Tracking is the depth step's settling time
    when every such run settled, else the depth RMSE (a run too short to settle).  None if
    no run qualifies; ``why`` says what decided.
    """
    ok = [r for r in rows if r["not_solved"] == 0 and r["p95_solve_ms"] < 100.0 * h]
    if not ok:
        return None
    key = tracking_key(ok)
    what = "depth settling [s]" if key == "depth_settling_s" else "depth RMSE [m]"
    best_track = min(r[key] for r in ok)
    near = [r for r in ok if r[key] <= 1.05 * best_track]
    best = min(near, key=lambda r: (r["rudder_travel_rad"], r["horizon"]))
    unsettled = "" if key == "depth_settling_s" else (
        " (settling could not decide: not every run's depth step settled within the time flown)")
    return {**best, "tracking": key,
            "why": (f"{what} {best[key]:.3g}, within 5 % of the best ({best_track:.3g}){unsettled}, with the least "
                    f"rudder travel ({math.degrees(best['rudder_travel_rad']):.3g} deg); 95th-percentile solve "
                    f"{best['p95_solve_ms']:.3g} ms < {100 * h:.3g} ms, every QP solved")}


def tracking_key(rows: Sequence[dict[str, Any]]) -> str:
    """What tracking is judged by: the depth step's settling time when every run settled,
    else the depth RMSE (a run too short for its step to settle)."""
    settled = all(r["depth_settling_s"] is not None and np.isfinite(r["depth_settling_s"]) for r in rows)
    return "depth_settling_s" if settled else "depth_rmse_m"
