"""The contract every registered controller kind keeps (as osqp-python's conftest runs every
test on every backend): each test below runs on every entry of ``petrel_ctrl.kinds.KINDS``,
through the registry's interface only, so a new kind is held to all of it by its one line
in the registry.

* its LTI form (``fixed_phase``) gives the commands its own ``step`` gives, on the sampled
  linear plant, for a small reference step (no limit binding);
* flown on a plant that is not its design model (reading B, designed on R1) through a
  large depth and heading step, every command is finite, inside Table 3 and within the
  actuator rate limits;
* engaged at the trim with the references at the trim, its first command is the trim's;
* its loops, review, screen and own metrics have the shapes and names the workbench reads.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from petrel_ctrl import closed_loop, kinds
from petrel_ctrl.control.interface import Measurement, References
from petrel_ctrl.errors import InputError
from petrel_ctrl.loops import STATUSES, Review, sampled_plant
from petrel_ctrl.model import dynamics
from petrel_ctrl.scenario import load_scenario
from petrel_ctrl.signals import CONTROL_NAMES, STATE_INDEX

KINDS = list(kinds.KINDS)
MEAS = ("z", "phi", "theta", "psi", "u", "q", "r")
#: the scenario of each mode; the glide's designs cost seconds each, so its cases are slow
SCENARIOS = [pytest.param("cruise_depth_heading", id="cruise"),
             pytest.param("glide_sawtooth", id="glide", marks=pytest.mark.slow)]


def _measurement(tp, y: dict[str, float], z_drift: float = 0.0) -> Measurement:
    """The noise-free measurement of trim + deviations ``y`` (states, <control>_actual),
    the depth moved by ``z_drift`` [m] (a glide trim sinks)."""
    g = lambda n: float(tp.x[STATE_INDEX[n]]) + y.get(n, 0.0)
    act = tp.u + np.array([y.get(f"{c}_actual", 0.0) for c in CONTROL_NAMES])
    return Measurement(z=g("z") + z_drift, phi=g("phi"), theta=g("theta"), psi=g("psi"), u=g("u"), q=g("q"),
                       r=g("r"), act=act)


def _trim_refs(tp, mode: str) -> References:
    psi = float(tp.x[STATE_INDEX["psi"]])
    if mode == "glide":
        return References(depth=math.nan, heading=psi, speed=math.nan)
    return References(depth=float(tp.x[STATE_INDEX["z"]]), heading=psi, speed=float(tp.x[STATE_INDEX["u"]]))


def test_the_registry_names_its_kinds_and_refuses_others():
    assert KINDS and all(kinds.KINDS[n].name == n for n in KINDS)
    assert kinds.NAMES == tuple(KINDS)
    assert kinds.get("pid") is kinds.KINDS["pid"]
    for bad in ("PID", "lqr", "", None, ["pid"]):
        with pytest.raises(InputError) as e:
            kinds.get(bad)
        assert str(e.value) == f"controller = {bad!r}: expected one of {', '.join(map(repr, KINDS))}"


@pytest.mark.parametrize("scenario", SCENARIOS)
@pytest.mark.parametrize("name", KINDS)
def test_the_lti_form_is_the_controllers_step(r1, name, scenario):
    """The controller held in its first phase and its LTI form, fed the same samples of the
    sampled linear plant they close, give the same commands to 1e-6 of their excursion."""
    kind = kinds.get(name)
    sc = load_scenario(scenario)
    ap, K = kind.fixed_phase(r1, sc)
    tp, h = K.trim, K.h
    assert ap.name == name and ap.mode == sc.mode and h == pytest.approx(sc.dt)
    P = sampled_plant(tp, h, CONTROL_NAMES, MEAS + tuple(f"{c}_actual" for c in CONTROL_NAMES))
    z_rate = float(np.asarray(dynamics(r1)(tp.x, tp.u)[0]).ravel()[STATE_INDEX["z"]])  # a glide trim sinks
    start = _trim_refs(tp, sc.mode)
    d = {"ref:z": 0.02, "ref:psi": math.radians(0.5), "ref:u": 0.01} if sc.mode == "cruise" else \
        {"ref:psi": math.radians(0.5)}
    refs = References(depth=start.depth + d.get("ref:z", 0.0), heading=start.heading + d["ref:psi"],
                      speed=start.speed + d.get("ref:u", 0.0))
    ap.start(_measurement(tp, {}), start, tp.u)
    x, xi = np.zeros(P.nstates), np.zeros(K.sys.nstates)
    k = [CONTROL_NAMES.index(c) for c in K.commands]
    rate = np.asarray(r1.actuators.rate)
    lo, hi = np.asarray(r1.limits.lower), np.asarray(r1.limits.upper)
    U_ap, U_lti, u_last = [], [], tp.u.copy()
    for step in range(int(60 / h)):
        y = dict(zip(P.output_labels, P.C @ x))
        u = ap.step(step * h, _measurement(tp, y, z_rate * step * h), refs)
        # the premise: no limit or rate bound reached, so the controller is linear
        assert np.all(u > lo) and np.all(u < hi) and np.all(np.abs(u - u_last) < rate * h)
        w = np.r_[[y[n] for n in K.measured], [d.get(n, 0.0) for n in K.references]]
        U_lti.append(K.sys.C @ xi + K.sys.D @ w)
        xi = K.sys.A @ xi + K.sys.B @ w
        U_ap.append((u - tp.u)[k])
        x = P.A @ x + P.B @ (u - tp.u)
        u_last = u
    U_ap, U_lti = np.array(U_ap), np.array(U_lti)
    scale = np.max(np.abs(U_ap), axis=0)
    moved = scale > 1e-9  # a command the step does not excite is round-off (1e-16) in both
    assert np.any(moved)
    err = np.max(np.abs(U_ap - U_lti), axis=0)
    assert np.all(err[moved] / scale[moved] < 1e-6) and np.all(err[~moved] < 1e-9)


@pytest.mark.parametrize("scenario", SCENARIOS)
@pytest.mark.parametrize("name", KINDS)
def test_engaged_at_the_trim_it_commands_the_trim(r1, name, scenario):
    kind = kinds.get(name)
    sc = load_scenario(scenario)
    ctrl = kind.build(r1, sc)
    tp = closed_loop.initial_trim(r1, sc)
    refs = _trim_refs(tp, sc.mode)
    ctrl.start(_measurement(tp, {}), refs, tp.u)
    u = ctrl.step(0.0, _measurement(tp, {}), refs)
    span = np.asarray(r1.limits.upper) - np.asarray(r1.limits.lower)
    assert np.all(np.abs(u - tp.u) <= 1e-6 * span)


@pytest.mark.parametrize("name", KINDS)
def test_off_design_large_steps_keep_the_limits_and_rates(r1, reading_b, name):
    """Designed on R1, flown on reading B through a 40 m dive and a 120 deg turn at once:
    every command finite, inside Table 3 and within each actuator's rate per sample."""
    kind = kinds.get(name)
    sc = load_scenario("cruise_depth_heading")
    d0, psi0 = sc.depth_ref[0][1], sc.heading_ref_deg[0][1]
    sc = dataclasses.replace(sc, depth_ref=((0.0, d0), (2.0, d0 + 40.0)),
                             heading_ref_deg=((0.0, psi0), (2.0, psi0 + 120.0)))
    res = closed_loop.run(reading_b, sc, kind.build(r1, sc), duration=60.0)
    U = np.asarray(res.u)
    assert np.all(np.isfinite(U)) and np.all(np.isfinite(res.x))
    lo, hi = np.asarray(r1.limits.lower), np.asarray(r1.limits.upper)
    assert np.all(U >= lo - 1e-12) and np.all(U <= hi + 1e-12)
    rate = np.asarray(r1.actuators.rate) * sc.dt
    assert np.all(np.abs(np.diff(U, axis=0)) <= rate * (1 + 1e-9) + 1e-12)
    assert np.max(np.abs(np.diff(U[:, CONTROL_NAMES.index("delta_h")]))) > 0  # it did manoeuvre
    own = kind.own_metrics(sc, res)
    assert set(own) == set(kind.metrics) and all(math.isfinite(v) for v in own.values())


