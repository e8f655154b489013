"""Hybrid missions: the state machine, guidance, navigation, energy and the planner, checked
against closed forms, independent recomputations and the invariants the supervisor promises."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

from petrel_ctrl import params
from petrel_ctrl.cli import main
from petrel_ctrl.errors import ParameterError
from petrel_ctrl.frames import R_nb
from petrel_ctrl.mission import (
    BUNDLED_MISSIONS,
    STATES,
    MissionError,
    crab_angle,
    ground_speed_along,
    load_mission,
    loads_mission,
    los_course,
    run_mission,
)
from petrel_ctrl.mission.guidance import rate_limited_heading
from petrel_ctrl.mission.planner import cruise_options, glide_options, plan
from petrel_ctrl.model import N_STATES
from petrel_ctrl.signals import CONTROL_INDEX, STATE_INDEX

_HEAD = """
name = "{name}"
description = "test"
dt = 0.5
seed = 1
navigation = "{nav}"
[initial]
mode = "{mode}"
depth = {depth}
heading_deg = 0.0
speed = 1.2
[current]
speed_surface = {c}
direction_surface_deg = {cdir}
speed_deep = {c}
direction_deep_deg = {cdir}
[noise]
depth = 0.05
heading_deg = 0.5
pitch_deg = 0.2
roll_deg = 0.2
speed = 0.01
rate_degps = 0.1
"""


def _mission(legs: str, *, name: str = "t", nav: str = "exact", mode: str = "glide", depth: float = 10.0,
             c: float = 0.0, cdir: float = 90.0, guidance: str = ""):
    return loads_mission(_HEAD.format(name=name, nav=nav, mode=mode, depth=depth, c=c, cdir=cdir) + guidance + legs)


#: one short yo heading north, the start of the missions below
_YO = """
[[leg]]
kind = "glide"
depth_top = 10.0
depth_bottom = 30.0
heading_deg = 0.0
yos = 1
"""

# a mission through every state and every edge of the machine, on short yos
_ALL_STATES = _YO + """[[leg]]
kind = "cruise"
depth = 15.0
speed = 1.2
heading_deg = 90.0
duration = 60.0
[[leg]]
kind = "glide"
depth_top = 10.0
depth_bottom = 30.0
heading_deg = 90.0
yos = 1
[[leg]]
kind = "surface"
hold = 20.0
[[leg]]
kind = "cruise"
depth = 10.0
speed = 1.0
heading_deg = 180.0
duration = 60.0
[[leg]]
kind = "surface"
hold = 10.0
[[leg]]
kind = "glide"
depth_top = 5.0
depth_bottom = 25.0
heading_deg = 180.0
yos = 1
[[leg]]
kind = "surface"
hold = 10.0
"""

#: every edge the module docstring of petrel_ctrl.mission.supervisor draws, as exercised by _ALL_STATES
_EDGES = {("to_glide", "dive"), ("dive", "climb"), ("climb", "dive"), ("dive", "to_thrust"),
          ("to_thrust", "cruise"), ("cruise", "to_glide"), ("dive", "ascend"), ("cruise", "ascend"),
          ("ascend", "surface"), ("surface", "to_thrust"), ("surface", "to_glide"), ("surface", "done")}


@pytest.fixture(scope="module")
def all_states_run(r1):
    return run_mission(r1, _mission(_ALL_STATES, name="all_states"))


def test_machine_visits_every_state_and_edge(all_states_run):
    res = all_states_run
    assert res.states_visited() == set(STATES)
    edges = {(t["from"], t["to"]) for t in res.transitions}
    assert _EDGES <= edges, f"edges never taken: {_EDGES - edges}"
    # and no edge the machine does not have
    allowed = _EDGES | {("dive", "dive"), ("climb", "to_thrust"), ("climb", "ascend"), ("climb", "climb")}
    assert edges <= allowed, f"unexpected edges: {edges - allowed}"
    # the legs are flown in order, each once
    assert [t["leg"] for t in res.transitions] == sorted(t["leg"] for t in res.transitions)
    assert res.metrics["yos"] == 3


def test_commands_continuous_and_within_rate_everywhere(r1, all_states_run):
    res = all_states_run
    h = 0.5
    rate = np.array(r1.actuators.rate)
    step = np.abs(np.diff(res.u, axis=0))
    assert np.all(step <= rate * h * (1 + 1e-9)), "a command moved by more than one rate-limited sample"
    # the actual actuators: inside Table 3 and within their rates (an independent account of
    # the metrics' max_limit_violation)
    A = res.x[:, N_STATES:]
    assert np.all(A >= np.array(r1.limits.lower) - 1e-9) and np.all(A <= np.array(r1.limits.upper) + 1e-9)
    assert np.all(np.abs(np.diff(A, axis=0)) <= rate * h * (1 + 1e-6))
    assert np.all(np.isfinite(res.x)) and np.all(np.isfinite(res.u))
    # at each glide <-> thrust switch the commands ramp: the sample of engagement too
    for tr in res.transitions:
        if tr["from"] in ("to_glide", "to_thrust"):
            k = int(round(tr["t"] / h))
            assert np.all(np.abs(res.u[k] - res.u[k - 1]) <= rate * h * (1 + 1e-9))


def test_transitions_reach_the_target_trim(r1, all_states_run):
    res = all_states_run
    tol = 0.02 * (np.array(r1.limits.upper) - np.array(r1.limits.lower))
    for c in res.metrics["mode_changes"]:
        assert c["duration_s"] >= 0 and math.isfinite(c["energy_J"])
        if c["kind"] == "thrust -> glide":
            k = int(round(c["t_end"] / 0.5))
            assert abs(res.x[k, N_STATES + CONTROL_INDEX["n"]]) <= tol[CONTROL_INDEX["n"]]  # propeller stopped
            assert res.x[k, N_STATES + CONTROL_INDEX["m0"]] > 0.5 - tol[0]                 # heavy to dive
        if c["kind"] == "glide -> thrust":
            assert not c["timed_out"]
            k = int(round(c["t_end"] / 0.5))
            assert abs(res.x[k, N_STATES + CONTROL_INDEX["m0"]]) <= tol[0]                  # neutral
            assert res["u"][k] >= 0.8 * 1.0                                                 # spun up


def _independent_energy(v: params.Vehicle, t: np.ndarray, x: np.ndarray) -> dict[str, float]:
    """The subsystems' energy written out again: torque times angular speed, pressure times
    volume, force along the track, and the roll mass's height from the rotation matrix."""
    e, rho, g = v.energy, v.environment.rho, v.environment.g
    out = dict.fromkeys(("propeller", "pump", "pitch_mass", "roll_mass", "hotel"), 0.0)
    a = x[:, N_STATES:]
    for k in range(len(t) - 1):
        h = t[k + 1] - t[k]
        n = a[k, CONTROL_INDEX["n"]]
        torque = v.propeller.C_T * rho * n * abs(n) * v.geometry.D ** 5
        out["propeller"] += abs(torque * 2 * math.pi * n) * h / e.propulsive_efficiency
        dV = (a[k + 1, CONTROL_INDEX["m0"]] - a[k, CONTROL_INDEX["m0"]]) / rho   # + heavier: water in
        p = rho * g * max(x[k, STATE_INDEX["z"]], 0.0)
        out["pump"] += p * max(-dV, 0.0) / e.pump_efficiency
        phi, theta, psi = x[k, STATE_INDEX["phi"]], x[k, STATE_INDEX["theta"]], x[k, STATE_INDEX["psi"]]
        R = np.asarray(R_nb(phi, theta, psi))
        dx_b = np.array([a[k + 1, CONTROL_INDEX["lp"]] - a[k, CONTROL_INDEX["lp"]], 0.0, 0.0])
        w_pitch = -v.mass.m_p * g * (R @ dx_b)[2]            # lifting the battery (z_n down)
        out["pitch_mass"] += max(w_pitch, 0.0) / e.mass_actuator_efficiency
        lrr = v.mass.l_rr

        def pos(gam):
            return R @ np.array([0.0, lrr * math.sin(gam), lrr * math.cos(gam)])

        w_roll = -v.mass.m_r * g * (pos(a[k + 1, CONTROL_INDEX["gamma_r"]]) - pos(a[k, CONTROL_INDEX["gamma_r"]]))[2]
        out["roll_mass"] += max(w_roll, 0.0) / e.mass_actuator_efficiency
        out["hotel"] += e.hotel_load * h
    return out


