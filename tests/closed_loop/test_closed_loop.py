"""PID autopilots in closed loop on the nonlinear model (issue 5)."""

from __future__ import annotations

import dataclasses
import math
import json
import numpy as np
import pytest
from click.testing import CliRunner

from petrel_ctrl import autopilots
from petrel_ctrl import closed_loop as cl
from petrel_ctrl.cli import main
from petrel_ctrl.control import autopilot as ap
from petrel_ctrl.errors import ControlLimitError
from petrel_ctrl.scenario import ScenarioError, bundled_scenario_text, load_scenario, loads_scenario


@pytest.fixture(scope="module")
def cruise_design(r1):
    return ap.design_cruise(r1, 1.5, 0.1)


@pytest.fixture(scope="module")
def depth_step(r1, cruise_design):
    return cl.run(r1, load_scenario("cruise_depth_step"), ap.CruiseAutopilot.from_design(cruise_design))


def test_depth_step_meets_its_spec(depth_step):
    m = depth_step.metrics["depth_step"]
    assert m["overshoot_pct"] <= 10.0  # scenario spec: no more than 10 %
    assert m["settling_time_s"] < 200.0  # settles into 2 % of the step (0.4 m) and stays
    assert m["steady_state_error"] < 0.02 * 20.0
    assert depth_step.metrics["heading_rmse_deg"] < 2.0
    assert depth_step.metrics["max_limit_violation"] == 0.0
    for k in ("depth_rmse_m", "heading_rmse_deg", "max_limit_violation", "sim_time_s", "wall_time_s"):
        assert k in depth_step.metrics


@pytest.mark.parametrize("name", ["cruise_heading_step", "cruise_depth_heading"])
def test_heading_change_within_two_degrees(r1, cruise_design, name):
    res = cl.run(r1, load_scenario(name), ap.CruiseAutopilot.from_design(cruise_design))
    hs = res.metrics["heading_step"]
    assert hs["steady_state_error_deg"] < 2.0 and res.metrics["heading_final_error_deg"] < 2.0
    assert hs["overshoot_pct"] <= 10.0
    if "depth_step" in res.metrics:
        assert res.metrics["depth_step"]["overshoot_pct"] <= 10.0


def test_anti_windup_limits_overshoot_under_saturation(r1, cruise_design, depth_step):
    no_aw = dataclasses.replace(cruise_design, targets=dataclasses.replace(cruise_design.targets, anti_windup="none"))
    res = cl.run(r1, load_scenario("cruise_depth_step"), ap.CruiseAutopilot.from_design(no_aw))
    assert depth_step.metrics["saturation_time_s"]["depth"] > 10.0  # the pitch command did saturate
    ovs_aw = depth_step.metrics["depth_step"]["overshoot_pct"]
    ovs_none = res.metrics["depth_step"]["overshoot_pct"]
    assert ovs_none > 0.3 and ovs_none > 10 * ovs_aw


def test_the_same_seed_gives_the_same_run(r1, cruise_design):
    sc = load_scenario("cruise_depth_heading")
    a = cl.run(r1, sc, ap.CruiseAutopilot.from_design(cruise_design), duration=60.0)
    b = cl.run(r1, sc, ap.CruiseAutopilot.from_design(cruise_design), duration=60.0)
    c = cl.run(r1, dataclasses.replace(sc, seed=sc.seed + 1), ap.CruiseAutopilot.from_design(cruise_design),
               duration=60.0)
    assert np.array_equal(a.x, b.x) and np.array_equal(a.u, b.u)
    assert not np.array_equal(a.x, c.x)


@pytest.fixture(scope="module")
def glide_runs(r1):
    d = ap.design_glide(r1, 30.0, 0.5, 0.5)
    out = {}
    for name in ("glide_sawtooth", "glide_sawtooth_current"):
        sc = load_scenario(name)
        out[name] = (sc, cl.run(r1, sc, ap.GlideAutopilot.from_design(d, sc.glide.depth_top, sc.glide.depth_bottom)))
    return out


@pytest.mark.slow
def test_glide_sawtooth_flies_the_yo_band_and_holds_heading(glide_runs):
    sc, res = glide_runs["glide_sawtooth"]
    m = res.metrics
    assert m["yos_completed"] >= sc.glide.yos
    assert m["depth_overshoot_bottom_m"] < 5.0 and np.min(res["z"]) > sc.glide.depth_top - 5.0
    assert m["heading_final_error_deg"] < 2.0
    assert m["glide_angle_error_deg"] < 1.0  # the trim pitch holds the commanded 30 deg
    assert m["energy_buoyancy_J"] > 0 and m["energy_propeller_J"] == 0.0
    assert m["max_limit_violation"] == 0.0


