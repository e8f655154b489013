"""One campaign run: a case in, one flat record out (never an exception).

The worker builds the plant (the alternative's nominal set with the sampled parameters),
the varied scenario and the controller designed on the campaign's design model, flies the
closed loop inside a :class:`~petrel_ctrl.closed_loop.Guard`, and returns the record: the
case, the status (``ok``, ``diverged``, ``error``), whether the scenario's spec was met and
why not, every metric (``m.``) and event (``e.``) as numbers, and the timings
(``time.``, the only columns that differ between two runs of the same case).

Designs are cached per process (:mod:`petrel_ctrl.autopilots`), so a worker tunes the PID
and linearises the MPC's model once per design model and scenario; every run gets a fresh
controller, so a record does not depend on which worker ran it or in what order.
"""

from __future__ import annotations

import functools
import math
import time
import traceback
from pathlib import Path
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from .. import autopilots, closed_loop
from ..closed_loop import Guard
from ..errors import DivergenceError
from ..params import Vehicle
from ..scenario import Scenario
from .cases import Case, perturbed_plant, varied_scenario
from .spec import Campaign, load_vehicle

__all__ = ["run_case", "fly_case", "case_setup", "meets_spec", "campaign_guard", "TIMING_PREFIX", "STATUSES"]

TIMING_PREFIX = "time."
STATUSES = ("ok", "diverged", "error")
#: event keys that are timings (they go to ``time.`` columns)
_TIMING_EVENTS = {"median_solve_ms", "max_solve_ms"}


@functools.lru_cache(maxsize=16)
def _vehicle(name: str) -> Vehicle:
    return load_vehicle(name)


def campaign_guard(sc: Scenario) -> Guard:
    """The campaign's domain: |pitch| <= 80 deg, depth in [-1, the scenario's depth bound]
    m (a metre above the surface: broached), speed <= 3 m/s (above any speed PETREL's
    propeller gives: 2.3 m/s at full thrust)."""
    return Guard(pitch_max_deg=80.0, depth_min=-1.0, depth_max=sc.mpc.depth_max, speed_max=3.0)


def case_setup(campaign: Campaign, case: Case) -> tuple[Vehicle, Vehicle, Scenario]:
    """The (design model, plant, scenario) of a case."""
    design = _vehicle(campaign.design)
    plant = perturbed_plant(_vehicle(case.plant), case.parameters)
    sc = varied_scenario(campaign.scenarios[case.scenario].scenario, case.variations, case.seed,
                         campaign.duration)
    return design, plant, sc


def _controller(design: Vehicle, sc: Scenario, name: str):
    if name == "pid":
        return autopilots.pid_autopilot(design, sc)
    return autopilots.mpc_autopilot(design, sc)


def meets_spec(sc: Scenario, metrics: dict[str, Any]) -> tuple[bool, str]:
    """Whether a run met its scenario's spec, and if not, what failed (one line).

    Cruise: every step the run reaches settles into the band with at most the allowed
    overshoot; glide: the final heading within ``heading_tol_deg`` and the dive not past
    the bottom of the band by more than 5 % of it; both: no actuator limit exceeded.
    """
    sp, fails = sc.spec, []
    if sc.mode == "cruise":
        for key in ("depth_step", "heading_step", "speed_step"):
            st = metrics.get(key)
            if st is None:
                continue
            settle = st.get("settling_time_s")
            if settle is None or not math.isfinite(settle):
                fails.append(f"{key} not settled")
            ov = st.get("overshoot_pct")
            if ov is not None and ov > sp.max_overshoot_pct:
                fails.append(f"{key} overshoot {ov:.1f} % > {sp.max_overshoot_pct:g} %")
    else:
        g = sc.glide
        assert g is not None
        err = metrics.get("heading_final_error_deg", math.inf)
        if not err <= sp.heading_tol_deg:
            fails.append(f"heading error {err:.1f} deg > {sp.heading_tol_deg:g} deg")
        over = metrics.get("depth_overshoot_bottom_m", 0.0)
        if over > 0.05 * (g.depth_bottom - g.depth_top):
            fails.append(f"dive {over:.1f} m past the band")
    if metrics.get("max_limit_violation", 0.0) > 0.0:
        fails.append(f"actuator limit exceeded by {metrics['max_limit_violation']:.2g}")
    return not fails, "; ".join(fails)