def test_energy_equals_the_power_recomputed_from_the_histories(r1, all_states_run):
    res = all_states_run
    ref = _independent_energy(r1, res.t, res.x)
    got = res.metrics["energy_J"]
    for k, v in ref.items():
        assert got[k] == pytest.approx(v, rel=1e-6, abs=1e-9), k
    assert got["total"] == pytest.approx(sum(ref.values()), rel=1e-9)
    assert sum(lg["energy_J"]["total"] for lg in res.metrics["legs"]) == pytest.approx(got["total"], rel=1e-9)
    # every subsystem does work in this mission (so none of the comparisons is of zeros)
    assert all(ref[k] > 0 for k in ref)


def test_energy_map_one_yo_against_the_closed_form(r1):
    """Pump work from depth and volume over the yo's horizontal distance (hotel load off)."""
    v = dataclasses.replace(r1, energy=dataclasses.replace(r1.energy, hotel_load=0.0))
    gamma, m0, top, bottom = 30.0, 0.5, 10.0, 100.0
    (opt,) = glide_options(v, np.zeros(2), 0.0, top, bottom, angles_deg=(gamma,), m0s=(m0,))
    dV = 2 * m0 / v.environment.rho                      # from +m0 (heavy) to -m0 at the bottom
    work = v.environment.rho * v.environment.g * bottom * dV / v.energy.pump_efficiency
    distance = 2 * (bottom - top) / math.tan(math.radians(gamma))
    assert opt.energy_per_km_J == pytest.approx(work / distance * 1000.0, rel=1e-6)


