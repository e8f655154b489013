"""A gain-scheduled cruise PID flies its schedule: at a measured speed at either end of the
schedule (0.8 and 2.0 m/s) every loop runs that end's design gains, and the thrust
feedforward is the trim thrust of the commanded speed; built without a schedule, the
autopilot keeps its one design's gains whatever the speed."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from petrel_ctrl import autopilots
from petrel_ctrl.signals import CONTROL_NAMES

LOOPS = ("pitch", "depth", "heading", "speed")


def _first_step_at(a, speed, tp, refs, meas):
    """Engage ``a`` at the trim and take its first step at a measured speed [m/s]."""
    a.start(meas, refs, tp.u)
    a.step(0.0, dataclasses.replace(meas, u=speed), refs)


@pytest.mark.parametrize("end", [0, -1])
def test_each_loop_runs_the_schedule_ends_design_at_its_speed(r1, at_trim, end):
    sc, tp, refs, meas = at_trim("cruise_speed_step", 2)
    a = autopilots.pid_autopilot(r1, sc, schedule=True)
    assert a.schedule is not None
    design = a.schedule.designs[end]
    # the end's design is not the 1.2 m/s one the autopilot was built from
    assert any(design.loops[k].gains.kp != a.gains.gains[k].kp for k in LOOPS)
    _first_step_at(a, float(a.schedule.speeds[end]), tp, refs, meas)
    for k in LOOPS:
        g, want = a.pids[k].gains, design.loops[k].gains
        assert (g.kp, g.ki, g.kd, g.t_f) == pytest.approx((want.kp, want.ki, want.kd, want.t_f), rel=1e-12)
    # the thrust feedforward at the commanded speed, between the designs' trim thrusts
    n = [d.trim.u[CONTROL_NAMES.index("n")] for d in a.schedule.designs]
    assert a.pids["speed"].u_ff == pytest.approx(float(np.interp(refs.speed, a.schedule.speeds, n)), rel=1e-12)


def test_without_a_schedule_the_gains_stay_the_designs(r1, at_trim):
    sc, tp, refs, meas = at_trim("cruise_speed_step", 2)
    a = autopilots.pid_autopilot(r1, sc)
    assert a.schedule is None
    before = {k: a.pids[k].gains for k in LOOPS}
    _first_step_at(a, 2.0, tp, refs, meas)
    assert {k: a.pids[k].gains for k in LOOPS} == before