@pytest.mark.slow
def test_glide_pid_damps_the_pitch_pendulum_and_spares_the_roll_mass(glide_runs):
    """Issue 10: after the damping floor and the noise-gain limit the glide PID flies the
    sawtooth with the roll mass moving 13 rad (the MPC: 12; before: 115) and the glide angle
    within 0.2 deg RMS (before: 0.23), and turns towards its 45 deg heading in the first
    dive, the roll mass at its 60 deg limit (before, the engagement folded the heading error
    into the integral and the heading stayed within 2 deg of its start until the climb)."""
    sc, res = glide_runs["glide_sawtooth"]
    m = res.metrics
    assert m["actuator_travel"]["gamma_r_rad"] < 30.0
    assert m["glide_angle_error_deg"] < 0.2
    first_dive = res.t < res.events["switches"][0]["t"]
    psi = np.degrees(res["psi"][first_dive])
    assert psi[-1] - sc.initial_heading_deg > 25.0


@pytest.mark.slow
@pytest.mark.parametrize("change_deg", [10.0, 25.0, -20.0])
def test_glide_heading_changes_settle_on_reading_b(reading_b, change_deg):
    """Reading B (12-kg roll unit, four times R1's roll moment), the PID designed on B:
    heading changes under 30 deg end within 2 deg.  Before, 9 of 10 such runs ended more
    than 2 deg off, swinging +-8 deg with the roll mass between its +-60 deg limits."""
    sc0 = load_scenario("glide_sawtooth")
    sc = dataclasses.replace(sc0, duration=1200.0, glide=dataclasses.replace(
        sc0.glide, heading_deg=sc0.initial_heading_deg + change_deg))
    res = cl.run(reading_b, sc, autopilots.pid_autopilot(reading_b, sc))
    tail = res.t > 900.0
    assert np.max(np.abs(np.degrees(res["psi"][tail]) - sc.glide.heading_deg)) < 2.0


@pytest.mark.slow
def test_the_current_drifts_the_track_by_its_integral(glide_runs):
    sc, still = glide_runs["glide_sawtooth"]
    _, drift = glide_runs["glide_sawtooth_current"]
    # eastward current 0.2 m/s at the surface, 0.1 at 100 m: the mean over the yo band is
    # ~0.15 m/s, i.e. ~360 m east over 2400 s (the autopilot holds heading, not track)
    dy = drift["y"][-1] - still["y"][-1]
    c = sc.current if sc.current.any else load_scenario("glide_sawtooth_current").current
    z = drift["z"]
    v_east = c.speed_surface + (c.speed_deep - c.speed_surface) * np.clip(z / c.depth_deep, 0, 1)
    expected = float(np.sum(v_east[:-1]) * 0.5)
    assert dy == pytest.approx(expected, rel=0.1)
    assert drift.metrics["heading_final_error_deg"] < 2.0


def test_a_gain_scheduled_cruise_meets_the_speed_step_spec(r1):
    """Speed 1.2 -> 2.0 m/s with the PID scheduled on speed (0.8-2.0 m/s designs): within
    the scenario's overshoot spec, settled in 15 s, depth held."""
    sc = load_scenario("cruise_speed_step")
    res = cl.run(r1, sc, autopilots.pid_autopilot(r1, sc, schedule=True))
    st = res.metrics["speed_step"]
    assert st["overshoot_pct"] <= sc.spec.max_overshoot_pct and st["settling_time_s"] < 15.0
    assert abs(res["u"][-1] - 2.0) < 0.02 and res.metrics["depth_max_deviation_m"] < 0.2


def test_a_controller_asking_beyond_table3_is_stopped(r1):
    class Greedy:
        name = "greedy"
        events: dict = {}

        def start(self, meas, refs, u0):
            pass

        def step(self, t, meas, refs):
            return np.array([0, 0, 0, 20.0, 0, 0])

    with pytest.raises(ControlLimitError, match=r"greedy command at t = 0\.00 s: n = 20"):
        cl.run(r1, load_scenario("cruise_depth_step"), Greedy(), duration=1.0)