def _flatten(prefix: str, d: dict[str, Any], out: dict[str, Any]) -> None:
    """Numbers as float columns; nested dicts joined with '.'; lists by their length."""
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            _flatten(key + ".", v, out)
        elif isinstance(v, (list, tuple)):
            out[key + "_count"] = float(len(v))
        elif isinstance(v, bool):
            out[key] = float(v)
        elif isinstance(v, (int, float)):
            out[key] = float(v) if math.isfinite(v) else None  # an unreached metric is null
        elif v is None:
            out[key] = None


def _where(exc: BaseException) -> str:
    """The innermost frame of petrel-ctrl's own code the exception passed through."""
    frames = [f for f in traceback.extract_tb(exc.__traceback__) if "petrel_ctrl" in f.filename]
    f = (frames or traceback.extract_tb(exc.__traceback__) or [None])[-1]
    return f"{Path(f.filename).name}:{f.lineno} in {f.name}" if f else "?"


def run_case(campaign: Campaign, case: Case) -> dict[str, Any]:
    """Fly one case; the flat record (see the module docstring).  Never raises: a run that
    fails is recorded with the error's type, message and where it was raised."""
    return fly_case(campaign, case)[0]


def fly_case(campaign: Campaign, case: Case) -> tuple[dict[str, Any], closed_loop.ClosedLoopResult | None]:
    """:func:`run_case`'s record and the closed-loop result (None if the run failed)."""
    res = None
    t0 = time.perf_counter()
    rec: dict[str, Any] = {
        "case_id": case.case_id, "scenario_index": case.scenario, "sample": case.sample,
        "controller": case.controller, "plant": case.plant, "seed": case.seed,
        "scenario": campaign.scenarios[case.scenario].scenario.name,
        **{f"p.{k}": float(v) for k, v in case.parameters},
        **{f"v.{k}": float(v) for k, v in case.variations},
        "status": "ok", "meets_spec": False, "spec_failures": "", "diverged_t": None,
        "error_type": "", "error_message": "", "error_where": "",
    }
    try:
        design, plant, sc = case_setup(campaign, case)
        with threadpool_limits(limits=1, user_api="blas"):
            ctrl = _controller(design, sc, case.controller)
            rec[TIMING_PREFIX + "design_s"] = time.perf_counter() - t0
            res = closed_loop.run(plant, sc, ctrl, guard=campaign_guard(sc))
    except DivergenceError as exc:
        rec.update(status="diverged", spec_failures=f"diverged: {exc.why}", diverged_t=exc.t,
                   error_type=type(exc).__name__, error_message=str(exc), error_where=_where(exc))
    except Exception as exc:  # noqa: BLE001  a failed run is a record, never the campaign's end
        rec.update(status="error", spec_failures="error", error_type=type(exc).__name__,
                   error_message=str(exc), error_where=_where(exc))
    else:
        ok, why = meets_spec(sc, res.metrics)
        rec.update(meets_spec=ok, spec_failures=why)
        # the attitude envelope the run used [deg], and how far past the MPC's soft pitch bound
        pitch_max = float(np.degrees(np.max(np.abs(res["theta"]))))
        rec["m.pitch_max_deg"] = pitch_max
        rec["m.roll_max_deg"] = float(np.degrees(np.max(np.abs(res["phi"]))))
        rec["m.pitch_past_soft_bound_deg"] = max(0.0, pitch_max - autopilots.pitch_bound_deg(sc))
        metrics = {k: v for k, v in res.metrics.items() if k != "wall_time_s"}
        _flatten("m.", metrics, rec)
        events = {k: v for k, v in res.events.items() if k not in _TIMING_EVENTS}
        _flatten("e.", events, rec)
        for k in _TIMING_EVENTS & set(res.events):
            rec[TIMING_PREFIX + k] = float(res.events[k])
    rec[TIMING_PREFIX + "wall_s"] = time.perf_counter() - t0
    return rec, res