@pytest.mark.parametrize("name", KINDS)
def test_every_kind_flies_under_the_scenarios_one_pitch_bound(r1, reading_b, name):
    """Like for like: the scenario's [limits] pitch bound holds every kind, designed on R1 and
    flown on reading B through a 40 m dive (the PID's pitch command, the MPC's soft bound,
    the LQI's governor path angle inside it), and it is what binds: under 30 deg the same
    dive pitches steeper than under 12."""
    base = load_scenario("cruise_depth_step")
    d0 = base.initial_depth
    pitch = {}
    for bound in (12.0, 30.0):
        sc = dataclasses.replace(base, limits=dataclasses.replace(base.limits, pitch_max_deg=bound),
                                 depth_ref=((0.0, d0), (5.0, d0 + 40.0)))
        res = closed_loop.run(reading_b, sc, kinds.get(name).build(r1, sc), duration=70.0)
        pitch[bound] = float(np.degrees(np.max(np.abs(res["theta"]))))
        assert res.metrics["pitch_bound_deg"] == bound
        assert pitch[bound] <= bound + 0.5, (bound, pitch[bound])
    assert pitch[30.0] > pitch[12.0] + 5.0


def test_a_pid_gains_file_with_another_pitch_limit_is_refused(r1):
    from petrel_ctrl import autopilots
    from petrel_ctrl.errors import GainsError

    sc = load_scenario("cruise_depth_step")
    g = autopilots.pid_design(r1, sc).autopilot_gains()
    g = dataclasses.replace(g, settings=dataclasses.replace(g.settings, theta_max_deg=30.0))
    with pytest.raises(GainsError, match=r"theta_max_deg = 30\.0 deg.*pitch bound of 20 deg \(\[limits\] pitch_max_deg\)"):
        kinds.get("pid").build(r1, sc, gains=g)
    assert kinds.get("pid").build(r1, sc, gains=dataclasses.replace(
        g, settings=dataclasses.replace(g.settings, theta_max_deg=20.0))).gains.settings.theta_max_deg == 20.0