def test_cruise_map_is_power_over_ground_speed(r1):
    (o,) = cruise_options(r1, np.array([-0.3, 0.0]), 0.0, speeds=(1.2,))
    assert o.ground_speed == pytest.approx(0.9)
    assert o.energy_per_km_J == pytest.approx(o.power_W / 0.9 * 1000.0)
    (o,) = cruise_options(r1, np.array([0.0, 0.3]), 0.0, speeds=(1.2,))   # cross current: crab
    assert o.ground_speed == pytest.approx(math.sqrt(1.2**2 - 0.3**2))


def test_planner_switches_to_thrust_above_the_crossover(r1):
    p0 = plan(r1, 0.0, 180.0, 0.0)
    x = p0.crossover_head_current
    assert 0.0 < x < 0.4
    assert p0.best.mode == "glide"
    below, above = plan(r1, x - 0.02, 180.0, 0.0), plan(r1, x + 0.02, 180.0, 0.0)
    assert below.best.mode == "glide" and above.best.mode == "cruise"
    p4 = plan(r1, 0.4, 180.0, 0.0)
    assert p4.best.mode == "cruise" and p4.best.ground_speed > 0
    # against the glide's best speed through the water, gliding makes (almost) no way
    assert p4.best_glide is None or p4.best_glide.ground_speed < 0.1
    with pytest.raises(Exception, match="current_speed"):
        plan(r1, 1.5, 180.0, 0.0)


# --- guidance ---------------------------------------------------------------------------------

def test_los_course_known_answers():
    # path north from the origin; a vehicle 10 m east of it (to the right) steers back west
    chi, alpha, e, to_go = los_course(np.array([50.0, 10.0]), np.zeros(2), np.array([100.0, 0.0]), 10.0)
    assert alpha == pytest.approx(0.0)
    assert e == pytest.approx(10.0)
    assert chi == pytest.approx(-math.pi / 4)
    assert to_go == pytest.approx(50.0)
    # the same geometry rotated to a path toward the east: the right side is south
    chi, alpha, e, _ = los_course(np.array([-10.0, 50.0]), np.zeros(2), np.array([0.0, 100.0]), 10.0)
    assert alpha == pytest.approx(math.pi / 2) and e == pytest.approx(10.0)
    assert chi == pytest.approx(math.pi / 4)


@pytest.mark.parametrize("c_perp, speed", [(0.3, 1.2), (-0.2, 0.45), (0.0, 1.0)])
def test_crab_angle_closed_form(c_perp, speed):
    course = math.radians(30.0)
    c = c_perp * np.array([-math.sin(course), math.cos(course)]) + 0.1 * np.array([math.cos(course),
                                                                                   math.sin(course)])
    crab = crab_angle(course, c, speed)
    assert crab == pytest.approx(-math.asin(c_perp / speed))
    # the crabbed heading's ground velocity lies along the course
    psi = course + crab
    vg = speed * np.array([math.cos(psi), math.sin(psi)]) + c
    assert math.atan2(vg[1], vg[0]) == pytest.approx(course)
    assert np.hypot(*vg) == pytest.approx(ground_speed_along(course, c, speed))


