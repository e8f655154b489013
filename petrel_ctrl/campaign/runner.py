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

from .. import closed_loop, kinds
from ..closed_loop import Guard
from ..errors import DivergenceError
from ..params import Vehicle
from ..scenario import Scenario
from .cases import Case, perturbed_plant, varied_scenario
from .spec import Campaign, load_vehicle

__all__ = ["run_case", "fly_case", "SMALL_STEP", "case_setup", "meets_spec", "campaign_guard", "TIMING_PREFIX",
           "STATUSES"]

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


def _controller(design: Vehicle, sc: Scenario, name: str, options: dict[str, Any]):
    if "sil" in options:  # the export's generated C (checked against every scenario at load)
        from ..export import SILController

        return SILController(Path(options["sil"]))
    return kinds.get(name).build(design, sc, **options)


#: a step smaller than this is judged as if it were this large (m, deg, m/s): the spec's
#: overshoot is a percentage of the step, and 10 % of a 0.5 m depth step is 5 cm, the
#: depth sensor's noise level (2 cm 1-sigma), 10 % of a 2 deg heading step 0.2 deg, its
#: noise (0.2 deg): a percentage of a step that small judges the sensor, not the controller
SMALL_STEP = {"depth_step": 5.0, "heading_step": 10.0, "speed_step": 0.2}
_STEP_TABLE = {"depth_step": "depth_ref", "heading_step": "heading_ref_deg", "speed_step": "speed_ref"}
_STEP_UNIT = {"depth_step": "m", "heading_step": "deg", "speed_step": "m/s"}


def meets_spec(sc: Scenario, rec: dict[str, Any]) -> tuple[bool, str]:
    """Whether a run met its scenario's spec, and if not, what failed (one line), from its
    flat record (``m.`` metrics; see :func:`run_case`).

    Cruise: every step the run reaches settles into the band with an overshoot of at most
    ``max_overshoot_pct`` of the step (of :data:`SMALL_STEP` for a smaller step); glide:
    the final heading within ``heading_tol_deg`` and the dive not past the bottom of the
    band by more than 5 % of it; both: no actuator limit exceeded.
    """
    sp, fails = sc.spec, []
    if sc.mode == "cruise":
        for key, table_name in _STEP_TABLE.items():
            if f"m.{key}.overshoot_pct" not in rec:
                continue  # no step of this reference in the run
            # the step the metrics were taken on: the last change the run reached (a
            # heading's the shorter way round)
            last = closed_loop.last_step(getattr(sc, table_name), rec.get("m.sim_time_s", math.inf),
                                         heading=key == "heading_step")
            step = last.size if last is not None else 0.0
            settle = rec.get(f"m.{key}.settling_time_s")
            if settle is None or not math.isfinite(settle):
                fails.append(f"{key} not settled")
            ov_pct = rec.get(f"m.{key}.overshoot_pct")
            if ov_pct is not None:
                over, allowed = ov_pct / 100 * step, sp.max_overshoot_pct / 100 * max(step, SMALL_STEP[key])
                if over > allowed:
                    u = _STEP_UNIT[key]
                    fails.append(f"{key} overshoot {over:.3g} {u} > {allowed:.3g} {u} ({sp.max_overshoot_pct:g} % "
                                 f"of {max(step, SMALL_STEP[key]):.3g} {u})")
    else:
        g = sc.glide
        assert g is not None
        err = rec.get("m.heading_final_error_deg")
        if err is None or not err <= sp.heading_tol_deg:
            fails.append(f"heading error {err if err is not None else math.nan:.1f} deg > {sp.heading_tol_deg:g} deg")
        over = rec.get("m.depth_overshoot_bottom_m") or 0.0
        if over > 0.05 * (g.depth_bottom - g.depth_top):
            fails.append(f"dive {over:.1f} m past the band")
    if (rec.get("m.max_limit_violation") or 0.0) > 0.0:
        fails.append(f"actuator limit exceeded by {rec['m.max_limit_violation']:.2g}")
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


def fly_case(campaign: Campaign, case: Case, setup: tuple[Vehicle, Vehicle, Scenario] | None = None
             ) -> tuple[dict[str, Any], closed_loop.ClosedLoopResult | None]:
    """:func:`run_case`'s record and the closed-loop result (None if the run failed);
    ``setup`` the case's :func:`case_setup` if the caller has it (else made here)."""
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
        design, plant, sc = setup or case_setup(campaign, case)
        with threadpool_limits(limits=1, user_api="blas"):
            ctrl = _controller(design, sc, case.controller, campaign.build_options(case.controller))
            rec[TIMING_PREFIX + "design_s"] = time.perf_counter() - t0
            res = closed_loop.run(plant, sc, ctrl, guard=campaign_guard(sc))
    except DivergenceError as exc:
        rec.update(status="diverged", spec_failures=f"diverged: {exc.why}", diverged_t=exc.t,
                   error_type=type(exc).__name__, error_message=str(exc), error_where=_where(exc))
    except Exception as exc:  # noqa: BLE001  a failed run is a record, never the campaign's end
        rec.update(status="error", spec_failures="error", error_type=type(exc).__name__,
                   error_message=str(exc), error_where=_where(exc))
    else:
        # the attitude envelope the run used [deg], and the kind's own metrics (the MPC's:
        # how far past its soft pitch bound; a PID has no soft bound to be past)
        rec["m.pitch_max_deg"] = float(np.degrees(np.max(np.abs(res["theta"]))))
        rec["m.roll_max_deg"] = float(np.degrees(np.max(np.abs(res["phi"]))))
        rec.update(kinds.get(case.controller).own_metrics(sc, res))
        metrics = {k: v for k, v in res.metrics.items() if k != "wall_time_s"}
        _flatten("m.", metrics, rec)
        events = {k: v for k, v in res.events.items() if k not in _TIMING_EVENTS}
        _flatten("e.", events, rec)
        for k in _TIMING_EVENTS & set(res.events):
            rec[TIMING_PREFIX + k] = float(res.events[k])
        ok, why = meets_spec(sc, rec)
        rec.update(meets_spec=ok, spec_failures=why)
    rec[TIMING_PREFIX + "wall_s"] = time.perf_counter() - t0
    return rec, res
