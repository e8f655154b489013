"""The exported C autopilots, PID and LQI (issue 37): the library builds with the strict
flags and no allocator, and flown back to back with the Python controller (the same
measurements in, every sample) it gives the same commands to 1e-9 of each actuator's range
(the PID's bit for bit), the same counts (saturation; clipped and governed steps) and glide
switches, on every bundled scenario, on a gain schedule, on a gains file, and beyond the
nominal: a large-step scenario on a perturbed reading-B plant, and random inputs.

These tests need cmake and a C compiler (``.ci/run`` installs them where missing); without
them they fail, saying so, rather than pass having tested nothing.
"""

from __future__ import annotations

import dataclasses
import json
import math
import subprocess

import numpy as np
import pytest
from click.testing import CliRunner

from petrel_ctrl import closed_loop, kinds
from petrel_ctrl.campaign.spec import perturbed_plant
from petrel_ctrl.cli import main
from petrel_ctrl.control.interface import Measurement, References
from petrel_ctrl.errors import ExportError, InputError
from petrel_ctrl.export import SILController, export_controller, read_manifest, toolchain
from petrel_ctrl.scenario import load_scenario
from petrel_ctrl.signals import CONTROL_NAMES

BUNDLED = ("cruise_depth_step", "cruise_heading_step", "cruise_depth_heading", "cruise_speed_step",
           "cruise_infeasible_bounds", "glide_sawtooth", "glide_sawtooth_current")
#: agreement asked of the commands, as a fraction of each actuator's Table 3 range
TOL = 1e-9


@pytest.fixture(scope="module", autouse=True)
def _compiler():
    try:
        toolchain()
    except ExportError as exc:
        pytest.fail(f"the C export tests need a C toolchain: {exc}")


class BackToBack:
    """Flies the Python controller and steps the C one beside it on the same inputs."""

    def __init__(self, py, c, vehicle):
        self.py, self.c, self.mode, self.name = py, c, py.mode, py.name
        lo, hi = (np.array(b, dtype=float) for b in zip(*(vehicle.limits.bounds(n) for n in CONTROL_NAMES)))
        self.range = hi - lo
        self.worst = np.zeros(len(CONTROL_NAMES))
        self.commands: list[np.ndarray] = []

    def start(self, meas, refs, u0):
        self.py.start(meas, refs, u0)
        self.c.start(meas, refs, u0)

    def step(self, t, meas, refs):
        u_py, u_c = self.py.step(t, meas, refs), self.c.step(t, meas, refs)
        assert np.all(np.isfinite(u_c)), (t, u_c)
        self.worst = np.maximum(self.worst, np.abs(u_py - u_c) / self.range)
        self.commands.append(u_c)
        return u_py

    @property
    def events(self):
        return self.py.events


def _export(tmp_path_factory, vehicle, sc, kind="pid", **kw):
    ctrl = kinds.get(kind).build(vehicle, sc, **kw)
    folder = tmp_path_factory.mktemp("export")
    export_controller(ctrl, folder, {"test": True})
    return folder


def _back_to_back(vehicle, plant, sc, folder, kind="pid", **kw):
    run = BackToBack(kinds.get(kind).build(vehicle, sc, **kw), SILController(folder), plant)
    res = closed_loop.run(plant, sc, run)
    assert run.worst.max() <= TOL, dict(zip(CONTROL_NAMES, run.worst))
    assert run.c.events == run.py.events
    return run, res


@pytest.mark.parametrize("kind", ["pid", "lqi"])
@pytest.mark.parametrize("name", BUNDLED)
def test_the_c_autopilot_flies_every_bundled_scenario_as_the_python_one(name, kind, r1, tmp_path_factory):
    sc = load_scenario(name)
    folder = _export(tmp_path_factory, r1, sc, kind)
    run, res = _back_to_back(r1, r1, sc, folder, kind)
    # the events compared are real: the glide turned
    if sc.mode == "glide":
        assert len(run.c.events["switches"]) >= 3
    m = read_manifest(folder)
    assert m["build"]["dynamic_allocation"] is False
    assert 0 < m["build"]["static_memory_bytes"]["controller_state"] < 4096


def test_the_scheduled_cruise_autopilot_agrees_across_a_speed_step(r1, tmp_path_factory):
    sc = load_scenario("cruise_speed_step")
    folder = _export(tmp_path_factory, r1, sc, schedule=True)
    run, _ = _back_to_back(r1, r1, sc, folder, schedule=True)
    assert len(read_manifest(folder)["design"]["schedule"]["speeds_mps"]) == 4
    # the schedule acted: the speeds flown span more than one design interval's gains
    assert run.py.pids["speed"].gains != run.py.gains.gains["speed"]