@pytest.mark.parametrize("edit, match", [
    (lambda t: t.replace("seed = 1", "seed = 1\nwind = 3"), r"\[top level\] unknown key\(s\) \['wind'\]"),
    (lambda t: t.replace("speed = 1.5          # m/s", "speed = 4.0"), r"initial\.speed = 4\.0 m/s: expected a value in \[0\.3, 2\.3\] m/s"),
    (lambda t: t.replace("dt = 0.1", "dt = -0.1"), r"x\.toml: dt = -0\.1 s: expected a value in \[0\.01, 5\] s"),
    (lambda t: t.replace("depth = 0.02", "depth = -1.0"), r"noise\.depth = -1\.0 m: expected a value in \[0, 5\] m"),
    (lambda t: t.replace("[[0.0, 10.0], [20.0, 30.0]]", "[[5.0, 10.0]]"), "times must start at 0"),
    (lambda t: t.replace('mode = "cruise"', 'mode = "hover"'), "mode = 'hover'"),
    (lambda t: t + "\n[glide]\n", r"\[glide\] is for mode = 'glide' only"),
    (lambda t: t + "\n[mpc]\nhard_bounds = 1\n", r"mpc\.hard_bounds = 1: expected true or false"),
    (lambda t: t + "\n[mpc]\ndepth_min = 50.0\ndepth_max = 20.0\n", r"mpc\.depth_min = 50\.0 must be < depth_max"),
    (lambda t: t + "\n[mpc]\nschedule_speeds = [1.5, 1.0]\n", r"mpc\.schedule_speeds = \[1\.5, 1\.0\]: expected increasing"),
    (lambda t: t.replace("pitch_max_deg = 20.0", "pitch_max_deg = 90.0"),
     r"limits\.pitch_max_deg = 90\.0 deg: expected a value in \[5, 80\] deg"),
    # the pitch bound is every controller's, not the MPC's alone
    (lambda t: t + "\n[mpc]\npitch_max_deg = 25.0\n", r"mpc\.pitch_max_deg: .*same for every controller.*\[limits\] pitch_max_deg \(= 25\.0\)"),
    (lambda t: t.replace("seed = 1", "seed = 1.5"), r"seed = 1\.5: expected an integer"),
    (lambda t: t + "\n[mpc]\ndepth_leash = 0.0\n", r"mpc\.depth_leash = 0\.0 m: expected a value in \[1, 100\] m"),
    (lambda t: t + "\n[current]\ndown = 2.0\n", r"current\.down = 2\.0 m/s: expected a value in \[-0\.5, 0\.5\] m/s"),
])
def test_bad_scenario_files_are_rejected(edit, match):
    with pytest.raises(ScenarioError, match=match):
        loads_scenario(edit(bundled_scenario_text("cruise_depth_step")), origin="x.toml")


def test_mpc_scheduling_is_for_cruise_scenarios():
    with pytest.raises(ScenarioError, match=r"mpc\.schedule is for mode = 'cruise' only"):
        loads_scenario(bundled_scenario_text("glide_sawtooth") + "\n[mpc]\nschedule = true\n", origin="x.toml")


def test_cli_tune_then_sim_with_the_gains(tmp_path):
    g = tmp_path / "gains.json"
    r = CliRunner().invoke(main, ["tune", "pid", "--mode", "cruise", "--out", str(g)])
    assert r.exit_code == 0, r.output
    assert "PM 60.0 deg" in r.stdout and g.exists()
    r = CliRunner().invoke(main, ["sim", "cruise_depth_step", "--controller", "pid", "--gains", str(g),
                                  "--json", "--out", str(tmp_path), "--duration", "60"])
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert set(d) == {"scenario", "controller", "metrics", "events"} and d["controller"] == "pid"
    # a shortened run has its own folder, and so has a run of a gains file (named after it and its hash)
    import hashlib
    run = tmp_path / f"cruise_depth_step-pid-gains-gains-{hashlib.sha256(g.read_bytes()).hexdigest()[:6]}-60s"
    assert run.joinpath("closed_loop.png").stat().st_size > 10_000
    written = json.loads(run.joinpath("metrics.json").read_text())
    assert written.pop("provenance")["gains"] == {"path": str(g), "sha256": hashlib.sha256(g.read_bytes()).hexdigest()}
    assert written == d
    header = run.joinpath("timeseries.csv").read_text().splitlines()[0].split(",")
    assert header[:2] == ["t [s]", "u [m/s]"] and "depth_ref [m]" in header and "delta_h_actual [rad]" in header
    r = CliRunner().invoke(main, ["sim", "no_such_scenario"])
    assert r.exit_code == 2 and "not a bundled scenario" in r.stderr