def test_rate_limited_heading_turns_the_short_way():
    h = rate_limited_heading(math.radians(350.0), math.radians(10.0), math.radians(1.0), 5.0)
    assert math.degrees(h) == pytest.approx(355.0)   # through north, not back round
    assert rate_limited_heading(0.0, 0.01, 1.0, 1.0) == pytest.approx(0.01)


# --- closed-loop guidance ------------------------------------------------------------------------

_SQUARE = """
[[leg]]
kind = "waypoints"
mode = "cruise"
depth = 20.0
speed = 1.2
points = [[300.0, 0.0], [300.0, 300.0], [0.0, 300.0]]
acceptance_radius = 20.0
"""


@pytest.mark.parametrize("current", [0.0, pytest.param(0.3, marks=pytest.mark.slow)])
def test_los_reaches_every_waypoint_with_and_without_a_current(r1, current):
    m = _mission(_SQUARE, mode="cruise", depth=20.0, c=current, cdir=45.0,
                 guidance="[guidance]\nlookahead = 40.0\n")
    res = run_mission(r1, m, max_duration=3000.0)
    assert [tuple(w["waypoint"]) for w in res.metrics["waypoints"]] == [(300.0, 0.0), (300.0, 300.0), (0.0, 300.0)]
    for w in res.metrics["waypoints"]:
        k = int(round(w["t"] / m.dt))
        d = math.hypot(res.north[k] - w["waypoint"][0], res.east[k] - w["waypoint"][1])
        assert d <= 20.0 + 1e-6           # the true position, inside the acceptance radius
    assert np.all(np.isfinite(res.x))


def test_crab_angle_against_a_steady_cross_current(r1):
    """Cruise north along a path in a 0.3 m/s current toward the east: in the steady part the
    heading is the crab angle -asin(c_perp / V) off the path, V the horizontal speed through
    the water measured from the states.  Before any fix the current estimate is zero: the
    integral LOS takes the cross-track offset out."""
    legs = """
[[leg]]
kind = "cruise"
depth = 20.0
speed = 1.2
waypoint = [1500.0, 0.0]
acceptance_radius = 20.0
"""
    m = _mission(legs, mode="cruise", depth=20.0, c=0.3, cdir=90.0)
    res = run_mission(r1, m, max_duration=3000.0)
    k = (res.t > 800.0) & (res.north < 1400.0)
    psi = res["psi"][k]
    v_h = np.array([np.hypot(*(np.asarray(R_nb(*res.x[i, 6:9])) @ res.x[i, :3])[:2]) for i in np.flatnonzero(k)])
    expected = -np.arcsin(0.3 / v_h.mean())
    assert psi.mean() == pytest.approx(expected, rel=0.10)
    # and the track over ground is the path: ILOS has taken out the offset plain LOS leaves,
    # Delta tan(crab) = 26 m
    assert np.max(np.abs(res.east[k])) < 3.0


#: one yo north and a surfacing: the fix that gives the current estimate
_YO_AND_FIX = """
[[leg]]
kind = "glide"
depth_top = 10.0
depth_bottom = 40.0
heading_deg = 0.0
yos = 1
[[leg]]
kind = "surface"
hold = 20.0
"""


def test_current_estimate_after_two_surfacings(r1):
    legs = _YO_AND_FIX + """
[[leg]]
kind = "glide"
depth_top = 10.0
depth_bottom = 40.0
heading_deg = 90.0
yos = 1
[[leg]]
kind = "surface"
hold = 20.0
"""
    m = _mission(legs, nav="dead_reckoning", c=0.2, cdir=60.0)
    res = run_mission(r1, m)
    assert len(res.metrics["current_intervals"]) == 2
    truth = 0.2 * np.array([math.cos(math.radians(60.0)), math.sin(math.radians(60.0))])
    est = np.array(res.metrics["current_estimate_ne"])
    assert np.hypot(*(est - truth)) <= 0.1 * 0.2
    # the dead reckoning after the first fix knows the current: its error at the second fix
    # is a fraction of the first's
    e1, e2 = (iv["dead_reckoning_error_m"] for iv in res.metrics["current_intervals"])
    assert e2 < 0.3 * e1