def _large_step(tmp_path):
    f = tmp_path / "large_step.toml"
    f.write_text("""name = "large_step"
description = "10 -> 80 m and 0 -> 170 deg at once, at 1.2 m/s"
mode = "cruise"
duration = 250.0
dt = 0.1
seed = 20261225
[initial]
speed = 1.2
depth = 10.0
heading_deg = 0.0
[reference]
depth = [[0.0, 10.0], [5.0, 80.0]]
heading_deg = [[0.0, 0.0], [5.0, 170.0], [150.0, -170.0]]
speed = [[0.0, 1.2], [100.0, 1.9]]
[noise]
depth = 0.05
heading_deg = 0.5
pitch_deg = 0.2
roll_deg = 0.2
speed = 0.02
rate_degps = 0.3
[limits]
pitch_max_deg = 20.0
""")
    return load_scenario(str(f))


@pytest.mark.parametrize("kind", ["pid", "lqi"])
def test_a_large_step_on_a_perturbed_reading_b_plant_agrees_and_keeps_the_limits(kind, r1, reading_b, tmp_path,
                                                                                   tmp_path_factory):
    sc = _large_step(tmp_path)
    rng = np.random.default_rng(37)  # a plant this test draws, not one any design saw
    keys = ("viscous.Z_alpha", "viscous.M_alpha", "viscous.M_q", "viscous.N_dv", "viscous.Y_beta")
    plant = perturbed_plant(reading_b, tuple((k, getattr(reading_b.viscous, k.split(".")[1]) * f)
                                             for k, f in zip(keys, rng.uniform(0.7, 1.3, len(keys)))))
    folder = _export(tmp_path_factory, r1, sc, kind)
    run, res = _back_to_back(r1, plant, sc, folder, kind)
    U = np.array(run.commands)
    for i, n in enumerate(CONTROL_NAMES):
        lo, hi = plant.limits.bounds(n)
        assert np.all((U[:, i] >= lo) & (U[:, i] <= hi)), n
        rate = plant.actuators.rate[i]
        if math.isfinite(rate):
            assert np.all(np.abs(np.diff(U[:, i])) <= rate * sc.dt * (1 + 1e-12)), n
    ev = run.c.events  # the limits were reached, and the two agree on them
    if kind == "pid":
        assert ev["saturated_s"]["depth"] > 5.0 and ev["saturated_s"]["heading"] > 1.0
    else:
        assert ev["clipped"] > 10 and ev["reference_governed"] > 100 and ev["heading_governed"] > 100


def test_a_gains_file_is_flown_as_given(r1, tmp_path, tmp_path_factory):
    gains = tmp_path / "g.json"
    res = CliRunner().invoke(main, ["tune", "pid", "--mode", "cruise", "--speed", "1.2", "--out", str(gains)])
    assert res.exit_code == 0, res.output
    from petrel_ctrl.control import autopilot

    g = autopilot.load_gains(str(gains))
    sc = load_scenario("cruise_depth_step")
    folder = _export(tmp_path_factory, r1, sc, gains=g)
    assert read_manifest(folder)["design"]["trim"]["speed_mps"] == pytest.approx(1.2)
    _back_to_back(r1, r1, sc, folder, gains=g)


def test_the_library_builds_with_the_strict_flags_and_links_no_allocator(r1, tmp_path_factory):
    folder = _export(tmp_path_factory, r1, load_scenario("glide_sawtooth"))
    cmake = (folder / "CMakeLists.txt").read_text()
    for flag in ("-Wall", "-Wextra", "-Werror", "-std=c99", "-pedantic", "-ffp-contract=off"):
        assert flag in cmake
    # the manifest's claim, checked again by hand on every object of the static library
    undefined = subprocess.run(["nm", "-u", str(folder / "build" / "libpetrel_autopilot.a")],
                               capture_output=True, text=True, check=True).stdout.split()
    assert not {"malloc", "calloc", "realloc", "free"} & set(undefined)
    assert "fmod" in undefined  # the listing is real: the heading wrap's fmod is there
    out = subprocess.run([str(folder / "build" / "petrel_footprint")], capture_output=True, text=True, check=True)
    assert json.loads(out.stdout)["smoke_step_status"] == 0


