"""The robust PID tuner, against independent computations: the minimal realisation keeps
the transfer function, a loop's numbers equal the MIMO loop analysis', the modal step
response equals the iterated one, and on a plant set whose robust optimum is found by
brute force the tuner does at least as well and meets every constraint it claims on every
member."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from petrel_ctrl import autopilots, robust
from petrel_ctrl.control.pid import PIDGains
from petrel_ctrl.errors import InputError
from petrel_ctrl.loops import pid_controller
from petrel_ctrl.loops.lti import pid_matrices, sampled_plant
from petrel_ctrl.loops.sensitivity import analyse_loop
from petrel_ctrl.request import DesignRequest
from petrel_ctrl.robust import loop as rloop
from petrel_ctrl.robust import pidtune
from petrel_ctrl.scenario import load_scenario
from petrel_ctrl.signals import CONTROL_NAMES
from petrel_ctrl.trim import trim_cruise


def _freq(A, B, C, w, h=0.1):
    return np.array([C @ np.linalg.solve(np.exp(1j * x * h) * np.eye(len(A)) - A, B) for x in w])


def test_minimal_keeps_the_transfer_function_and_drops_what_the_loop_cannot_see():
    rng = np.random.default_rng(3)
    A1 = np.diag([0.9, 0.5]) + 0.05 * rng.standard_normal((2, 2))
    # a third state the input never reaches (an integrator, |z| = 1) and a fourth nobody sees
    A = np.zeros((4, 4))
    A[:2, :2], A[2, 2], A[3, 3], A[3, 0] = A1, 1.0, 0.7, 0.3
    B = np.array([[1.0], [0.5], [0.0], [0.2]])
    C = np.array([[1.0, -0.3, 0.4, 0.0]])
    Ar, Br, Cr = rloop.minimal(A, B, C)
    assert Ar.shape == (2, 2)
    w = np.logspace(-3, 1.4, 30)
    np.testing.assert_allclose(_freq(Ar, Br, Cr, w), _freq(A, B, C, w), rtol=1e-9, atol=1e-12)
    # what is left is the part the input reaches and the output sees: A1's modes, not the
    # integrator (1.0) or the unseen 0.7
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(Ar)), np.sort_complex(np.linalg.eigvals(A1)),
                               rtol=1e-9)


@pytest.fixture(scope="module")
def heading_case(r1):
    sc = load_scenario("cruise_depth_heading")
    req = DesignRequest.of(sc)
    design = autopilots.pid_design(r1, req)
    ds = robust.design_set("robust_cruise", samples=1, corners=0, seed=3)
    gains = {k: v.gains for k, v in design.loops.items()}
    return sc, req, design, ds, gains


def test_a_loops_numbers_equal_the_mimo_loop_analysis(heading_case):
    """The heading loop with the others closed: its closed-loop radius is the full MIMO
    loop's, its disk margin the loop-at-a-time input margin at delta_v (analyse_loop, on
    its own, denser grid: 1 %)."""
    sc, req, design, ds, gains = heading_case
    plants = rloop.loop_plants(ds, req, "heading", design.h, gains)
    K = pid_controller(design)
    for m, p in zip(ds.members, plants):
        e = rloop.evaluate_loop(gains["heading"], p, design.h, True, 0.02, rloop.RobustTargets(),
                                  rloop.frequency_grid(design.h))
        tp = trim_cruise(m.vehicle, req.speed, depth=req.depth)
        a = analyse_loop(sampled_plant(tp, design.h, CONTROL_NAMES, K.measured), K)
        assert e.spectral_radius == pytest.approx(a.spectral_radius, rel=1e-9)
        dm = next(c.disk.alpha for c in a.inputs if c.channel == "delta_v")
        assert e.disk_margin == pytest.approx(dm, rel=0.01)


def test_the_modal_step_equals_the_iterated_step(heading_case):
    sc, req, design, ds, gains = heading_case
    p = rloop.loop_plants(ds, req, "heading", design.h, gains)[0]
    A, B, _ = rloop._close_with(p.A, p.B, p.C, *pid_matrices(gains["heading"], design.h, gyro=True)[:4])
    C = np.hstack([p.C[:1], np.zeros((1, A.shape[0] - p.A.shape[0]))])
    modal = rloop._responses(A, B, C, 1500)[:, 0]
    np.testing.assert_allclose(modal, rloop._iterate(A, B, C, 1500), rtol=1e-7, atol=1e-9)


def _plants(h):
    """Two first-order lags with an integrator (heading-like), gains 1 and 1.6, poles 0.9 and 0.8."""
    out = []
    for label, k, a in (("slow", 1.0, 0.9), ("fast", 1.6, 0.8)):
        A = np.array([[a, 0.0], [h, 1.0]])   # x1: rate, x2: angle
        B = np.array([[k * (1 - a)], [0.0]])
        C = np.array([[0.0, 1.0]])
        out.append(rloop.LoopPlant(label, A, B, C, 1.0, (0.001,)).with_response(rloop.frequency_grid(h), h))
    return out


def test_the_tuner_matches_brute_force_and_meets_what_it_claims():
    h = 0.5
    plants = _plants(h)
    t = rloop.RobustTargets(disk_floor=0.55, overshoot_pct=8.0, settle_max=150.0, noise_ratio=5.0)
    start = PIDGains(kp=0.5, ki=0.01, kd=0.0, t_f=0.0, b=1.0)
    res = pidtune.tune_loop("toy", start, plants, h, gyro=False, band=0.02, derivative_filter=5.0, targets=t,
                            seed=1, restarts=3, maxiter=300)

    def worst(g):
        evs = [rloop.evaluate_loop(g, p, h, False, 0.02, t, rloop.frequency_grid(h)) for p in plants]
        return (max(e.iae for e in evs) if pidtune._met(tuple(evs), t) else math.inf), evs

    best = math.inf
    for kp, ki, b in itertools.product(np.geomspace(0.05, 3.0, 16), np.geomspace(1e-3, 0.3, 12),
                                       np.linspace(0.0, 1.0, 6)):
        best = min(best, worst(PIDGains(kp=kp, ki=ki, kd=0.0, t_f=0.0, b=b))[0])
    assert math.isfinite(best)
    value, evs = worst(res.gains)
    assert res.feasible and value <= best * 1.01
    # every constraint it claims, on every member
    for e in evs:
        assert e.spectral_radius < 1
        assert e.disk_margin >= t.disk_floor * (1 - pidtune.MET_TOLERANCE)
        assert e.overshoot_pct <= t.overshoot_pct * (1 + pidtune.MET_TOLERANCE)
        assert e.settling_s <= t.settle_max and e.disturbance_settling_s <= t.settle_max
    # reproducible from its seed
    again = pidtune.tune_loop("toy", start, plants, h, gyro=False, band=0.02, derivative_filter=5.0, targets=t,
                              seed=1, restarts=3, maxiter=300)
    assert again.gains == res.gains


def test_the_binding_member_is_the_one_of_least_slack():
    h = 0.5
    plants = _plants(h)
    t = rloop.RobustTargets()
    g = PIDGains(kp=0.8, ki=0.02, kd=0.0, t_f=0.0, b=1.0)
    evs = tuple(rloop.evaluate_loop(g, p, h, False, 0.02, t, rloop.frequency_grid(h)) for p in plants)
    b = pidtune._binding(evs, t)
    worst_ov = max(evs, key=lambda e: e.overshoot_pct)
    assert b["overshoot_pct"]["member"] == worst_ov.label
    assert b["overshoot_pct"]["slack"] == pytest.approx(t.overshoot_pct - worst_ov.overshoot_pct)


@pytest.mark.parametrize(("kw", "match"), [
    (dict(disk_floor=0.0), r"disk_floor = 0\.0"),
    (dict(overshoot_pct=float("nan")), r"overshoot_pct = nan"),
    (dict(settle_max=-1.0), r"settle_max = -1\.0"),
])
def test_bad_targets_are_named(kw, match):
    with pytest.raises(InputError, match=match):
        rloop.RobustTargets(**kw)


def test_the_glide_is_refused_until_it_is_built(r1):
    ds = robust.design_set("robust_cruise", samples=0)
    with pytest.raises(InputError, match="the robust PID tuner tunes the cruise autopilot"):
        pidtune.tune_robust_cruise(r1, load_scenario("glide_sawtooth"), ds)



def test_the_tradeoff_never_gets_worse_as_the_floor_drops(r1):
    """Each laxer floor starts from the stricter one's gains, met there: its worst IAE is no
    larger (a curve a user reads as the price of margin)."""
    ds = robust.design_set("robust_cruise", samples=0)
    rows = pidtune.tradeoff(r1, load_scenario("cruise_depth_heading"), ds, "speed", (0.5, 0.9, 1.2),
                            restarts=0, maxiter=60)
    assert [r["disk_floor"] for r in rows] == [0.5, 0.9, 1.2]
    met = [r for r in rows if r["feasible"]]
    assert met
    for lax, strict in zip(met, met[1:]):
        assert lax["worst_iae_s"] <= strict["worst_iae_s"] * (1 + 1e-9)
    for r in met:
        assert r["worst_disk_margin"] >= r["disk_floor"] * (1 - pidtune.MET_TOLERANCE)