@pytest.mark.slow
def test_no_progress_switches_a_glide_leg_to_thrust(r1):
    """Gliding (0.40 m/s through the water) into a 0.4 m/s head current makes no way: the leg
    is flown on thrust and reaches its waypoint."""
    legs = """
[[leg]]
kind = "glide"
depth_top = 10.0
depth_bottom = 40.0
waypoint = [600.0, 0.0]
acceptance_radius = 30.0
min_progress = 0.15
progress_window = 300.0
fallback_speed = 1.2
"""
    m = _mission(legs, c=0.4, cdir=180.0)
    res = run_mission(r1, m, max_duration=4000.0)
    assert any(t["to"] == "to_thrust" and "no progress" in t["reason"] for t in res.transitions)
    assert res.metrics["waypoints"] and res.metrics["waypoints"][0]["reached"]
    assert res.metrics["by_mode"]["cruise"]["distance_m"] > 500.0


@pytest.mark.slow
def test_mission_on_the_other_reading_and_on_mpc(r1, reading_b):
    """Beyond the design model: the R1-designed controllers fly reading B; the MPC flies the
    machine's mission.  The invariants hold: every state, no NaN, commands within one rate
    sample, actuators inside their limits."""
    m = _mission(_ALL_STATES, name="all_states")
    for res in (run_mission(r1, m, plant=reading_b), run_mission(r1, m, controller="mpc")):
        assert res.states_visited() == set(STATES)
        assert np.all(np.isfinite(res.x))
        assert res.metrics["max_command_step_ratio"] <= 1 + 1e-9
        assert res.metrics["max_limit_violation"] == 0.0


@pytest.mark.slow
@pytest.mark.parametrize("name", [m for m in BUNDLED_MISSIONS if m != "survey_lawnmower"])
def test_bundled_missions_fly(r1, name):
    """The bundled missions end, within their invariants (survey_lawnmower, 6500 s of
    flight, is flown by analyses/hybrid_missions.py rather than in CI's time)."""
    res = run_mission(r1, load_mission(name))
    m = res.metrics
    assert m["states_visited"][-1] == "done"
    assert m["max_command_step_ratio"] <= 1 + 1e-9 and m["max_limit_violation"] == 0.0
    assert m["energy_J"]["total"] > 0 and np.isfinite(m["cost_of_transport_J_per_m"])
    if name == "transit_against_current":
        assert any("no progress" in t["reason"] for t in res.transitions)


_GLIDE_TO_THRUST = _YO + """[[leg]]
kind = "cruise"
depth = 15.0
speed = 1.6
heading_deg = 0.0
duration = 60.0
"""


def test_the_surface_guard_holds_through_a_planned_handover_and_flags_an_unplanned_one(r1, monkeypatch):
    """A yo then a sprint at 1.6 m/s: handed over once diving, the vehicle stays below the
    3 m guard; handed over at the top of the climb (pitched up, the propeller drives it up)
    it rises above it, and the guard says so in the events and the metrics."""
    from petrel_ctrl.mission import supervisor

    m = _mission(_GLIDE_TO_THRUST, name="handover")
    g = run_mission(r1, m).metrics["surface_guard"]
    assert g["min_depth_m"] == 3.0 and g["excursions"] == 0 and g["time_above_s"] == 0.0
    assert 3.0 < g["shallowest_m"] < 10.0  # it flew near the band top, and held the guard
    monkeypatch.setattr(supervisor, "handover_ready", lambda *args: True)
    res = run_mission(r1, m)
    g = res.metrics["surface_guard"]
    assert g["excursions"] >= 1 and g["shallowest_m"] < 3.0 and g["time_above_s"] > 0.0
    assert any(e["event"].startswith("surface guard: depth") and "to_thrust" in e["event"] for e in res.events)
    # the metric is the flown track's, outside ascents and surface holds
    z = res["z"]
    assert g["shallowest_m"] == pytest.approx(float(z.min()))


# --- bad files ------------------------------------------------------------------------------------

_GOOD_LEG = '[[leg]]\nkind = "glide"\nheading_deg = 0.0\nyos = 1\n'


