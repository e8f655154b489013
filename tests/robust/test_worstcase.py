"""Worst-case analysis: each member's numbers are the single-plant loop analysis', the
worst member per criterion is the extreme one, an unanalysable member makes the verdict
incomplete, and the margin search's steps find known answers."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from petrel_ctrl import kinds, robust
from petrel_ctrl.robust import worstcase
from petrel_ctrl.robust.loop import _reference_step, unit_step
from petrel_ctrl.robust.designset import Member
from petrel_ctrl.scenario import load_scenario


@pytest.fixture(scope="module")
def small(r1):
    # the two readings' nominal sets: the worst of two plants is still a choice between them
    return robust.design_set("robust_cruise", samples=0), load_scenario("cruise_depth_heading")


@pytest.mark.parametrize("controller", ["pid", "lqi"])
def test_each_members_numbers_are_the_single_plant_analysis(r1, small, controller):
    ds, sc = small
    rv = robust.robust_review(controller, r1, sc, ds)
    assert rv.all_stable is True and len(rv.members) == len(ds.members)
    for m, res in zip(ds.members, rv.members):
        (d,) = kinds.get(controller).design_loops(r1, sc, m.vehicle)
        a = d.analyse()
        assert res.label == m.label
        assert res.spectral_radius == pytest.approx(a.spectral_radius, rel=1e-12)
        assert res.input_disk_margin == pytest.approx(min(c.disk.alpha for c in a.inputs), rel=1e-12)
        assert 0 <= res.overshoot_pct["heading"] and math.isfinite(res.settling_s["depth"])
    w = rv.worst()
    assert w["spectral_radius"]["value"] == max(r.spectral_radius for r in rv.members)
    assert w["input_disk_margin"]["value"] == min(r.input_disk_margin for r in rv.members)
    assert w["heading_overshoot_pct"]["value"] == max(r.overshoot_pct["heading"] for r in rv.members)


def test_the_step_metrics_are_a_first_order_lags_closed_form():
    # y_k = 1 - a^k: no overshoot, settles into 2 % after ln(0.02) / ln(a) steps
    a, h = 0.9, 0.5
    y = unit_step(np.array([[a]]), np.array([[1 - a]]), np.array([[1.0]]), 400)
    np.testing.assert_allclose(y, 1 - a ** np.arange(401), atol=1e-12)
    ov, st = _reference_step(y, h, 0.02)
    iae = float(np.sum(np.abs(y - 1.0)) * h)
    k = math.ceil(math.log(0.02) / math.log(a))
    assert ov == 0.0 and st == pytest.approx(k * h)
    assert iae == pytest.approx(h / (1 - a), rel=1e-6)
    # a response still outside the band at the window's end has not settled: inf
    assert _reference_step(y[:k - 1], h, 0.02)[1] == math.inf


def test_an_unanalysable_member_makes_the_verdict_incomplete(r1, small):
    ds, sc = small
    # a propeller limited to 1 rev/s cannot cruise at the scenario's 1.5 m/s: no trim
    lo, hi = list(r1.limits.lower), list(r1.limits.upper)
    lo[3], hi[3] = -1.0, 1.0
    broken = dataclasses.replace(r1, limits=dataclasses.replace(r1.limits, lower=tuple(lo), upper=tuple(hi)))
    ds2 = dataclasses.replace(ds, members=(*ds.members[:1], Member("weak", "petrel", (), (), broken)))
    rv = robust.robust_review("pid", r1, sc, ds2)
    assert rv.all_stable is None
    failed = [m for m in rv.members if m.error]
    assert [m.label for m in failed] == ["weak"] and "Trim" in failed[0].error
    assert rv.summary()["members_failed"] == ["weak"]


def test_the_ray_search_finds_the_crossing_and_stops_at_an_invalid_plant():
    t, reach, bad = worstcase._first_unstable(lambda k: k / 1.37, 3.0, 0.01)
    assert 1.36 <= t < 1.37 <= bad <= t + 0.01 and reach == t
    assert worstcase._first_unstable(lambda k: 0.5, 3.0, 0.01) == (None, 3.0, None)
    # no valid plant past 0.6: searched to the last valid step (0.5), nothing claimed beyond
    assert worstcase._first_unstable(lambda k: math.nan if k > 0.6 else 0.1, 3.0, 0.01) == (None, 0.5, None)


def test_the_corner_search_climbs_to_the_worst_corner():
    w = np.array([1.0, -2.0, 0.5, -0.1])
    corner = worstcase._worst_corner(lambda q: float(w @ q), np.array([0.4, 0.6, 0.2, 0.55]))
    np.testing.assert_array_equal(corner, (w > 0).astype(float))


def test_the_margin_is_searched_even_from_a_set_of_nominals_and_its_point_is_unstable(r1):
    """A set with no member off the box's centre is searched from seeded random corners
    (never a margin claimed from nothing); the point it reports is unstable, and the same
    direction at the margin's scaling is stable."""
    sc = load_scenario("cruise_depth_heading")
    ds = robust.design_set("robust_cruise", samples=0, seed=2)
    sm = robust.stability_margin("pid", r1, sc, ds, starts=1, k_max=2.0, tol=0.05)
    assert sm.evaluations > 0
    if sm.at_least:
        assert sm.k <= 2.0 and sm.why
        return
    (d,) = kinds.get("pid").design_loops(r1, sc, robust.box_plant(ds, sm.alternative, np.asarray(sm.q)))
    assert not d.analyse().stable
    direction = np.asarray(sm.q) - 0.5
    inside = 0.5 + direction * sm.k / np.max(np.abs(direction)) / 2  # the same ray at the margin's scaling
    (d,) = kinds.get("pid").design_loops(r1, sc, robust.box_plant(ds, sm.alternative, inside))
    assert d.analyse().stable