def test_cli_tune_mpc_sweep(tmp_path):
    r = CliRunner().invoke(main, ["tune", "mpc", "--horizons", "10,20", "--effort", "1,3", "--duration", "30",
                                  "--out", str(tmp_path), "--json"])
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout)
    rows, best = out["runs"], out["recommended"]
    assert {(x["horizon"], x["effort_scale"]) for x in rows} == {(10, 1.0), (10, 3.0), (20, 1.0), (20, 3.0)}
    # the recommendation is one of the runs, and meets its own rule
    assert best is not None and (best["horizon"], best["effort_scale"]) in {(x["horizon"], x["effort_scale"]) for x in rows}
    # 30 s is too short to settle: the rule ranks by the depth RMSE instead
    assert best["depth_rmse_m"] <= 1.05 * min(x["depth_rmse_m"] for x in rows) and best["not_solved"] == 0
    assert "depth RMSE" in best["why"] and "settling could not decide" in best["why"]
    assert best["tracking"] == "depth_rmse_m" and "the recommendation was made on depth RMSE" in r.stderr
    # a heavier effort weight moves the rudders less, at either horizon
    for N in (10, 20):
        lo, hi = (next(x for x in rows if x["horizon"] == N and x["effort_scale"] == k) for k in (1.0, 3.0))
        assert hi["rudder_travel_rad"] < lo["rudder_travel_rad"]
    assert (tmp_path / "mpc_tradeoff.png").stat().st_size > 10_000
    r = CliRunner().invoke(main, ["tune", "mpc", "--scenario", "glide_sawtooth", "--duration", "10", "--out", str(tmp_path)])
    assert r.exit_code != 0 and "sweeps cruise scenarios" in r.output
    # a run that ends before the depth step measures nothing: refused before any run
    r = CliRunner().invoke(main, ["tune", "mpc", "--horizons", "10", "--effort", "1", "--duration", "15",
                                  "--out", str(tmp_path)])
    assert r.exit_code == 2 and "ends at or before cruise_depth_heading's depth step (t = 20 s)" in r.output


def test_the_sweep_recommendation_settles_by_settling_when_every_run_settled():
    from petrel_ctrl.mpc_sweep import recommend
    row = {"not_solved": 0, "p95_solve_ms": 1.0, "rudder_travel_rad": 1.0, "horizon": 20, "effort_scale": 1.0}
    rows = [{**row, "depth_settling_s": 50.0, "depth_rmse_m": 3.0},
            {**row, "depth_settling_s": 51.0, "depth_rmse_m": 9.0, "rudder_travel_rad": 0.5, "effort_scale": 3.0},
            {**row, "depth_settling_s": 70.0, "depth_rmse_m": 2.0, "rudder_travel_rad": 0.1, "effort_scale": 9.0}]
    best = recommend(rows, 0.1)
    assert best["tracking"] == "depth_settling_s" and best["effort_scale"] == 3.0  # within 5 %, less travel
    rows[0]["depth_settling_s"] = None  # one run did not settle: RMSE decides, and says so
    best = recommend(rows, 0.1)
    assert best["tracking"] == "depth_rmse_m" and best["effort_scale"] == 9.0
    assert "settling could not decide" in best["why"]


# --- step metrics against responses whose answer is known ------------------------------------


def _first_order(t, t_step, y0, y1, tau):
    return np.where(t < t_step, y0, y1 + (y0 - y1) * np.exp(-(t - t_step) / tau))


def test_step_metrics_of_a_first_order_response():
    """y = y1 + (y0 - y1) exp(-t / tau): rise 10-90 % = tau ln 9, no overshoot, settling
    into 2 % at tau ln 50, on the sample grid."""
    t = np.arange(0.0, 200.0, 0.01)
    y = _first_order(t, 10.0, 10.0, 30.0, 5.0)
    m = cl.step_metrics(t, y, 10.0, 10.0, 30.0, 0.02)
    assert m["rise_time_s"] == pytest.approx(5.0 * math.log(9.0), abs=0.02)
    assert m["overshoot_pct"] == 0.0
    assert m["settling_time_s"] == pytest.approx(5.0 * math.log(50.0), abs=0.02)
    assert m["steady_state_error"] < 1e-9


def test_step_metrics_of_a_response_that_stops_short():
    """A first-order lag to half the step (y -> y0 + 0.5 dy): it passes 10 % but never 90 %,
    so there is no rise time (NaN, not a number read off the first sample), nor settling
    into the 2 % band; the steady-state error is the missing half, 10."""
    t = np.arange(0.0, 200.0, 0.01)
    y = _first_order(t, 10.0, 10.0, 20.0, 5.0)  # aims at 20 of a step to 30
    m = cl.step_metrics(t, y, 10.0, 10.0, 30.0, 0.02)
    assert math.isnan(m["rise_time_s"]) and math.isnan(m["settling_time_s"])
    assert m["overshoot_pct"] == 0.0
    assert m["steady_state_error"] == pytest.approx(10.0, abs=1e-6)


