"""The design request: what a scenario and a mission leg hand a controller kind.

A scenario's request holds only what a design reads, so scenarios that differ in how they
are flown (references, current, seed) share one design; a mission leg's request designs the
same controller as a scenario at the same trim; a kind is handed a request whatever it is
called with; bad requests are refused, naming the value."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from petrel_ctrl import kinds
from petrel_ctrl.errors import InputError
from petrel_ctrl.mission import load_mission
from petrel_ctrl.mission.design import leg_request
from petrel_ctrl.request import DesignRequest
from petrel_ctrl.scenario import Current, Noise, load_scenario



def test_a_scenario_request_holds_what_a_design_reads_and_nothing_it_flies():
    sc = load_scenario("cruise_depth_heading")
    req = DesignRequest.of(sc)
    assert (req.mode, req.dt, req.speed, req.depth) == (sc.mode, sc.dt, sc.initial_speed, sc.initial_depth)
    assert req.noise == sc.noise and req.mpc == sc.mpc and req.pitch_bound_deg == sc.pitch_bound_deg
    assert DesignRequest.of(req) is req
    flown_otherwise = dataclasses.replace(sc, name="other", seed=sc.seed + 1, depth_ref=((0.0, 10.0), (5.0, 60.0)),
                                          current=Current(speed_surface=0.3))
    other = DesignRequest.of(flown_otherwise)
    assert other == req and hash(other) == hash(req)  # one design for both (the caches' key)
    assert other.origin != req.origin  # the origin names it, and is not part of the design
    # what a design reads is in the key
    assert DesignRequest.of(dataclasses.replace(sc, dt=0.2)) != req
    assert DesignRequest.of(dataclasses.replace(sc, noise=Noise(depth=0.1))) != req


def test_a_kind_is_handed_a_request_whether_given_a_scenario_or_a_request(r1):
    sc = load_scenario("cruise_depth_step")
    for name in ("pid", "lqi"):
        a = kinds.get(name).design_loops(r1, sc, r1)
        b = kinds.get(name).design_loops(r1, DesignRequest.of(sc), r1)
        for la, lb in zip(a, b, strict=True):
            assert la.phase == lb.phase
            np.testing.assert_array_equal(la.controller.sys.A, lb.controller.sys.A)
            np.testing.assert_array_equal(la.controller.sys.B, lb.controller.sys.B)


@pytest.mark.parametrize("kind", ["pid", "lqi"])
def test_a_mission_leg_designs_the_controller_a_scenario_at_its_trim_does(r1, kind):
    """glide_then_sprint's cruise leg's request (1.6 m/s at 30 m) and a cruise scenario
    moved to that trim give one and the same design; so do its glide leg's (30 deg, 0.5 kg,
    10-100 m) and a glide scenario's."""
    m = load_mission("glide_then_sprint")
    glide_leg, cruise_leg = m.legs[:2]
    sc = load_scenario("cruise_depth_step")
    sc = dataclasses.replace(sc, initial_speed=1.6, initial_depth=30.0, noise=m.noise, dt=0.5)
    req = leg_request(m, cruise_leg, 0.5)
    assert req == DesignRequest.of(sc)
    assert "glide_then_sprint" in req.origin
    g = load_scenario("glide_sawtooth")
    g = dataclasses.replace(g, initial_depth=10.0, noise=m.noise, dt=0.5,
                            glide=dataclasses.replace(g.glide, path_angle_deg=30.0, m0=0.5, depth_top=10.0,
                                                      depth_bottom=100.0, heading_deg=0.0, yos=1))
    greq = leg_request(m, glide_leg, 0.5)
    assert greq == DesignRequest.of(g)
    for r, s in ((req, sc), (greq, g)):
        a, b = kinds.get(kind).design_loops(r1, r, r1), kinds.get(kind).design_loops(r1, s, r1)
        for la, lb in zip(a, b, strict=True):
            np.testing.assert_array_equal(la.controller.sys.D, lb.controller.sys.D)


@pytest.mark.parametrize(("kw", "match"), [
    (dict(mode="hover"), r"mode = 'hover': expected 'cruise' or 'glide'"),
    (dict(dt=-0.1), r"dt = -0\.1"),
    (dict(dt=float("nan")), r"dt = nan"),
    (dict(speed=None), r"a cruise design needs a speed"),
    (dict(speed=0.0), r"speed = 0\.0"),
    (dict(mode="glide", speed=None), r"a glide design needs its \[glide\]"),
])
def test_a_bad_request_is_refused_naming_the_value(kw, match):
    sc = load_scenario("cruise_depth_step")
    base = dict(origin="a test", mode="cruise", dt=0.1, speed=1.5, depth=10.0, glide=None, noise=sc.noise)
    with pytest.raises(InputError, match=match):
        DesignRequest(**{**base, **kw})


def test_only_a_scenario_or_a_request_makes_a_request():
    with pytest.raises(InputError, match="expected a Scenario or a DesignRequest, got dict"):
        DesignRequest.of({"mode": "cruise"})