def test_non_finite_input_and_a_step_before_start_are_refused_as_by_the_python(r1, tmp_path_factory):
    sc = load_scenario("cruise_depth_step")
    folder = _export(tmp_path_factory, r1, sc)
    c, py = SILController(folder), kinds.get("pid").build(r1, sc)
    meas = Measurement(z=10.0, phi=0.0, theta=0.0, psi=0.0, u=1.5, q=0.0, r=0.0, act=np.zeros(6))
    refs = References(depth=10.0, heading=0.0, speed=1.5)
    with pytest.raises(InputError, match="stepped before it was started"):
        c.step(0.0, meas, refs)
    tp = py.trim
    c.start(meas, refs, tp.u)
    py.start(meas, refs, tp.u)
    bad = dataclasses.replace(meas, theta=math.nan)
    with pytest.raises(InputError, match="not finite"):
        c.step(0.0, bad, refs)
    with pytest.raises(InputError):
        py.step(0.0, bad, refs)
    # a refused step leaves the state as it was: the next good step agrees
    np.testing.assert_array_equal(c.step(0.1, meas, refs), py.step(0.1, meas, refs))


def test_an_export_whose_manifest_lists_no_sources_is_refused_clearly(r1, tmp_path_factory, tmp_path):
    folder = _export(tmp_path_factory, r1, load_scenario("cruise_depth_step"))
    m = json.loads((folder / "manifest.json").read_text())
    del m["files"]
    (folder / "manifest.json").write_text(json.dumps(m))
    res = CliRunner().invoke(main, ["sim", "cruise_depth_step", "--sil", str(folder), "--out", str(tmp_path)])
    assert res.exit_code == 2 and "lists no source files" in res.stderr and "Traceback" not in res.output


def test_export_refuses_a_folder_of_the_users_and_a_machine_without_a_compiler(tmp_path, monkeypatch):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep me")
    res = CliRunner().invoke(main, ["export", "pid", "--out", str(mine)])
    assert res.exit_code == 2 and "not an earlier export" in res.stderr
    assert (mine / "notes.txt").read_text() == "keep me" and sorted(p.name for p in mine.iterdir()) == ["notes.txt"]
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))
    res = CliRunner().invoke(main, ["export", "pid", "--out", str(tmp_path / "new")])
    assert res.exit_code == 2 and "needs cmake" in res.stderr and "Traceback" not in res.output
    res = CliRunner().invoke(main, ["export", "mpc", "--out", str(tmp_path / "x")])
    assert res.exit_code == 2 and "not exported yet" in res.stderr


@pytest.mark.parametrize("kind", ["pid", "lqi"])
def test_sim_sil_gives_the_python_metrics_and_refuses_a_scenario_it_was_not_built_for(kind, tmp_path):
    exp = tmp_path / "exp"
    res = CliRunner().invoke(main, ["export", kind, "--mode", "glide", "--out", str(exp)])
    assert res.exit_code == 0, res.output
    out = tmp_path / "runs"
    metrics = {}
    for extra in ([], ["--sil", str(exp)]):
        res = CliRunner().invoke(main, ["sim", "glide_sawtooth", "--controller", kind, "--duration", "900", "--json",
                                        "--out", str(out), *extra])
        assert res.exit_code == 0, res.output
        metrics[bool(extra)] = json.loads(res.stdout)["metrics"]
    for d in metrics.values():
        d.pop("wall_time_s")
    if kind == "pid":  # bit for bit
        assert metrics[True] == metrics[False]
    else:  # to rounding
        assert set(metrics[True]) == set(metrics[False])
        for k, v in metrics[False].items():
            assert metrics[True][k] == pytest.approx(v, rel=1e-9, abs=1e-9), k
    assert sorted(p.name for p in out.iterdir())[1].startswith(f"glide_sawtooth-{kind}-sil-exp-")
    other = "mpc" if kind == "pid" else "pid"
    for args, msg in ((["cruise_depth_step", "--controller", kind], "is a glide autopilot"),
                      (["glide_sawtooth", "--controller", kind, "--schedule"], "--schedule"),
                      (["glide_sawtooth", "--controller", other], f"is a {kind}")):
        res = CliRunner().invoke(main, ["sim", *args, "--sil", str(exp), "--out", str(out)])
        assert res.exit_code == 2 and msg in res.stderr, res.output