def test_step_metrics_of_an_underdamped_response():
    """Second order, zeta = 0.3: overshoot exp(-pi zeta / sqrt(1 - zeta^2)) of the step."""
    zeta, wn = 0.3, 0.5
    t = np.arange(0.0, 300.0, 0.01)
    wd = wn * math.sqrt(1 - zeta**2)
    s = 1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / math.sqrt(1 - zeta**2) * np.sin(wd * t))
    m = cl.step_metrics(t, 5.0 - 2.0 * s, 0.0, 5.0, 3.0, 0.02)  # a downward step of 2
    assert m["overshoot_pct"] == pytest.approx(100 * math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2)), rel=1e-4)


@pytest.mark.parametrize("direction", [+1.0, -1.0])
def test_a_180_deg_heading_step_either_way_round_has_no_360_deg_error(direction):
    """0 -> 180 deg: turning to port ends at -180 deg, the same heading.  Before, the metrics
    called that a 360 deg steady-state error."""
    t = np.arange(0.0, 300.0, 0.1)
    psi = _first_order(t, 20.0, 0.0, direction * 180.0, 10.0)
    m = cl.heading_step_metrics(t, psi, 20.0, 0.0, 180.0, 0.02)
    assert m["steady_state_error"] < 1e-6
    assert m["rise_time_s"] == pytest.approx(10.0 * math.log(9.0), abs=0.11)
    assert m["overshoot_pct"] == 0.0


def test_a_heading_step_across_north_is_the_short_step():
    """350 -> 10 deg is a 20 deg step to starboard, whether the heading reads 370 or 10."""
    t = np.arange(0.0, 200.0, 0.1)
    psi = _first_order(t, 10.0, 350.0, 370.0, 5.0)
    m = cl.heading_step_metrics(t, psi, 10.0, 350.0, 10.0, 0.02)
    assert m["steady_state_error"] < 1e-6
    assert m["rise_time_s"] == pytest.approx(5.0 * math.log(9.0), abs=0.11)


def test_the_time_series_as_python_control_data_and_files(r1, cruise_design, tmp_path):
    """to_response(): python-control's TimeResponseData with every channel named, the
    same numbers; save(): CSV and .npz with names and units that read back exactly."""
    sc = load_scenario("cruise_depth_step")
    res = cl.run(r1, sc, ap.CruiseAutopilot.from_design(cruise_design), duration=20.0)
    resp = res.to_response()
    import control

    assert isinstance(resp, control.TimeResponseData)
    assert list(resp.input_labels) == ["m0", "lp", "gamma_r", "n", "delta_h", "delta_v"]
    z = list(resp.output_labels).index("z")
    np.testing.assert_array_equal(resp.outputs[z], res["z"])
    np.testing.assert_array_equal(resp.outputs[list(resp.output_labels).index("depth_ref")], res.refs["depth"])
    np.testing.assert_array_equal(resp.inputs, res.u.T)
    npz = np.load(res.save(tmp_path / "ts.npz"))
    names, units = list(npz["names"]), list(npz["units"])
    assert names[0] == "t" and units[names.index("theta")] == "rad" and units[names.index("n_actual")] == "rev/s"
    np.testing.assert_array_equal(npz["theta"], res["theta"])
    csv = np.genfromtxt(res.save(tmp_path / "ts.csv"), delimiter=",", names=True)
    np.testing.assert_allclose(csv["z_m"], res["z"], rtol=1e-9)
    with pytest.raises(cl.InputError, match="csv or .npz"):
        res.save(tmp_path / "ts.txt")


@pytest.mark.slow
def test_cli_tune_glide_flags_the_loops_too_slow_for_a_leg():
    # the glide heading loops settle in ~1100-1500 s, longer than a 90 m dive (~390 s at
    # 30 deg): flagged, with the numbers; the pitch loops (~40 s) are not
    r = CliRunner().invoke(main, ["tune", "pid", "--mode", "glide", "--json"])
    assert r.exit_code == 0, r.output
    rows = {x["loop"].split(" (")[0]: x for x in json.loads(r.stdout)}
    assert not rows["heading, dive"]["settles_within_a_leg"] and not rows["heading, climb"]["settles_within_a_leg"]
    assert rows["pitch, dive"]["settles_within_a_leg"] and rows["pitch, climb"]["settles_within_a_leg"]
    text = CliRunner().invoke(main, ["tune", "pid", "--mode", "glide"]).stdout
    assert text.count("SLOW      settles in") == 2 and "it will not settle within one leg" in text
