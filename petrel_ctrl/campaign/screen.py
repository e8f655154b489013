"""The linear robust screen: each sampled plant's linearisation closed by the nominal
controller, for every sample in a fraction of a nonlinear run's time.

Each controller kind screens its own way (its ``screen`` in :mod:`petrel_ctrl.kinds`: the
PID's continuous loops closed one at a time on the plant's linearisation, the MPC's
discrete LTI form with its estimator on the sampled plant, judged in the z-plane); every
screen gives ``stable`` and the smallest loop-at-a-time input margins ``disk_margin`` and
``phase_margin_deg`` (both 0 when the closed loop is unstable).  The loop review
(``petrel-ctrl review``) adds the multi-loop and output margins.

What it cannot see: saturation, the constraints, the reference governor, mode switches,
large-signal nonlinearity; the campaign report compares its verdict with the nonlinear runs.
"""

from __future__ import annotations

import time
from typing import Any

from threadpoolctl import threadpool_limits

from .. import kinds
from ..kinds.pid import pid_closed_loop
from .cases import Case
from .runner import TIMING_PREFIX, case_setup, fly_case
from .spec import Campaign

__all__ = ["pid_closed_loop", "screen_case", "run_and_screen", "fly_and_screen", "SCREEN_PREFIX"]

SCREEN_PREFIX = "screen."


def screen_case(campaign: Campaign, case: Case, setup: tuple[Any, Any, Any] | None = None) -> dict[str, Any]:
    """The screen of one case's plant and controller (its kind's ``screen``, every key
    prefixed ``screen.``): ``screen.stable``, the smallest input margins
    ``screen.disk_margin`` [-] and ``screen.phase_margin_deg`` [deg], and the kind's own
    figures (PID ``screen.max_real`` [1/s]; MPC ``screen.max_abs_z`` and
    ``screen.max_abs_z_state_feedback``, with and without its estimator); or
    ``screen.error`` when the plant has no trim or linearisation there.  ``setup``: the
    case's (design model, plant, scenario) as it was flown (:func:`fly_and_screen`), else
    made here."""
    out: dict[str, Any] = {"case_id": case.case_id}
    try:
        design_v, plant, sc = setup or case_setup(campaign, case)
        # one BLAS thread, as the run itself and Dask's workers: a threaded BLAS sums in
        # another order, and the serial executor's screen of a case differed from a
        # worker's in the last bits (an MPC state-feedback radius, 1e-15)
        with threadpool_limits(limits=1, user_api="blas"):
            r = kinds.get(case.controller).screen(design_v, plant, sc, **campaign.build_options(case.controller))
        out.update({SCREEN_PREFIX + k: v for k, v in r.items()})
        out[SCREEN_PREFIX + "error"] = ""
    except Exception as exc:  # noqa: BLE001  a plant the screen cannot judge is recorded, not fatal
        out.update({SCREEN_PREFIX + "stable": None, SCREEN_PREFIX + "error": f"{type(exc).__name__}: {exc}"[:300]})
    return out


def fly_and_screen(campaign: Campaign, case: Case) -> tuple[dict[str, Any], Any]:
    """The nonlinear run's record with the case's screen merged in, and the closed-loop
    result (None if the run failed).  The screen is handed the plant and scenario the run
    flew, not a second setup of the case."""
    try:
        setup = case_setup(campaign, case)
    except Exception:  # noqa: BLE001  each of the run and the screen records the setup's error itself
        setup = None
    rec, res = fly_case(campaign, case, setup)
    t0 = time.perf_counter()
    scr = screen_case(campaign, case, setup)
    scr.pop("case_id")
    rec.update(scr)
    rec[TIMING_PREFIX + "screen_s"] = time.perf_counter() - t0
    return rec, res


def run_and_screen(campaign: Campaign, case: Case) -> dict[str, Any]:
    """A campaign task: :func:`fly_and_screen`'s record (the result stays on the worker)."""
    return fly_and_screen(campaign, case)[0]
