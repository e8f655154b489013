"""The cruise gain schedule across the envelope (robust.schedule): at a node its loops are
the point design's (against the trim family's rescheduled analysis, computed another way),
between nodes the gains are the linear interpolation, the workbench's schedule holds the
review's floor on a grid three times as dense as the stability report's on both readings,
and the verdict is computed from what was analysed."""

from __future__ import annotations

import math

import numpy as np
import pytest

from petrel_ctrl import loops
from petrel_ctrl.errors import InputError
from petrel_ctrl.request import DesignRequest
from petrel_ctrl.robust import schedule as rs
from petrel_ctrl.scenario import load_scenario

#: the stability report's cruise trim family
REPORT_SPEEDS = loops.ENVELOPE["cruise"]


@pytest.fixture(scope="module")
def req():
    return DesignRequest.of(load_scenario("cruise_depth_heading"))


@pytest.fixture(scope="module")
def sched(r1, req):
    return rs.nominal_schedule(r1, req)


def test_dense_speeds_split_each_interval():
    assert rs.dense_speeds((1.0, 1.3, 2.2), 3) == pytest.approx((1.0, 1.1, 1.2, 1.3, 1.6, 1.9, 2.2), abs=1e-12)
    assert rs.dense_speeds((1.0, 2.0), 1) == (1.0, 2.0)
    assert len(rs.dense_speeds(REPORT_SPEEDS, 3)) == 3 * (len(REPORT_SPEEDS) - 1) + 1


@pytest.mark.parametrize("speeds, factor, match", [
    ((1.0,), 3, r"^speeds = \[1\.0\]: expected at least two increasing speeds \[m/s\]$"),
    ((1.0, 1.0), 3, r"^speeds = \[1\.0, 1\.0\]: expected at least two increasing"),
    ((1.0, math.nan), 3, r"^speeds = nan: expected"),
    ((1.0, 2.0), 0, r"^factor = 0: expected an integer in \[1, 1000\]$"),
    ((1.0, 2.0), 2.0, r"^factor = 2\.0: expected an integer"),
])
def test_dense_speeds_refuse_what_is_not_a_grid(speeds, factor, match):
    with pytest.raises(InputError, match=match):
        rs.dense_speeds(speeds, factor)


def test_at_a_node_the_loops_are_the_point_designs(r1, req, sched):
    """At each node the interpolated gains are the node design's, so the loops analysed are
    the trim family's rescheduled design there (loops.envelope_margins, which designs anew)."""
    sc = load_scenario("cruise_depth_heading")
    nodes = [float(v) for v in sched.speeds[1:3]]
    env = loops.envelope_margins(r1, sc, "pid", nodes, scheduled=True)
    rows = rs.schedule_margins(r1, sched, req, nodes)
    for row, e in zip(rows, env):
        assert row.verdict == e["verdict"] == "stable"
        assert row.multiloop_input == pytest.approx(e["multiloop_input_disk_margin"], rel=1e-9)
        assert row.multiloop_output == pytest.approx(e["multiloop_output_disk_margin"], rel=1e-9)
        assert row.min_break_margin <= e["input_disk_margin"] + 1e-12  # the outputs' breaks are in it too


def test_between_nodes_the_gains_are_interpolated_linearly(req, sched):
    v0, v1 = float(sched.speeds[0]), float(sched.speeds[1])
    mid = rs.schedule_gains(sched, req, 0.25 * v0 + 0.75 * v1)
    assert mid.trims == {"cruise": {"speed": pytest.approx(0.25 * v0 + 0.75 * v1)}}
    for loop, g in mid.gains.items():
        a, b = sched.designs[0].loops[loop].gains, sched.designs[1].loops[loop].gains
        for k in ("kp", "ki", "kd", "t_f"):
            assert getattr(g, k) == pytest.approx(0.25 * getattr(a, k) + 0.75 * getattr(b, k), rel=1e-12)


@pytest.mark.slow  # 16 speeds on two readings: about 30 s
@pytest.mark.parametrize("plant", ["r1", "reading_b"])
def test_the_schedule_holds_the_floor_on_a_grid_three_times_as_dense_as_the_reports(r1, req, sched, plant, request):
    """Issue 36: one cruise schedule with every loop break's disk margin >= 0.5 at every
    trim of the stability report and on a grid three times as dense, designed on R1 and
    closed on R1 and on reading B (a plant that is not the design model)."""
    pv = request.getfixturevalue(plant)
    c = rs.check_schedule(r1, sched, req, rs.dense_speeds(REPORT_SPEEDS, 3), plant_vehicle=pv)
    assert len(c.rows) == 16 and all(r.verdict == "stable" for r in c.rows)
    assert {r.speed for r in c.rows} >= set(REPORT_SPEEDS)
    assert c.verdict == "pass" and c.worst.min_break_margin >= 0.5
    assert all(r.multiloop_input >= 0.5 for r in c.rows)  # the review's pass floor at the inputs too
    assert c.summary()["worst_break_margin"] == min(r.min_break_margin for r in c.rows)


def test_a_speed_without_a_trim_is_incomplete_not_a_pass(r1, req, sched):
    c = rs.check_schedule(r1, sched, req, (1.5, 3.0))
    good, bad = c.rows
    assert good.verdict == "stable" and bad.verdict == "incomplete"
    assert "TrimError" in bad.reason and math.isnan(bad.min_break_margin)
    assert c.verdict == "incomplete" and c.worst is good


def test_the_verdict_is_the_rows():
    row = rs.SpeedRow(1.0, "stable", 0.6, "input delta_h", 0.7, 0.3, 0.9)
    assert rs.ScheduleCheck((1.0, 2.0), 0.5, (row,)).verdict == "pass"
    assert rs.ScheduleCheck((1.0, 2.0), 0.65, (row,)).verdict == "fail"
    unstable = rs.SpeedRow(1.5, "unstable", 0.9, "input n", 0.9, 0.9, 1.01)
    c = rs.ScheduleCheck((1.0, 2.0), 0.5, (row, unstable))
    assert c.verdict == "fail" and c.worst is unstable
    assert rs.ScheduleCheck((1.0, 2.0), 0.5, ()).verdict == "incomplete"


def test_refusals_name_the_value(r1, req, sched):
    with pytest.raises(InputError, match=r"^floor = 1\.5: expected a disk margin in \(0, 1\)$"):
        rs.check_schedule(r1, sched, req, (1.0,), floor=1.5)
    with pytest.raises(InputError, match=r"^speed = nan: expected"):
        rs.schedule_margins(r1, sched, req, (np.nan,))
    glide = DesignRequest.of(load_scenario("glide_sawtooth"))
    with pytest.raises(InputError, match=r"is a glide request: the gain schedule is the cruise autopilot's$"):
        rs.schedule_margins(r1, sched, glide, (1.0,))