@pytest.mark.parametrize("edit, match", [
    (lambda s: s.replace('dt = 0.5', 'dt = 50.0'), r"dt = 50.0.*\[0.1, 2\]"),
    (lambda s: s.replace('seed = 1\n', 'seed = 1\nbogus = 3\n'), r"unknown key.*bogus"),
    (lambda s: s.replace('navigation = "exact"', 'navigation = "gps"'), r"navigation = 'gps'"),
    (lambda s: s.replace('mode = "glide"', 'mode = "hover"'), r"initial.mode = 'hover'"),
    (lambda s: s.replace('heading_deg = 0.0\nyos = 1', 'heading_deg = 0.0'), r"ends after yos"),
    (lambda s: s.replace('heading_deg = 0.0\nyos', 'waypoint = [1.0, 2.0]\nheading_deg = 0.0\nyos'),
     r"exactly one"),
    (lambda s: s.replace('kind = "glide"', 'kind = "hover"'), r"kind = 'hover'"),
    (lambda s: s.replace('yos = 1', 'yos = 1\ndepth_top = 50.0\ndepth_bottom = 40.0'), r"depth_top = 50.0 must be"),
    (lambda s: s.replace('yos = 1', 'yos = 1.5'), r"yos = 1.5: expected an integer"),
    # a leg planned above the surface guard
    (lambda s: s.replace('yos = 1', 'yos = 1\ndepth_top = 2.0'), r"depth_top = 2.0 m is above guidance.min_depth = 3 m"),
    (lambda s: s.replace(_GOOD_LEG, '[guidance]\nmin_depth = -1.0\n' + _GOOD_LEG), r"guidance.min_depth = -1.0"),
    (lambda s: s.replace('yos = 1', 'yos = 1\ncontroller = "lqr"'), r"controller = 'lqr'"),
    (lambda s: s.replace('yos = 1', 'yos = 1\nwaypoint = "home"').replace('heading_deg = 0.0\n', ''),
     r"waypoint = 'home'"),
    (lambda s: s.replace('speed_surface = 0.0', 'speed_surface = 3.0'), r"current.speed_surface = 3"),
    (lambda s: s.split("[[leg]]")[0], r"one or more \[\[leg\]\]"),
    (lambda s: s.replace(_GOOD_LEG, '[[leg]]\nkind = "waypoints"\nmode = "cruise"\ndepth = 5.0\npoints = []\n'),
     r"points = \[\]"),
    (lambda s: s.replace(_GOOD_LEG, '[[leg]]\nkind = "waypoints"\nmode = "cruise"\ndepth = 5.0\n'
                                    'heading_deg = 3.0\npoints = [[1.0, 2.0]]\n'), r"heading_deg is not a key"),
])
def test_bad_mission_files_name_the_key(edit, match):
    text = _HEAD.format(name="bad", nav="exact", mode="glide", depth=10.0, c=0.0, cdir=0.0) + _GOOD_LEG
    loads_mission(text)  # the unedited file is good
    with pytest.raises(MissionError, match=match):
        loads_mission(edit(text))


def test_unknown_bundled_mission_is_named():
    with pytest.raises(MissionError, match="not a bundled mission"):
        load_mission("survey_lawnmowr")


def test_energy_table_is_validated_and_optional():
    text = params.bundled_text()
    with pytest.raises(ParameterError, match=r"energy.pump_efficiency = 1.5"):
        params.loads(text.replace("pump_efficiency = { value = 0.5", "pump_efficiency = { value = 1.5"))
    with pytest.raises(ParameterError, match=r"energy.hotel_load.unit = 'kW'"):
        params.loads(text.replace('hotel_load = { value = 2.0, unit = "W"', 'hotel_load = { value = 2.0, unit = "kW"'))
    without = params.loads(text.split("\n[energy]")[0])
    assert without.energy == params.Energy()
    assert "assumed" in without.source_of("energy.hotel_load").source


# --- the command line --------------------------------------------------------------------------------

def test_cli_plan_prints_the_recommendation_and_numbers():
    out = CliRunner().invoke(main, ["plan", "--current", "0.4", "--current-direction-deg", "180", "--json"])
    assert out.exit_code == 0, out.output
    p = json.loads(out.output)
    assert p["best"]["mode"] == "cruise" and p["best"]["energy_per_km_J"] > 0
    out = CliRunner().invoke(main, ["plan", "--current", "0.0"])
    assert out.exit_code == 0 and "recommendation: glide" in out.output and "kJ/km" in out.output
    out = CliRunner().invoke(main, ["plan", "--current", "2.0"])
    assert out.exit_code == 2 and "current_speed = 2.0" in out.output


