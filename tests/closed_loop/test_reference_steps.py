"""Which change of a reference table is the step the metrics and the spec judge: holds are
no step, a heading step is the shorter way round, and the spec's overshoot allowance is a
percentage of that step."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from petrel_ctrl import closed_loop as cl
from petrel_ctrl.campaign.runner import meets_spec
from petrel_ctrl.errors import InputError
from petrel_ctrl.scenario import load_scenario


@pytest.mark.parametrize("table, t_end, heading, expected", [
    (((0.0, 10.0), (50.0, 20.0)), math.inf, False, (50.0, 10.0, 20.0, 10.0)),
    # a hold after the step: the step is still the last change
    (((0.0, 10.0), (50.0, 20.0), (100.0, 20.0)), math.inf, False, (50.0, 10.0, 20.0, 10.0)),
    # two steps: the last one the run reaches
    (((0.0, 10.0), (50.0, 20.0), (100.0, 15.0)), math.inf, False, (100.0, 20.0, 15.0, 5.0)),
    (((0.0, 10.0), (50.0, 20.0), (100.0, 15.0)), 100.0, False, (50.0, 10.0, 20.0, 10.0)),
    # headings: across north the short way; a whole turn is a hold
    (((0.0, 350.0), (50.0, 10.0)), math.inf, True, (50.0, 350.0, 10.0, 20.0)),
    (((0.0, 0.0), (50.0, 90.0), (80.0, 450.0)), math.inf, True, (50.0, 0.0, 90.0, 90.0)),
    # as a depth, 350 -> 10 is a 340 step
    (((0.0, 350.0), (50.0, 10.0)), math.inf, False, (50.0, 350.0, 10.0, 340.0)),
])
def test_the_last_step(table, t_end, heading, expected):
    assert tuple(cl.last_step(table, t_end, heading)) == pytest.approx(expected)


@pytest.mark.parametrize("table, t_end", [(((0.0, 10.0),), math.inf), (((0.0, 10.0), (50.0, 10.0)), math.inf),
                                          (((0.0, 10.0), (50.0, 20.0)), 50.0)])
def test_no_step(table, t_end):
    assert cl.last_step(table, t_end) is None


def test_a_step_of_nothing_is_refused_by_name():
    t = np.arange(0.0, 10.0, 0.1)
    with pytest.raises(InputError, match=r"step_metrics: y0 = y1 = 3\.0"):
        cl.step_metrics(t, np.full_like(t, 3.0), 1.0, 3.0, 3.0, 0.02)
    with pytest.raises(InputError, match=r"10\.0 -> 370\.0 deg is no net turn"):
        cl.heading_step_metrics(t, np.full_like(t, 10.0), 1.0, 10.0, 370.0, 0.02)


def _heading_case(table):
    sc = load_scenario("cruise_heading_step")
    return dataclasses.replace(sc, heading_ref_deg=table)


def test_the_overshoot_allowance_is_a_share_of_the_short_heading_step():
    # 350 -> 10 deg is a 20 deg step; 10 % of it (the spec) is 2 deg, so 15 % of the step
    # (3 deg) is too much -- judged against 340 deg it would pass as 1/11 of the allowance
    sc = _heading_case(((0.0, 350.0), (20.0, 10.0)))
    assert sc.spec.max_overshoot_pct == 10.0
    rec = {"m.heading_step.overshoot_pct": 15.0, "m.heading_step.settling_time_s": 30.0, "m.sim_time_s": 300.0}
    ok, why = meets_spec(sc, rec)
    assert not ok and "heading_step overshoot 3 deg > 2 deg (10 % of 20 deg)" in why
    ok, why = meets_spec(sc, dict(rec, **{"m.heading_step.overshoot_pct": 9.0}))
    assert ok, why


def test_a_hold_after_the_step_does_not_shrink_the_allowance_to_the_small_step_floor():
    # 0 -> 90 deg then a hold at 90: the allowance is 10 % of 90 deg (9 deg), not of the
    # 10 deg floor for small steps (1 deg)
    sc = _heading_case(((0.0, 0.0), (20.0, 90.0), (200.0, 90.0)))
    rec = {"m.heading_step.overshoot_pct": 5.0, "m.heading_step.settling_time_s": 30.0, "m.sim_time_s": 300.0}
    assert meets_spec(sc, rec) == (True, "")


def test_a_run_whose_depth_table_ends_on_a_hold_has_the_step_metrics(r1):
    # 10 -> 30 m at 20 s, then "30 m" again at 60 s (a hold): the metrics are the 20 m
    # step's, finite, with no division by a zero step
    import warnings

    from petrel_ctrl import autopilots

    sc = load_scenario("cruise_depth_step")
    held = dataclasses.replace(sc, depth_ref=sc.depth_ref + ((60.0, 30.0),))
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        a = cl.run(r1, held, autopilots.pid_autopilot(r1, held), duration=120.0).metrics["depth_step"]
    b = cl.run(r1, sc, autopilots.pid_autopilot(r1, sc), duration=120.0).metrics["depth_step"]
    assert a == b
    assert math.isfinite(a["rise_time_s"]) and a["rise_time_s"] > 0


def test_a_step_outside_the_samples_is_refused_by_name():
    t = np.arange(0.0, 10.0, 0.1)
    with pytest.raises(InputError, match=r"step_metrics: no sample in \[t_step, t_end\] = \[20, 9\.9\] s \(the samples span \[0, 9\.9\] s\)"):
        cl.step_metrics(t, np.ones_like(t), 20.0, 0.0, 1.0, 0.02)
    with pytest.raises(InputError, match=r"heading_step_metrics: t_step = 20 s is outside the samples \[0, 9\.9\] s"):
        cl.heading_step_metrics(t, np.ones_like(t), 20.0, 0.0, 10.0, 0.02)


def test_the_step_ends_on_the_equivalent_nearest_the_final_heading():
    # a 0 -> 10 deg step whose heading runs away to 190.1 deg at the end (189.9 one sample
    # before): the nearest equivalent of 10 deg to the final heading is 370 deg, so the
    # heading never passed the target (no overshoot) and is 179.9 deg short of it
    t = np.arange(0.0, 100.0, 1.0)
    psi = np.where(t < 10.0, 0.0, np.minimum(189.9, 5.0 * (t - 10.0)))
    psi[-1] = 190.1
    m = cl.heading_step_metrics(t, psi, 10.0, 0.0, 10.0, 0.02)
    assert m["overshoot_pct"] == 0.0
    tail = psi[t >= t[-1] - 0.1 * (t[-1] - 10.0)]
    assert m["steady_state_error"] == pytest.approx(float(np.mean(np.abs(tail - 370.0))))
