"""The campaign report's table of the screen's input margins, on synthetic runs whose
answers are set by construction."""

from __future__ import annotations

import pytest

from petrel_ctrl.campaign.report import screen_margins


def _run(plant, dm, pm, met):
    return {"plant": plant, "controller": "pid", "screen.disk_margin": dm, "screen.phase_margin_deg": pm,
            "meets_spec": met}


def test_margins_by_plant_and_the_smallest_tenth():
    # plant a: disk margins 0.1 .. 2.0 (20 runs), phase margin 3 x; the two smallest fail
    a = [_run("a", 0.1 * (k + 1), 3.0 * (k + 1), k >= 2) for k in range(20)]
    # plant b: 10 runs all at 1.5 / 50 deg, all met; and one the screen could not judge
    b = [_run("b", 1.5, 50.0, True) for _ in range(10)] + [_run("b", None, None, False)]
    rows = {r["plant"]: r for r in screen_margins(a + b)}
    assert list(rows) == ["a", "b", "all"]
    ra = rows["a"]
    assert ra["runs"] == 20 and ra["without_margins"] == 0
    assert ra["disk_margin"]["min"] == pytest.approx(0.1)
    assert ra["disk_margin"]["median"] == pytest.approx(1.05)  # between the 10th and 11th
    # the 5th percentile of 0.1 .. 2.0 (linear interpolation): 0.1 + 0.05 * 19 * 0.1
    assert ra["disk_margin"]["p5"] == pytest.approx(0.195)
    assert ra["phase_margin_deg"]["min"] == pytest.approx(3.0) and ra["phase_margin_deg"]["median"] == pytest.approx(31.5)
    # the smallest tenth is the 2 runs that failed; all the rest met the spec
    assert ra["met_spec_lowest_tenth"] == 0.0 and ra["met_spec_rest"] == 1.0
    rb = rows["b"]
    assert rb["runs"] == 10 and rb["without_margins"] == 1
    assert rb["disk_margin"] == {"min": 1.5, "p5": 1.5, "median": 1.5}
    assert rb["met_spec_lowest_tenth"] == 1.0 and rb["met_spec_rest"] == 1.0
    al = rows["all"]
    assert al["runs"] == 30 and al["without_margins"] == 1
    # over all 30: the smallest tenth is 3 runs (0.1, 0.2, 0.3), one of which met the spec
    assert al["met_spec_lowest_tenth"] == pytest.approx(1 / 3)
    assert al["met_spec_rest"] == 1.0


def test_a_single_run_and_no_margins_at_all():
    one = screen_margins([_run("a", 0.4, 20.0, True)])
    assert one[0]["runs"] == 1 and one[0]["met_spec_lowest_tenth"] == 1.0 and one[0]["met_spec_rest"] is None
    none = screen_margins([_run("a", None, None, True), _run("a", float("nan"), 10.0, True)])
    assert none[0] == {"plant": "a", "runs": 0, "without_margins": 2}
    assert none[-1]["plant"] == "all" and none[-1]["runs"] == 0