@pytest.mark.slow
def test_cli_mission_writes_the_report(tmp_path):
    f = tmp_path / "m.toml"
    f.write_text(_HEAD.format(name="cli", nav="exact", mode="cruise", depth=20.0, c=0.1, cdir=90.0)
                 + '[[leg]]\nkind = "cruise"\ndepth = 20.0\nspeed = 1.2\nwaypoint = [150.0, 0.0]\n'
                   'acceptance_radius = 20.0\n[[leg]]\nkind = "surface"\nhold = 10.0\n')
    out = CliRunner().invoke(main, ["mission", str(f), "--out", str(tmp_path / "r"), "--no-progress", "--json"])
    assert out.exit_code == 0, out.output
    s = json.loads(out.stdout if hasattr(out, "stdout") else out.output)
    assert s["metrics"]["waypoints"][0]["reached"]
    for name in ("index.html", "metrics.json", "timeseries.csv", "fig_track.png", "fig_timeline.png",
                 "fig_controls.png", "fig_energy.png"):
        assert (tmp_path / "r" / name).stat().st_size > 0
    bad = tmp_path / "bad.toml"
    bad.write_text(f.read_text().replace("speed = 1.2\nwaypoint", "speed = 9.0\nwaypoint"))
    out = CliRunner().invoke(main, ["mission", str(bad), "--no-progress"])
    assert out.exit_code == 2 and "speed = 9" in out.output


@pytest.mark.slow
def test_glide_heading_reference_respects_the_turn_the_vehicle_can_make(r1, all_states_run):
    """In glide the reference turns at most half the steady spiral's rate at the largest
    roll-mass angle; that rate is the spiral's, checked by flying the spiral open loop."""
    from petrel_ctrl.mission.design import glide_turn_rate
    from petrel_ctrl.simulate import Segment, simulate
    from petrel_ctrl.trim import trim_glide, trim_spiral

    res = all_states_run
    cap = 0.5 * glide_turn_rate(r1, 30.0, 0.5)
    glide = np.isin(res.state, [STATES.index("dive"), STATES.index("climb")])
    both = glide[:-1] & glide[1:] & (res.leg[:-1] == res.leg[1:])
    rate = np.abs(np.diff(res["heading_ref"]))[both] / 0.5
    assert rate.max() <= cap * (1 + 1e-9)
    # the spiral's turn rate, flown: constant controls at the spiral trim from its state
    tp = trim_glide(r1, -math.radians(30.0), m0=0.5)
    sp = trim_spiral(r1, m0=tp.u_named["m0"], lp=tp.u_named["lp"], gamma_r=math.radians(60.0))
    sim = simulate(r1, [Segment(duration=600.0, controls=sp.u)], sp.x, dt=1.0)
    flown = (sim["psi"][-1] - sim["psi"][0]) / 600.0
    assert abs(flown) == pytest.approx(abs(sp.psi_dot), rel=1e-3)
    assert abs(flown) >= 2 * cap * (1 - 1e-3)


@pytest.mark.slow
def test_a_waypoint_passed_abeam_is_missed_and_the_mission_goes_on(r1):
    legs = """
[[leg]]
kind = "cruise"
depth = 20.0
speed = 1.2
waypoint = [150.0, 0.0]
acceptance_radius = 3.0
[[leg]]
kind = "cruise"
depth = 20.0
speed = 1.2
heading_deg = 0.0
duration = 20.0
"""
    m = loads_mission(_HEAD.format(name="miss", nav="exact", mode="cruise", depth=20.0, c=0.0, cdir=0.0)
                      .replace("heading_deg = 0.0\nspeed = 1.2", "heading_deg = 90.0\nspeed = 1.2")
                      + "[guidance]\nlookahead = 5000.0\nintegral_gain = 0.0\n" + legs)
    res = run_mission(r1, m, max_duration=600.0)
    (w,) = res.metrics["waypoints"]
    assert not w["reached"] and w["closest_true_m"] > 3.0
    assert any("missed" in e["event"] for e in res.events)
    assert res.states_visited() >= {"cruise", "done"}