@pytest.mark.parametrize("name", ["cruise_depth_heading", "glide_sawtooth"])
def test_the_lqi_on_random_inputs_far_outside_any_flight_agrees_to_rounding(name, r1, tmp_path_factory):
    """Open loop: 3000 samples drawn wide (the estimate and the integrators wander far from
    any trim, the governor and the limits act, the glide turns many times)."""
    sc = load_scenario(name)
    py = kinds.get("lqi").build(r1, sc)
    folder = tmp_path_factory.mktemp("export")
    export_controller(kinds.get("lqi").build(r1, sc), folder)
    c = SILController(folder)
    lo, hi = (np.array(b, dtype=float) for b in zip(*(r1.limits.bounds(n) for n in CONTROL_NAMES)))
    rng = np.random.default_rng(4000 + len(name))

    def draw(m=None):
        if m is not None:
            return dataclasses.replace(m, z=m.z + rng.normal(0, 5))
        return Measurement(z=rng.uniform(-20, 150), phi=rng.normal(0, 0.3), theta=rng.normal(0, 0.5),
                           psi=rng.uniform(-6 * math.pi, 6 * math.pi), u=rng.uniform(0.2, 2.6), q=rng.normal(0, 0.2),
                           r=rng.normal(0, 0.2), act=rng.uniform(lo, hi))

    refs = lambda: References(depth=rng.uniform(0, 120), heading=rng.uniform(-4 * math.pi, 4 * math.pi),  # noqa: E731
                              speed=rng.uniform(0.5, 2.4))
    m, r = draw(), refs()
    u0 = np.clip(rng.uniform(lo, hi), lo, hi)
    py.start(m, r, u0)
    c.start(m, r, u0)
    for k in range(3000):
        m, r = (draw(), refs()) if k % 3 else (draw(m), r)
        diff = np.abs(c.step(0.1 * k, m, r) - py.step(0.1 * k, m, r)) / (hi - lo)
        assert diff.max() <= TOL, (k, dict(zip(CONTROL_NAMES, diff)))
    assert c.events == py.events
    assert py.events["clipped"] > 100
    if sc.mode == "glide":
        assert len(py.events["switches"]) > 100


@pytest.mark.parametrize("name, schedule, anti_windup", [
    ("cruise_depth_heading", False, "back_calculation"), ("cruise_speed_step", True, "conditional"),
    ("glide_sawtooth", False, "none"), ("glide_sawtooth", False, "conditional")])
def test_random_inputs_far_outside_any_flight_give_the_same_commands(name, schedule, anti_windup, r1,
                                                                     tmp_path_factory):
    """Open loop, no plant: 3000 samples of measurements and references drawn wide (headings
    over +-3 turns, depths across and beyond the band, speeds past the schedule's ends),
    so every branch of the wrap, the limits, the schedule, the sawtooth and each
    anti-windup scheme is taken; one loop has its own back-calculation time constant, one
    an integral time so short that the constant takes its floor."""
    from petrel_ctrl.control import autopilot

    sc = load_scenario(name)
    base = kinds.get("pid").build(r1, sc, schedule=schedule)
    gains = dataclasses.replace(base.gains, settings=dataclasses.replace(base.gains.settings, anti_windup=anti_windup))

    def make():
        if sc.mode == "cruise":
            ctrl = autopilot.CruiseAutopilot(gains, base.trim, base.schedule)
        else:
            ctrl = autopilot.GlideAutopilot(gains, base.dive, base.climb, base.depth_top, base.depth_bottom)
        first, second = list(ctrl.pids.values())[:2]
        first.limits = dataclasses.replace(first.limits, t_t=3.0)
        # an integral time of 0.01 s: the back-calculation constant takes its floor, 2 h
        second.gains = dataclasses.replace(second.gains, kp=second.gains.kp or 1.0, ki=100 * (second.gains.kp or 1.0))
        return ctrl

    py = make()
    folder = tmp_path_factory.mktemp("export")
    export_controller(make(), folder)
    c = SILController(folder)
    rng = np.random.default_rng(3000 + len(name))

    def draw():
        m = Measurement(z=rng.uniform(-20, 150), phi=rng.normal(0, 0.3), theta=rng.normal(0, 0.5),
                        psi=rng.uniform(-6 * math.pi, 6 * math.pi), u=rng.uniform(0.2, 2.6), q=rng.normal(0, 0.2),
                        r=rng.normal(0, 0.2), act=rng.normal(0, 1, 6))
        return m, References(depth=rng.uniform(0, 120), heading=rng.uniform(-4 * math.pi, 4 * math.pi),
                             speed=rng.uniform(0.5, 2.4))

    m, refs = draw()
    u0 = py.trim.u if sc.mode == "cruise" else py.dive.u
    py.start(m, refs, u0)
    c.start(m, refs, u0)
    for k in range(3000):
        m, refs = draw() if k % 3 else (dataclasses.replace(m, z=m.z + rng.normal(0, 5)), refs)
        np.testing.assert_array_equal(c.step(0.1 * k, m, refs), py.step(0.1 * k, m, refs), err_msg=f"sample {k}")
    assert c.events == py.events
    assert read_manifest(folder)["design"]["loops"][c.loops[0] if sc.mode == "glide" else "pitch"]["anti_windup"] \
        == anti_windup
    if sc.mode == "glide":
        assert len(py.events["switches"]) > 100