@pytest.mark.parametrize("name", KINDS)
def test_loops_review_and_screen_have_the_workbenchs_shapes(r1, name):
    kind = kinds.get(name)
    sc = load_scenario("cruise_depth_heading")
    loops = kind.design_loops(r1, sc, r1)
    assert loops
    for d in loops:
        assert list(d.plant.input_labels) == list(CONTROL_NAMES)
        assert set(d.controller.commands) <= set(CONTROL_NAMES)
        assert set(d.controller.measured) <= set(d.plant.output_labels)
        assert d.controller.h == pytest.approx(sc.dt) and d.plant.dt == pytest.approx(sc.dt)
        assert d.analyse().stable  # the design closes a stable loop on its own model
    rev = kind.review(r1, sc, None)
    assert isinstance(rev, Review) and rev.controller == name and rev.checks
    assert rev.status in STATUSES and {c.phase for c in rev.checks} >= {d.phase for d in loops}
    scr = kind.screen(r1, r1, sc)
    assert scr["stable"] is True and scr["disk_margin"] > 0 and scr["phase_margin_deg"] > 0
    assert isinstance(kind.scheduled(sc), bool) and kind.summary and kind.color


def test_the_mpc_takes_no_gains_file(r1):
    sc = load_scenario("cruise_depth_step")
    with pytest.raises(InputError, match="gains: a gains file holds PID gains"):
        kinds.get("mpc").build(r1, sc, gains=object())
    with pytest.raises(InputError, match="schedule = True: scenario 'glide_sawtooth' is a glide design"):
        kinds.get("mpc").build(r1, load_scenario("glide_sawtooth"), schedule=True)


@pytest.mark.parametrize("phase, z, want", [("dive", 39.9, "dive"), ("dive", 40.0, "climb"), ("dive", 10.0, "dive"),
                                            ("climb", 10.1, "climb"), ("climb", 10.0, "dive"), ("climb", 40.0, "climb")])
def test_the_sawtooth_rule_every_glide_controller_follows(phase, z, want):
    from petrel_ctrl.control.interface import sawtooth_phase, sawtooth_start
    assert sawtooth_phase(phase, z, 10.0, 40.0) == want  # band 10-40 m: the bottom and the top inclusive
    assert sawtooth_start(39.9, 40.0) == "dive" and sawtooth_start(40.0, 40.0) == "climb"