@pytest.mark.slow
@pytest.mark.parametrize("current", [0.1])   # still water: the cruise LOS test above
def test_glide_los_reaches_its_waypoints(r1, current):
    # one yo and a surfacing first: the fix gives the current estimate the crab is made from
    legs = _YO_AND_FIX + """
[[leg]]
kind = "waypoints"
mode = "glide"
depth_top = 10.0
depth_bottom = 60.0
points = [[500.0, 0.0], [1300.0, 600.0]]
acceptance_radius = 40.0
"""
    # a 37 deg turn on a 1 km leg: R1 glides round on a ~500 m radius (a right angle in
    # 300 m is beyond it, and is flown on thrust in the bundled survey)
    m = _mission(legs, c=current, cdir=90.0, guidance="[guidance]\nlookahead = 150.0\n")
    res = run_mission(r1, m, max_duration=20000.0)
    assert len(res.metrics["waypoints"]) == 2 and all(w["reached"] for w in res.metrics["waypoints"])
    assert np.hypot(*(np.array(res.metrics["current_estimate_ne"]) - [0.0, current])) <= 0.01 + 0.1 * current
    for w in res.metrics["waypoints"]:
        k = int(round(w["t"] / m.dt))
        at_arrival = math.hypot(res.north[k] - w["waypoint"][0], res.east[k] - w["waypoint"][1])
        assert at_arrival <= 40.0 + 1e-6
        assert w["closest_true_m"] <= at_arrival  # the closest approach counts the arrival's own sample


def test_a_waypoint_the_estimate_reaches_but_the_vehicle_misses_is_reported_missed(r1):
    """Dead reckoning through a 0.3 m/s cross-current it has not estimated (no fix yet):
    the navigation estimate reaches the waypoint 250 m ahead, the true track is carried
    ~60 m east of it.  The supervisor leaves the leg on its estimate (all it knows), and
    the metrics, the CLI's line and the page judge it on the true track: missed, by the
    true closest approach, with the estimate's error at that moment."""
    legs = ('[[leg]]\nkind = "cruise"\ndepth = 20.0\nspeed = 1.2\nwaypoint = [250.0, 0.0]\nacceptance_radius = 20.0\n'
            '[[leg]]\nkind = "surface"\nhold = 10.0\n')
    m = _mission(legs, nav="dead_reckoning", mode="cruise", depth=20.0, c=0.3, cdir=90.0)
    res = run_mission(r1, m, max_duration=1200.0)
    (w,) = res.metrics["waypoints"]
    k = res.leg == w["leg"]
    k[int(np.argmin(np.abs(res.t - w["t"])))] = True  # the sample the leg ended at
    closest = float(np.min(np.hypot(res.north[k] - 250.0, res.east[k])))
    assert w["reached_by_navigation"] and w["navigated_distance_m"] <= 20.0
    assert w["closest_true_m"] == pytest.approx(closest) and closest > 20.0
    assert not w["reached"] and res.metrics["waypoints_missed"] == 1
    i = int(np.argmin(np.abs(res.t - w["t"])))
    truth = np.array([res.north[i], res.east[i]])
    assert w["navigation_error_m"] == pytest.approx(np.hypot(*(truth - [res["north_nav"][i], res["east_nav"][i]])))
    assert w["navigation_error_m"] >= closest - 20.0  # the estimate's error is what hid the miss
    from petrel_ctrl.cli.mission_commands import _waypoint_verdict
    line = _waypoint_verdict(w)
    assert line.startswith(f"MISSED by {closest:.3g} m") and "called it reached" in line


def test_the_guard_metrics_exempt_the_surface_and_the_dive_away_from_it():
    # states: dive, ascend, surface, dive (leaving: exempt until 3 m), dive above 3 m again
    from petrel_ctrl.mission.guard import guard_metrics

    st = ["dive", "ascend", "surface", "done"]
    state = np.array([0, 0, 1, 1, 2, 2, 0, 0, 0, 0, 0, 0])
    z = np.array([10.0, 5.0, 2.0, 0.5, 0.0, 0.0, 0.5, 2.0, 4.0, 2.5, 2.0, 6.0])
    g = guard_metrics(3.0, st, state, z, 0.5)
    # the dive away from the surface (0.5, 2.0) is exempt; 2.5 and 2.0 after reaching 4 m are one excursion
    assert g == {"min_depth_m": 3.0, "shallowest_m": 2.0, "excursions": 1, "time_above_s": 1.0}
    assert guard_metrics(0.0, st, state, z, 0.5)["excursions"] == 0  # no guard
