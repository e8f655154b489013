"""The command line as a user runs it."""

from __future__ import annotations

import json
import math

import pytest
from click.testing import CliRunner

from petrel_ctrl.cli import main


@pytest.mark.slow
def test_paper_json(tmp_path):
    out = tmp_path / "paper"
    res = CliRunner().invoke(main, ["paper", "--json", "--out", str(out)])
    assert res.exit_code == 0, res.output
    rows = json.loads(res.stdout)
    assert {"case", "quantity", "unit", "paper", "model", "rel_error", "kind"} <= set(rows[0])
    assert len(rows) == 17
    assert json.loads((out / "validation.json").read_text()) == rows
    assert "| 4.4 spiral | turning diameter |" in (out / "validation.md").read_text()
    for case in ("4_1", "4_2", "4_3", "4_4"):
        assert (out / f"fig_{case}.png").stat().st_size > 10_000


def test_bad_parameter_file_is_one_clear_line(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("name = 'x'\n")
    res = CliRunner().invoke(main, ["paper", "--params", str(bad), "--out", str(tmp_path)])
    assert res.exit_code == 2
    assert "petrel-ctrl: error:" in res.stderr and "missing key" in res.stderr
    assert "Traceback" not in res.output + res.stderr


def test_trim_json_shape():
    res = CliRunner().invoke(main, ["trim", "glide", "--path-angle-deg", "-30", "--speed", "0.4", "--json"])
    assert res.exit_code == 0, res.output
    d = json.loads(res.stdout)
    assert {"kind", "spec", "x", "u", "residual", "active_limits", "eigenvalues"} <= set(d)
    assert d["kind"] == "glide" and d["residual"] < 1e-9
    assert abs(d["spec"]["path_angle"] + 0.5235987755982988) < 1e-12  # radians inside
    assert set(d["x"]) == {"u", "v", "w", "p", "q", "r", "phi", "theta", "psi", "x", "y", "z"}
    assert all(len(e) == 2 and e[0] < 0 for e in d["eigenvalues"])  # a stable glide


def test_trim_table_and_equilibrium():
    res = CliRunner().invoke(main, ["trim", "equilibrium", "--m0", "0.5", "--lp", "0.05"])
    assert res.exit_code == 0, res.output
    assert "theta" in res.stdout and "-27.0" in res.stdout  # the zigzag pitch, deg


def test_trim_outside_the_envelope_is_one_line():
    """The envelope's edge in physical words; the solver's account behind --verbose."""
    res = CliRunner().invoke(main, ["trim", "cruise", "--speed", "2.6"])
    assert res.exit_code == 2 and "Traceback" not in res.stderr
    assert "fastest level cruise of this model is about 2.5 m/s" in res.stderr and "n = 17 rev/s" in res.stderr
    assert "IPOPT" not in res.stderr and "--verbose" in res.stderr
    res = CliRunner().invoke(main, ["--verbose", "trim", "cruise", "--speed", "2.6"])
    assert res.exit_code == 2 and "no equilibrium found" in res.stderr and "n=max" in res.stderr


@pytest.mark.parametrize("args, words", [
    (["trim", "glide", "--path-angle-deg", "-20", "--m0", "0.5"],
     "shallowest steady dive of this model at |m0| = 0.5 kg has a path angle of about -21"),
    (["trim", "glide", "--path-angle-deg", "-60", "--m0", "0.5"], "steepest steady dive"),
    (["trim", "spiral", "--m0", "0.5", "--lp", "0.01", "--radius", "100"],
     "tightest steady spiral of this model at m0 = 0.5, lp = 0.01 has a radius of about 16"),
])
def test_envelope_edges_in_physical_words(args, words):
    res = CliRunner().invoke(main, args)
    assert res.exit_code == 2 and words in res.stderr, res.stderr
    assert "Nearest feasible" in res.stderr and len(res.stderr.splitlines()[0]) < 400


def test_every_cli_angle_is_in_degrees():
    """One convention: each angle option ends in -deg and takes degrees (30 deg of rudder is
    in range; as radians it was rejected)."""
    res = CliRunner().invoke(main, ["trim", "turn", "--n", "10", "--delta-v-deg", "30", "--json"])
    assert res.exit_code == 0, res.output
    assert json.loads(res.stdout)["u"]["delta_v"] == pytest.approx(math.radians(30.0))
    for kind in ("cruise", "glide", "turn", "spiral", "equilibrium"):
        h = CliRunner().invoke(main, ["trim", kind, "--help"]).stdout
        for opt in ("--delta-v ", "--delta-h ", "--gamma-r ", "--path-angle "):
            assert opt not in h, (kind, opt)
    res = CliRunner().invoke(main, ["trim", "equilibrium", "--m0", "0.5", "--lp", "0.01", "--gamma-r-deg", "20"])
    assert res.exit_code == 0 and "gamma_r" in res.stdout and "20 deg" in res.stdout


def test_trim_tables_print_no_round_off_and_name_the_modes():
    res = CliRunner().invoke(main, ["trim", "glide", "--path-angle-deg", "-30", "--m0", "0.5"])
    assert res.exit_code == 0
    assert "e-2" not in res.stdout and " -0 " not in res.stdout
    assert "pitch pendulum" in res.stdout and "roll pendulum" in res.stdout
    d = json.loads(CliRunner().invoke(main, ["trim", "glide", "--path-angle-deg", "-30", "--m0", "0.5",
                                             "--json"]).stdout)
    assert d["x"]["v"] == 0.0 and d["x"]["phi"] == 0.0  # the symmetric glide's round-off is not data


def test_a_missing_required_option_is_a_usage_error():
    res = CliRunner().invoke(main, ["trim", "turn", "--radius", "10"])
    assert res.exit_code == 2 and "needs --n" in res.output and "Traceback" not in res.output


def test_python_m_runs_the_cli():
    import subprocess
    import sys

    r = subprocess.run([sys.executable, "-m", "petrel_ctrl", "--help"], capture_output=True, text=True)
    assert r.returncode == 0 and "petrel-ctrl" in r.stdout and "trim" in r.stdout


def test_linearize_writes_named_matrices(tmp_path):
    import numpy as np
    import scipy.io

    for suffix in (".npz", ".mat"):
        out = tmp_path / f"lin{suffix}"
        res = CliRunner().invoke(main, ["linearize", "cruise", "--n", "13.3", "--out", str(out),
                                        "--drop", "x,y,psi,z"])
        assert res.exit_code == 0, res.output
        d = dict(np.load(out)) if suffix == ".npz" else scipy.io.loadmat(out)
        assert d["A"].shape == (8, 8) and d["B"].shape == (8, 6)
        if suffix == ".mat":  # a cell array of unpadded strings, as MATLAB users expect
            assert d["state_names"].dtype == object
            names = [str(c[0]) for c in d["state_names"].ravel()]
        else:
            names = [str(s) for s in d["state_names"]]
        assert names == ["u", "v", "w", "p", "q", "r", "phi", "theta"]
        # the operating point of exactly those states
        x = np.ravel(d["x_trim"])
        assert len(x) == 8 and x[0] == pytest.approx(1.9544, rel=1e-3) and abs(x[1]) < 1e-12
    res = CliRunner().invoke(main, ["linearize", "cruise", "--n", "13.3", "--out", str(tmp_path / "x.txt")])
    assert res.exit_code != 0 and "ending .npz or .mat" in res.output


def test_sim_flies_a_plant_that_is_not_the_design_model(tmp_path):
    """sim --plant-params: the MPC designed on R1 flies the B plant (the public route a
    robustness study takes); the run completes within Table 3 and names its plant."""
    from petrel_ctrl import params

    plant = tmp_path / "b.toml"
    plant.write_text(params.bundled_text("petrel_turn_calibrated"))
    res = CliRunner().invoke(main, ["sim", "cruise_depth_step", "--controller", "mpc", "--plant-params", str(plant),
                                    "--duration", "60", "--out", str(tmp_path), "--json"])
    assert res.exit_code == 0, res.output
    d = json.loads(res.stdout)
    assert d["metrics"]["max_limit_violation"] == 0.0 and d["events"]["not_solved"] == 0
    # the design step says what it does and how long it took, on stderr (stdout stays JSON)
    assert "petrel-ctrl: designing the mpc for cruise_depth_step: done in" in res.stderr
    same = CliRunner().invoke(main, ["sim", "cruise_depth_step", "--controller", "mpc", "--duration", "60",
                                     "--out", str(tmp_path / "r1"), "--json"])
    # a different plant flies differently: the depth histories are not the same
    assert json.loads(same.stdout)["metrics"]["depth_rmse_m"] != d["metrics"]["depth_rmse_m"]


@pytest.mark.slow
def test_review_prints_the_checks_and_writes_them(tmp_path):
    """The PID glide review: every check on a line, the JSON with the loops' analyses
    beside it, the sensitivity figure; exit status 0 (no check failed on the bundled
    design)."""
    out = tmp_path / "rv"
    res = CliRunner().invoke(main, ["review", "pid", "--mode", "glide", "--out", str(out)])
    assert res.exit_code == 0, res.output + res.stderr
    assert "pid design review, glide (glide_sawtooth)" in res.stdout
    data = json.loads((out / "review.json").read_text())
    assert data["status"] in ("pass", "warn") and len(data["checks"]) > 10
    assert {"pid dive", "pid climb"} <= set(data["loops"])
    assert all(c["name"] in res.stdout for c in data["checks"])
    assert (out / "fig_sensitivity.png").stat().st_size > 10_000


@pytest.mark.slow
def test_review_exit_status_says_a_check_failed(tmp_path):
    """A scenario whose hard depth bounds exclude its own trim: status 1, the failed check
    printed with its reason; a mode that contradicts the scenario is a usage error."""
    sc = tmp_path / "bad.toml"
    from petrel_ctrl.scenario import bundled_scenario_text
    text = bundled_scenario_text("cruise_depth_heading") + "\n[mpc]\nhard_bounds = true\ndepth_min = 20.0\n"
    sc.write_text(text)
    res = CliRunner().invoke(main, ["review", "mpc", "--scenario", str(sc), "--out", str(tmp_path / "o")])
    assert res.exit_code == 1, res.output
    assert "fail" in res.stdout and "hard bounds feasible at the trim" in res.stdout
    res = CliRunner().invoke(main, ["review", "pid", "--mode", "glide", "--scenario", "cruise_depth_heading"])
    assert res.exit_code == 2 and "--mode" in res.output and "Traceback" not in res.output


def test_help_and_argument_errors_import_no_numerics():
    # --help and a usage error answer without python-control, matplotlib, scipy.stats, OSQP
    # or Dask (seconds of import on a 2-core machine): the commands import them when run.
    # CasADi (0.4 s) stays: the trim commands' options are read from the trim registry
    import subprocess
    import sys

    probe = ("import sys; from petrel_ctrl.cli import main\n"
             "try:\n    main(sys.argv[1:])\nexcept SystemExit:\n    pass\n"
             "print(sorted(m for m in ('control', 'matplotlib', 'scipy.stats', 'osqp', 'dask') "
             "if m in sys.modules))")
    for args in (["--help"], ["sim", "--help"], ["review", "nope"], ["campaign", "show", "--help"],
                 ["trim", "glide", "--help"], ["mission", "x", "--controller", "nope"]):
        out = subprocess.run([sys.executable, "-c", probe, *args], capture_output=True, text=True, check=True)
        assert out.stdout.strip().splitlines()[-1] == "[]", (args, out.stdout, out.stderr)


def test_the_registry_lists_every_kind_module_and_the_bundled_names_every_file():
    import pkgutil

    from petrel_ctrl import campaign, kinds

    modules = {m.name for m in pkgutil.iter_modules(kinds.__path__)} - {"base", "mpc_checks"}
    assert set(kinds.NAMES) == modules
    assert all(kinds.get(n).name == n for n in kinds.NAMES)
    assert campaign.BUNDLED_CAMPAIGNS == ("robust_cruise", "robust_glide")


def test_an_existing_output_file_is_replaced_only_with_force(tmp_path):
    # the one convention of every command that writes a file (linearize here, the cheapest):
    # an existing --out is refused and left as it was; --force replaces it
    out = tmp_path / "mine.npz"
    out.write_bytes(b"the user's own file")
    args = ["linearize", "cruise", "--speed", "1.5", "--out", str(out)]
    res = CliRunner().invoke(main, args)
    assert res.exit_code == 2 and "exists: it is not replaced without --force" in res.output
    assert out.read_bytes() == b"the user's own file"
    res = CliRunner().invoke(main, [*args, "--force"])
    assert res.exit_code == 0, res.output
    import numpy as np

    assert np.load(out)["A"].shape[0] > 0


# --- test_robust_cli --------------------------------------------------------------
# ``tune pid --robust`` and ``review --robust``: what they refuse, naming the option, before
# any work (the tuning and the review themselves are in analyses/robust_design.py and the
# module tests).

@pytest.mark.parametrize(("args", "match"), [
    (["tune", "pid", "--mode", "glide", "--robust", "robust_cruise"], "tunes the cruise autopilot"),
    (["tune", "pid", "--mode", "cruise", "--robust", "robust_cruise", "--speed", "1.2"],
     "--speed is the nominal tuner's"),
    (["tune", "pid", "--mode", "cruise", "--robust", "robust_cruise", "--dt", "0.2"], "--dt is the nominal tuner's"),
    (["tune", "pid", "--mode", "cruise", "--robust", "robust_cruise", "--scenario", "glide_sawtooth"],
     "scenario 'glide_sawtooth' is a glide scenario"),
    (["review", "pid", "--gains", "g.json"], "--gains goes with --robust"),
    (["review", "pid", "--robust", "robust_cruise", "--envelope"], "--envelope is the single-plant review's"),
    (["review", "pid", "--robust", "robust_cruise", "--plant-params", "p.toml"],
     "--plant-params is the single-plant review's"),
])
def test_refused_before_any_work(args, match):
    r = CliRunner().invoke(main, args)
    assert r.exit_code == 2 and match in r.output, r.output


def test_an_unknown_design_set_is_named():
    r = CliRunner().invoke(main, ["review", "pid", "--robust", "no_such_campaign"])
    assert r.exit_code == 2 and "no_such_campaign" in r.output, r.output


@pytest.mark.parametrize("args, match", [
    (["review", "mpc", "--schedule"], "the gain schedule is the cruise PID's, not the mpc cruise's"),
    (["review", "pid", "--mode", "glide", "--schedule"], "the gain schedule is the cruise PID's, not the pid glide's"),
    (["review", "pid", "--robust", "robust_cruise", "--schedule"], "--schedule is the single-plant review's"),
])
def test_review_schedule_refusals_name_the_option(tmp_path, args, match):
    res = CliRunner().invoke(main, [*args, "--out", str(tmp_path / "r")])
    assert res.exit_code == 2 and match in res.output and "--schedule" in res.output
    assert not (tmp_path / "r").exists()  # refused before anything was designed or written


@pytest.mark.slow  # the schedule at 16 speeds: about 25 s
def test_review_schedule_judges_the_schedule_and_writes_its_rows(tmp_path):
    res = CliRunner().invoke(main, ["review", "pid", "--schedule", "--out", str(tmp_path / "r")])
    assert res.exit_code == 0, res.output
    d = json.loads((tmp_path / "r" / "schedule.json").read_text())
    assert d["verdict"] == "pass" and d["speeds"] == 16 and d["nodes_mps"] == [0.8, 1.2, 1.6, 2.0]
    worst = min(r["min_break_margin"] for r in d["rows"])
    assert d["worst_break_margin"] == worst >= 0.5
    review = json.loads((tmp_path / "r" / "review.json").read_text())
    [c] = [c for c in review["checks"] if c["name"].startswith("gain schedule")]
    assert c["status"] == "pass" and c["value"] == pytest.approx(worst)
    assert "wrote 3 files" in res.output


def test_a_run_on_another_plant_gets_its_own_folder_and_says_what_made_it(tmp_path):
    """Issue 39: sim used to write every run of a scenario and controller to one folder,
    whatever the plant, so a robustness run silently replaced the nominal one."""
    import hashlib
    from importlib.resources import files

    plant = files("petrel_ctrl") / "data" / "petrel_turn_calibrated.toml"
    args = ["sim", "cruise_depth_step", "--duration", "5", "--out", str(tmp_path)]
    assert CliRunner().invoke(main, args).exit_code == 0
    nominal = tmp_path / "cruise_depth_step-pid-5s" / "metrics.json"
    before = nominal.read_bytes()
    res = CliRunner().invoke(main, [*args, "--plant-params", str(plant)])
    assert res.exit_code == 0, res.output
    sha = hashlib.sha256(plant.read_bytes()).hexdigest()
    other = tmp_path / f"cruise_depth_step-pid-plant-params-petrel_turn_calibrated-{sha[:6]}-5s" / "metrics.json"
    assert nominal.read_bytes() == before  # the nominal run is left as it was
    prov = json.loads(other.read_text())["provenance"]
    assert prov["plant_params"] == {"path": str(plant), "sha256": sha}
    assert prov["params"] is None and prov["gains"] is None and prov["schedule"] is False
    assert prov["duration_s"] == 5.0 and prov["code_version"]
    assert json.loads(before)["provenance"]["plant_params"] is None


def test_a_review_on_another_plant_gets_its_own_folder(tmp_path, monkeypatch):
    from importlib.resources import files

    plant = files("petrel_ctrl") / "data" / "petrel_turn_calibrated.toml"
    monkeypatch.chdir(tmp_path)
    res = CliRunner().invoke(main, ["review", "lqi", "--plant-params", str(plant)])
    assert res.exit_code in (0, 1), res.output
    [folder] = (tmp_path / "reports" / "review").iterdir()
    assert folder.name.startswith("lqi_cruise-plant-params-petrel_turn_calibrated-")
    prov = json.loads((folder / "review.json").read_text())["provenance"]
    assert prov["plant_params"]["path"] == str(plant) and prov["controller"] == "lqi"


@pytest.mark.slow  # glide_then_sprint flown twice: about 25 s
def test_a_mission_on_another_plant_gets_its_own_folder(tmp_path, monkeypatch):
    from importlib.resources import files

    plant = files("petrel_ctrl") / "data" / "petrel_turn_calibrated.toml"
    monkeypatch.chdir(tmp_path)
    args = ["mission", "glide_then_sprint", "--controller", "pid", "--no-progress"]
    for extra in ([], ["--plant-params", str(plant)]):
        res = CliRunner().invoke(main, [*args, *extra])
        assert res.exit_code == 0, res.output
    folders = sorted((tmp_path / "reports" / "missions").iterdir())
    assert [p.name for p in folders][0] == "glide_then_sprint_pid"
    assert folders[1].name.startswith("glide_then_sprint_pid-plant-params-petrel_turn_calibrated-")
    provs = [json.loads((p / "metrics.json").read_text())["provenance"] for p in folders]
    assert provs[0]["plant_params"] is None and provs[1]["plant_params"]["path"] == str(plant)


def test_a_failed_command_leaves_no_empty_folder_behind(tmp_path, monkeypatch):
    """Issue 39: a mission that is not done by --max-duration used to leave its output
    folders, empty; one that existed before is kept."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "reports").mkdir()
    res = CliRunner().invoke(main, ["mission", "glide_then_sprint", "--controller", "pid", "--max-duration", "60",
                                    "--no-progress"])
    assert res.exit_code == 2 and "not done after max_duration = 60 s" in res.output
    assert [p.name for p in tmp_path.iterdir()] == ["reports"] and not any((tmp_path / "reports").iterdir())


def test_report_gains_takes_pid_files_only(tmp_path):
    res = CliRunner().invoke(main, ["report", "--gains", "mpc=w.json", "--out", str(tmp_path / "r")])
    assert res.exit_code == 2 and "expected pid=FILE (a PID gains file)" in res.output
