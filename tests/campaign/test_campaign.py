"""Robustness campaigns: sampling, plants, executors, resume, rerun, the guard and the screen."""

from __future__ import annotations

import dataclasses
import math

import control
import matplotlib.pyplot as plt
import numpy as np
import pytest
from click.testing import CliRunner

from petrel_ctrl import autopilots
from petrel_ctrl import campaign as cp
from petrel_ctrl.campaign import report, screen
from petrel_ctrl.campaign.spec import VARIATIONS
from petrel_ctrl.cli import main
from petrel_ctrl.errors import CampaignError, ParameterError
from petrel_ctrl.linearization import linearize
from petrel_ctrl.trim import trim_cruise

SMALL = """
name = "small"
description = "a test campaign"
samples = {samples}
seed = {seed}
sampler = "{sampler}"
controllers = ["pid", "mpc"]
duration = {duration}
[[scenario]]
name = "cruise_depth_heading"
[scenario.vary]
depth_step = [0.0, 30.0]
heading_change_deg = [-30.0, 30.0]
current_speed = [0.0, 0.2]
[plant]
alternatives = ["petrel", "petrel_turn_calibrated"]
[plant.uncertain]
"viscous.Z_alpha" = {{ dist = "uniform_factor", lo = 0.7, hi = 1.3 }}
"viscous.K_beta" = {{ dist = "uniform_offset", lo = -0.05, hi = 0.05 }}
"mass.z_w" = {{ dist = "normal_factor", sigma = 0.1 }}
"""


def small(samples=2, seed=3, sampler="lhs", duration=30.0, **kw) -> cp.Campaign:
    text = SMALL.format(samples=samples, seed=seed, sampler=sampler, duration=duration)
    for k, v in kw.items():
        text = text.replace(k, v)
    return cp.loads_campaign(text, origin="small.toml")


def _without_timings(recs):
    return [{k: v for k, v in r.items() if not k.startswith("time.")} for r in recs]


# --- files and sampling ---------------------------------------------------------------------


@pytest.mark.parametrize("name", cp.BUNDLED_CAMPAIGNS)
def test_bundled_campaigns_load(name):
    c = cp.load_campaign(name)
    assert c.n_runs == c.samples * len(c.scenarios) * len(c.controllers) >= 200
    assert {u.key for u in c.uncertain} >= {"viscous.Z_alpha", "viscous.M_q", "mass.z_w"}
    # the zero Table 2 coefficients are perturbed additively (a factor on 0 does nothing)
    assert all(u.dist.endswith("offset") for u in c.uncertain if u.key in ("viscous.K_beta", "viscous.Y_p"))


@pytest.mark.parametrize("sampler", ["lhs", "sobol", "random", "saltelli"])
def test_sampling_is_reproducible_by_seed(sampler):
    a, b = cp.campaign_cases(small(8, sampler=sampler)), cp.campaign_cases(small(8, sampler=sampler))
    assert a == b
    c = cp.campaign_cases(small(8, seed=4, sampler=sampler))
    assert [x.parameters for x in a] != [x.parameters for x in c]


def test_latin_hypercube_strata_and_pairing():
    n = 10
    cases = cp.campaign_cases(small(n))
    pid = [c for c in cases if c.controller == "pid"]
    mpc = [c for c in cases if c.controller == "mpc"]
    # every sample is flown by both controllers on the same plant, variation and seed
    assert [(c.plant, c.parameters, c.variations, c.seed) for c in pid] == \
        [(c.plant, c.parameters, c.variations, c.seed) for c in mpc]
    # Latin hypercube: each variation has exactly one sample in each of the n strata
    for k, (name, lo, hi) in enumerate(small(n).scenarios[0].vary):
        v = np.array([dict(c.variations)[name] for c in pid])
        assert sorted(np.floor((v - lo) / (hi - lo) * n).astype(int)) == list(range(n))
    # a uniform factor stays in its range, applied to the alternative's own nominal value
    for c in pid:
        nominal = cp.spec.load_vehicle(c.plant).viscous.Z_alpha
        assert 0.7 * nominal <= dict(c.parameters)["viscous.Z_alpha"] <= 1.3 * nominal
        assert -0.05 <= dict(c.parameters)["viscous.K_beta"] <= 0.05
    assert {c.plant for c in pid} == {"petrel", "petrel_turn_calibrated"}


def test_perturbed_plant_and_varied_scenario(r1):
    case = cp.campaign_cases(small(3))[0]
    plant = cp.perturbed_plant(r1, case.parameters)
    p = dict(case.parameters)
    assert plant.viscous.Z_alpha == p["viscous.Z_alpha"] and plant.viscous.K_beta == p["viscous.K_beta"]
    assert plant.mass.z_w == p["mass.z_w"]
    assert plant.viscous.M_q == r1.viscous.M_q and plant.geometry == r1.geometry
    # an invalid value is the parameter set's own error, not a silent clip
    with pytest.raises(ParameterError, match="mass.m_p"):
        cp.perturbed_plant(r1, (("mass.m_p", -1.0),))
    c = small(3)
    sc = cp.varied_scenario(c.scenarios[0].scenario, case.variations, case.seed, 30.0)
    v = dict(case.variations)
    assert sc.depth_ref[-1] == (20.0, 10.0 + v["depth_step"])
    assert sc.heading_ref_deg[-1] == (60.0, v["heading_change_deg"])
    assert sc.current.speed_surface == sc.current.speed_deep == v["current_speed"]
    assert sc.seed == case.seed and sc.duration == 30.0


@pytest.mark.parametrize("edit, match", [
    (("samples = 2", "samples = 0"), r"samples = 0: expected a value in \[1, 1e\+06\]"),
    (("samples = 2", "samples = 2.5"), r"samples = 2\.5: expected an integer"),
    (('sampler = "lhs"', 'sampler = "grid"'), r"sampler = 'grid': expected one of"),
    (('"viscous.Z_alpha"', '"viscous.Z_alfa"'), r"'viscous.Z_alfa' is not a parameter"),
    (('dist = "uniform_factor"', 'dist = "beta"'), r"dist = 'beta': expected one of"),
    (("lo = 0.7, hi = 1.3", "lo = 1.3, hi = 0.7"), r"lo = 1\.3 must be < hi = 0\.7"),
    (("sigma = 0.1", "sigma = -0.1"), r"sigma = -0\.1: expected a value in \(0, 1e\+06\]"),
    (("depth_step = [0.0, 30.0]", "depth_step = [0.0, 600.0]"), r"vary.depth_step = 600 .*outside|600\.0 m: expected"),
    (("depth_step = [0.0, 30.0]", "depth_step = [0.0, 295.0]"), r"takes the depth to 305 m, outside"),
    (("current_speed", "wind_speed"), r"vary.wind_speed is not a variation"),
    (('controllers = ["pid", "mpc"]', 'controllers = ["lqr"]'), r"controllers = \['lqr'\]: expected"),
    (('alternatives = ["petrel", "petrel_turn_calibrated"]', 'alternatives = ["nosuch.toml"]'), "nosuch.toml"),
    (("duration = 30.0", "duration = 30.0\nworkers = 4"), r"unknown key\(s\) \['workers'\]"),
])
def test_bad_campaign_files_are_rejected(edit, match):
    with pytest.raises(CampaignError, match=match):
        small(**{edit[0]: edit[1]})


def test_variation_ranges_are_declared_for_their_modes():
    glide = SMALL.format(samples=2, seed=1, sampler="lhs", duration=30.0).replace(
        "cruise_depth_heading", "glide_sawtooth")
    with pytest.raises(CampaignError, match="vary.depth_step is for cruise scenarios"):
        cp.loads_campaign(glide)
    assert set(VARIATIONS) == {"depth_step", "heading_change_deg", "current_speed", "current_direction_deg",
                               "current_down"}


# --- runs ------------------------------------------------------------------------------------


def test_meets_spec_judges_the_metrics():
    sc = small().scenarios[0].scenario  # depth 10 -> 30 m, heading 0 -> 90 deg
    good = {"m.depth_step.settling_time_s": 40.0, "m.depth_step.overshoot_pct": 2.0, "m.max_limit_violation": 0.0}
    assert cp.meets_spec(sc, good) == (True, "")
    bad = {**good, "m.heading_step.settling_time_s": None, "m.heading_step.overshoot_pct": 30.0}
    ok, why = cp.meets_spec(sc, bad)
    assert not ok and "heading_step not settled" in why and "heading_step overshoot 27 deg > 9 deg" in why
    assert cp.meets_spec(sc, {**good, "m.max_limit_violation": 0.01})[0] is False
    # a small step is judged as if it were SMALL_STEP: 30 % of a 1 m step is 0.3 m <= 10 % of 5 m
    small_step = dataclasses.replace(sc, depth_ref=((0.0, 10.0), (20.0, 11.0)))
    assert cp.meets_spec(small_step, {**good, "m.depth_step.overshoot_pct": 30.0})[0] is True
    assert cp.meets_spec(small_step, {**good, "m.depth_step.overshoot_pct": 60.0})[0] is False
    assert cp.runner.SMALL_STEP["depth_step"] == 5.0


@pytest.mark.slow
def test_an_unstable_plant_is_flagged_diverged_with_no_nan(tmp_path):
    """z_w < 0: the centre of gravity above the centre of buoyancy, an inverted pendulum."""
    c = small(1, duration=200.0, **{'"mass.z_w" = { dist = "normal_factor", sigma = 0.1 }':
                                    '"mass.z_w" = { dist = "uniform_offset", lo = -0.30, hi = -0.28 }'})
    recs = [cp.run_case(c, case) for case in cp.campaign_cases(c)]
    for r in recs:
        assert r["status"] == "diverged", r["spec_failures"]
        assert r["meets_spec"] is False and r["error_type"] == "DivergenceError"
        assert 0 < r["diverged_t"] <= 200.0
        assert not any(isinstance(v, float) and not math.isfinite(v) for v in r.values())
        assert r["spec_failures"].startswith("diverged: ")


def test_a_failing_run_is_recorded_not_raised():
    c = small(1)
    case = dataclasses.replace(cp.campaign_cases(c)[0], parameters=(("mass.m_p", -1.0),))
    r = cp.run_case(c, case)
    assert r["status"] == "error" and r["error_type"] == "ParameterError" and "mass.m_p" in r["error_message"]
    assert r["error_where"].endswith("in _validate_fields") or ".py:" in r["error_where"]


@pytest.mark.slow
def test_resume_runs_only_the_missing_cases_and_rerun_reproduces(tmp_path):
    c = small(2)
    out = tmp_path / "res"
    first = cp.run_campaign(c, out, limit=3, progress=False)
    assert (first.ran, first.skipped) == (3, 0)
    with pytest.raises(CampaignError, match="already holds results"):
        cp.run_campaign(c, out, progress=False)
    with pytest.raises(CampaignError, match="different campaign"):
        cp.run_campaign(small(2, seed=9), out, resume=True, progress=False)
    second = cp.run_campaign(c, out, resume=True, progress=False)
    assert (second.ran, second.skipped, second.total) == (1, 3, 4)
    _, table = cp.read_results(out)
    ids = table.column("case_id").to_pylist()
    assert sorted(ids) == sorted(x.case_id for x in cp.campaign_cases(c))  # each once
    again = cp.run_campaign(c, out, resume=True, progress=False)
    assert again.ran == 0
    r = cp.rerun_case(out, ids[0])
    assert r.differences == {}, r.differences
    assert r.record["status"] == "ok" and r.result is not None
    # the screen run again over the recorded cases changes nothing else, and here nothing
    before = cp.store.records(cp.read_results(out)[1])
    assert cp.rescreen(out, progress=False) == 4
    assert cp.store.records(cp.read_results(out)[1]) == before


def test_the_screen_equals_a_direct_eigenvalue_computation(r1):
    c = small(1)
    case = next(x for x in cp.campaign_cases(c) if x.controller == "pid")
    design_v, plant, sc = cp.case_setup(c, case)
    got = screen.screen_case(c, case)
    # independent: the same loops built from transfer functions by control.feedback, as
    # a newcomer would by hand (continuous PIDs, actuators in the plant)
    d = autopilots.pid_design(design_v, sc)
    sys = linearize(trim_cruise(plant, sc.initial_speed, depth=sc.initial_depth), drop=("x", "y"), actuators=True)
    L = d.loops
    K = control.append(control.ss(L["pitch"].controller), control.ss(L["depth"].controller),
                       control.ss(L["heading"].controller), control.ss(L["speed"].controller))
    # controller inputs: e_theta = theta_cmd - theta with theta_cmd = C_d (0 - z); outputs
    # delta_h, theta_cmd, delta_v, n: build the static wiring around the block-diagonal K
    outs = list(sys.output_labels)
    ins = list(sys.input_labels)
    P = sys[[outs.index(n) for n in ("theta", "z", "psi", "u")], [ins.index(n) for n in ("delta_h", "delta_v", "n")]]
    # K's inputs [e_theta, e_z, e_psi, e_u] = [theta_cmd - theta, -z, -psi, -u] (references at
    # zero); its outputs [delta_h, theta_cmd, delta_v, n]; the plant's inputs [delta_h, delta_v, n]
    Kss = control.ss(K)
    nP, nK = P.nstates, Kss.nstates
    A_P, B_P, C_P = np.asarray(P.A), np.asarray(P.B), np.asarray(P.C)
    A_K, B_K, C_K, D_K = (np.asarray(m) for m in (Kss.A, Kss.B, Kss.C, Kss.D))
    # e = M y_K + N y_P,  u_P = S y_K
    M = np.zeros((4, 4))
    M[0, 1] = 1.0
    N = -np.eye(4)
    S = np.zeros((3, 4))
    S[0, 0] = S[1, 2] = S[2, 3] = 1.0
    # y_K = C_K x_K + D_K e = C_K x_K + D_K (M y_K + N C_P x_P)  ->  y_K = G (C_K x_K + D_K N C_P x_P)
    G = np.linalg.inv(np.eye(4) - D_K @ M)
    YK_xP, YK_xK = G @ D_K @ N @ C_P, G @ C_K
    E_xP, E_xK = M @ YK_xP + N @ C_P, M @ YK_xK
    A = np.block([[A_P + B_P @ S @ YK_xP, B_P @ S @ YK_xK], [B_K @ E_xP, A_K + B_K @ E_xK]])
    ev = np.linalg.eigvals(A)
    assert nP + nK == A.shape[0]
    assert got["screen.stable"] == bool(ev.real.max() < 0)
    assert got["screen.max_real"] == pytest.approx(float(ev.real.max()), rel=1e-6, abs=1e-9)


def test_the_mpc_screen_on_the_design_plant_is_the_design_lqr(r1):
    c = small(1, **{'alternatives = ["petrel", "petrel_turn_calibrated"]': 'alternatives = ["petrel"]'})
    case = next(x for x in cp.campaign_cases(c) if x.controller == "mpc")
    case = dataclasses.replace(case, parameters=())  # the nominal plant: the design's own closed loop
    got = screen.screen_case(c, case)
    _, _, sc = cp.case_setup(c, case)
    from petrel_ctrl.control.mpc import unconstrained_poles

    m = next(iter(autopilots.mpc_models(r1, sc).values()))
    poles = unconstrained_poles(m, autopilots.mpc_weights(sc))
    assert got["screen.max_abs_z_state_feedback"] == pytest.approx(float(np.max(np.abs(np.exp(poles * m.h)))),
                                                                   rel=1e-9)
    assert got["screen.stable"] is True and got["screen.max_abs_z"] < 1.0


@pytest.mark.parametrize("controller", ["pid", "mpc"])
def test_the_glide_screen_judges_the_nominal_design_stable(controller):
    """The glide loops leave z (and x, y) to the sawtooth supervisor: the screen must not
    read their integrators as instability; and the glide MPC's Riccati weights pass
    python-control's symmetry check."""
    text = SMALL.format(samples=1, seed=1, sampler="lhs", duration=30.0)
    text = text.replace("cruise_depth_heading", "glide_sawtooth").replace("depth_step = [0.0, 30.0]\n", "")
    c = dataclasses.replace(cp.loads_campaign(text), alternatives=("petrel",), uncertain=())
    case = next(x for x in cp.campaign_cases(c) if x.controller == controller)
    got = screen.screen_case(c, case)
    assert got["screen.error"] == "" and got["screen.stable"] is True, got


@pytest.mark.slow
def test_serial_and_dask_give_identical_tables(tmp_path):
    c = small(2)
    cp.run_campaign(c, tmp_path / "serial", cp.SerialExecutor(), progress=False)
    with cp.DaskExecutor(workers=2) as ex:
        assert ex.workers == 2
        cp.run_campaign(c, tmp_path / "dask", ex, progress=False)
    a = cp.store.records(cp.read_results(tmp_path / "serial")[1])
    b = cp.store.records(cp.read_results(tmp_path / "dask")[1])
    assert len(a) == len(b) == 4
    assert _without_timings(a) == _without_timings(b)


@pytest.mark.slow
def test_cli_run_report_rerun(tmp_path):
    f = tmp_path / "small.toml"
    f.write_text(SMALL.format(samples=1, seed=5, sampler="lhs", duration=25.0))
    out = tmp_path / "out"
    runner = CliRunner()
    res = runner.invoke(main, ["campaign", "run", str(f), "--out", str(out), "--serial", "--no-progress"])
    assert res.exit_code == 0, res.output
    assert "2 runs on serial" in res.output and (out / "report" / "index.html").exists()
    # the report says the controllers flew under one bound, the scenario's
    page = (out / "report" / "index.html").read_text()
    assert "every controller flew it under a pitch bound of 20 deg" in page, page[:3000]
    res = runner.invoke(main, ["campaign", "report", str(out), "--json"])
    assert res.exit_code == 0, res.output
    assert '"recorded": 2' in res.output
    res = runner.invoke(main, ["campaign", "rerun", str(out), "0-00000-mpc"])
    assert res.exit_code == 0 and "reproduces the record exactly" in res.output, res.output
    assert (out / "rerun" / "0-00000-mpc" / "closed_loop.png").exists()
    res = runner.invoke(main, ["campaign", "rerun", str(out), "0-00009-mpc"])
    assert res.exit_code == 2 and "is not in" in res.output
    res = runner.invoke(main, ["campaign", "run", str(f), "--out", str(out), "--serial", "--workers", "2"])
    assert res.exit_code == 2 and "--serial runs in this process" in res.output


# --- Sobol' indices ---------------------------------------------------------------------------


def test_the_saltelli_design_gives_the_ishigami_indices():
    """Ishigami's function, whose Sobol' indices are known in closed form (Saltelli et al.
    2008, sec. 4.7: a = 7, b = 0.1)."""
    from scipy.stats import sobol_indices
    n, d, a, b = 4096, 3, 7.0, 0.1
    X = -np.pi + 2 * np.pi * cp.cases.saltelli_design(n, d, 5)
    f = np.sin(X[:, 0]) + a * np.sin(X[:, 1]) ** 2 + b * X[:, 2] ** 4 * np.sin(X[:, 0])
    V = a**2 / 8 + b * np.pi**4 / 5 + b**2 * np.pi**8 / 18 + 0.5
    V1 = 0.5 * (1 + b * np.pi**4 / 5) ** 2
    V2 = a**2 / 8
    V13 = b**2 * np.pi**8 * (1 / 18 - 1 / 50)
    res = sobol_indices(func=cp.cases.sobol_design_values(f, n, d), n=n)
    np.testing.assert_allclose(res.first_order, [V1 / V, V2 / V, 0.0], atol=0.03)
    np.testing.assert_allclose(res.total_order, [(V1 + V13) / V, V2 / V, V13 / V], atol=0.03)
    with pytest.raises(ValueError, match="expected 20 values"):
        cp.cases.sobol_design_values(f[:19], 4, 3)


def test_saltelli_cases_are_the_design_blocks():
    c = small(4, sampler="saltelli")
    dims = c.dimensions(0)
    assert dims == ("v.depth_step", "v.heading_change_deg", "v.current_speed", "p.viscous.Z_alpha",
                    "p.viscous.K_beta", "p.mass.z_w", "a.plant")
    assert c.scenario_samples(0) == 4 * (7 + 2) and c.n_runs == 2 * 36
    # one plant alternative (a factor applies to the alternative's own nominal value, so
    # drawing the plant moves the factored parameters too): 6 dimensions, 32 samples
    c = small(4, sampler="saltelli", **{'alternatives = ["petrel", "petrel_turn_calibrated"]': 'alternatives = ["petrel"]'})
    dims = c.dimensions(0)
    assert dims[-1] == "p.mass.z_w" and c.scenario_samples(0) == 32
    pid = [x for x in cp.campaign_cases(c) if x.controller == "pid"]
    assert len(pid) == 32

    def row(case):
        return [{**dict(case.variations), **dict(case.parameters)}[k[2:]] for k in dims]

    A, B = [row(x) for x in pid[:4]], [row(x) for x in pid[4:8]]
    assert all(a[m] != b[m] for a, b in zip(A, B) for m in range(6))
    for k in range(6):  # block k: A with dimension k taken from B
        ABk = [row(x) for x in pid[8 + 4 * k:12 + 4 * k]]
        assert all(r[m] == (b[m] if m == k else a[m]) for r, a, b in zip(ABk, A, B) for m in range(6))
    with pytest.raises(CampaignError, match=r"samples = 6: the saltelli sampler needs a power of 2 \(e.g. 4 or 8\)"):
        small(6, sampler="saltelli")


def test_sobol_sensitivity_apportions_a_known_additive_response():
    """Runs whose 'depth RMS error' is depth_step + 100 current_speed: a linear response in two
    independent uniform inputs, so S1 = ST = each term's share of the variance (30^2 / 12 and
    20^2 / 12) and every other dimension 0 exactly; a diverged run leaves that output incomplete."""
    from petrel_ctrl.campaign.report import sobol_sensitivity
    n = 256
    c = small(n, sampler="saltelli")
    runs = []
    for x in cp.campaign_cases(c):
        v = dict(x.variations)
        y = v["depth_step"] + 100.0 * v["current_speed"]
        runs.append({"case_id": x.case_id, "scenario_index": x.scenario, "sample": x.sample,
                     "controller": x.controller, "status": "ok", "meets_spec": y < 20.0,
                     "m.depth_rmse_m": y, "m.pitch_max_deg": y if x.controller == "pid" else 5.0})
    runs[2] = {**runs[2], "status": "diverged", "m.pitch_max_deg": None}  # sample 1, pid
    s = sobol_sensitivity(c, runs)
    share = {"v.depth_step": 75.0 / (75.0 + 100.0 / 3), "v.current_speed": (100.0 / 3) / (75.0 + 100.0 / 3)}
    for ctrl in ("pid", "mpc"):
        t = s["scenarios"][0]["by_controller"][ctrl]
        ind = t["outputs"]["m.depth_rmse_m"]["indices"]
        for d in c.dimensions(0):
            assert ind[d]["first"] == pytest.approx(share.get(d, 0.0), abs=0.08 if d in share else 1e-12), d
            assert ind[d]["total"] == pytest.approx(share.get(d, 0.0), abs=0.08 if d in share else 1e-12), d
        assert ind["v.depth_step"]["total_ci"][0] < ind["v.depth_step"]["total"] < ind["v.depth_step"]["total_ci"][1]
        assert "meets_spec" in t["outputs"]
    # the diverged run has no pitch metric: incomplete; "diverged" varies for pid only
    assert s["scenarios"][0]["by_controller"]["pid"]["incomplete"] == {"m.pitch_max_deg": 1}
    assert "m.pitch_max_deg" not in s["scenarios"][0]["by_controller"]["mpc"]["outputs"]  # constant 5
    assert "diverged" in s["scenarios"][0]["by_controller"]["pid"]["outputs"]
    assert sobol_sensitivity(small(4), runs) is None  # a Latin hypercube has no Saltelli design
    from petrel_ctrl.plotting import campaign_sobol
    fig = campaign_sobol(s)  # one panel per scenario and controller, and the colour bar
    assert len(fig.axes) == 3 and fig.axes[0].get_xticklabels()[0].get_text() == "depth_step"
    plt.close(fig)


def test_a_trial_of_a_bundled_campaign_never_writes_over_its_curated_report(tmp_path, monkeypatch):
    # a clone holds the curated summary alone (no campaign.json): a run into that folder is
    # refused, and a trial with other samples goes to its own folder by default
    monkeypatch.chdir(tmp_path)
    curated = tmp_path / "reports/campaigns/robust_cruise/report/summary.json"
    curated.parent.mkdir(parents=True)
    curated.write_text('{"curated": true}')
    runner = CliRunner()
    res = runner.invoke(main, ["campaign", "run", "robust_cruise", "--serial", "--limit", "1", "--no-progress"])
    assert res.exit_code == 2 and "is not overwritten" in res.output
    res = runner.invoke(main, ["campaign", "run", "robust_cruise", "--serial", "--samples", "1", "--limit", "1",
                               "--no-progress"])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "reports/campaigns/robust_cruise-1samples/report/summary.json").exists()
    assert curated.read_text() == '{"curated": true}'


# --- test_campaign_mpc_only_metric ------------------------------------------------
# |pitch| past the MPC's soft bound is the MPC's metric: the runner records it for MPC
# runs only, and a report of older results that carry it for PID runs too shows it for
# the MPC alone (distributions, rank correlations).

def test_the_runner_records_the_soft_bound_excess_for_the_mpc_only():
    c = cp.load_campaign("robust_cruise")
    c = dataclasses.replace(c, samples=1, duration=5.0)
    recs = {r["controller"]: r for r in (cp.run_case(c, k) for k in cp.campaign_cases(c))}
    assert set(recs) == {"pid", "mpc"} and all(r["status"] == "ok" for r in recs.values())
    assert "m.pitch_past_soft_bound_deg" not in recs["pid"]
    mpc = recs["mpc"]
    # the cruise bound, 20 deg, is every controller's, and each record says so
    assert mpc["m.pitch_past_soft_bound_deg"] == max(0.0, mpc["m.pitch_max_deg"] - 20.0)
    assert recs["pid"]["m.pitch_bound_deg"] == mpc["m.pitch_bound_deg"] == 20.0


def _runs(n=12):
    rng = np.random.default_rng(2)
    out = []
    for ctrl in ("pid", "mpc"):
        for i in range(n):
            out.append({"controller": ctrl, "plant": "petrel", "status": "ok", "p.viscous.Z_alpha": rng.uniform(0.7, 1.3),
                        "m.pitch_max_deg": 25.0 + i, "m.pitch_past_soft_bound_deg": max(0.0, i - 5.0)})
    return out


def test_a_report_of_older_results_shows_the_metric_for_the_mpc_alone():
    runs = _runs()
    d = report._distributions(runs)
    assert set(d["m.pitch_past_soft_bound_deg"]["by_controller"]) == {"mpc"}
    assert set(d["m.pitch_max_deg"]["by_controller"]) == {"mpc", "pid"}
    assert d["m.pitch_past_soft_bound_deg"]["by_controller"]["mpc"]["max"] == 6.0
    s = report._sensitivity(runs)["by_controller"]
    assert "m.pitch_past_soft_bound_deg" in s["mpc"] and "m.pitch_past_soft_bound_deg" not in s["pid"]
    assert "m.pitch_max_deg" in s["pid"]


def test_the_cost_estimate_is_the_counts_times_each_kinds_cost():
    import dataclasses

    from petrel_ctrl import kinds

    c = cp.load_campaign("robust_cruise")
    est = cp.cost_estimate(c)
    dur = c.duration if c.duration is not None else c.scenarios[0].scenario.duration
    n = sum(c.scenario_samples(j) for j in range(len(c.scenarios)))
    assert est.runs == c.n_runs == n * len(c.controllers)
    assert est.simulated_s == pytest.approx(n * dur * len(c.controllers), rel=1e-12)
    assert est.worker_s == pytest.approx(n * dur * sum(kinds.get(k).cost_s("cruise") for k in c.controllers),
                                         rel=1e-12)
    first = cp.cost_estimate(c, runs=10)  # a --limit: its share
    assert first.runs == 10 and first.worker_s == pytest.approx(est.worker_s * 10 / est.runs, rel=1e-12)
    big = cp.cost_estimate(dataclasses.replace(c, samples=1_000_000))
    assert big.worker_s == pytest.approx(est.worker_s * 1_000_000 / c.samples, rel=1e-9)


def test_a_campaign_past_the_cost_limit_is_refused_before_anything_runs(tmp_path):
    out = tmp_path / "big"
    res = CliRunner().invoke(main, ["campaign", "run", "robust_cruise", "--samples", "1000000", "--out", str(out)])
    assert res.exit_code == 2
    assert "robust_cruise: 2000000 runs" in res.output and "worker-hours" in res.output
    assert "--accept-cost" in res.output and "--limit N" in res.output
    assert not out.exists()  # refused before the folder, the cases or a cluster


_BOX = """
name = "box"
description = "a test campaign"
samples = 1
seed = 3
controllers = ["pid"]
duration = 10.0
[[scenario]]
name = "cruise_depth_step"
[plant.uncertain]
{lines}
"""


@pytest.mark.parametrize("lines, match", [
    ('"viscous.X0" = { dist = "uniform_factor", lo = -1.0, hi = 1.0 }',
     r"on 'petrel' \(at viscous\.X0 = 0\.34\): viscous\.X0 = 0\.34: expected a value in \[-10, 0\)"),
    ('"mass.z_w" = { dist = "normal_offset", sigma = 1.0 }',  # its +-4 sigma edge
     r"\(at mass\.z_w = -3\.877\d*\): mass\.z_w = -3\.877\d* m: expected a value in \[-2, 2\] m"),
    # each edge alone is a valid vehicle (120-140 kg, 121-139 kg against 117-143): their corner is not
    ('"mass.m_h" = { dist = "uniform_factor", lo = 0.9, hi = 1.1 }\n'
     '"mass.m_w" = { dist = "uniform_factor", lo = 0.5, hi = 1.5 }',
     r"\(at mass\.m_h = 90, mass\.m_w = 9\): mass: m_h \+ m_w \+ m_p \+ m_r = 111 kg against m_displaced = 130 kg"),
])
def test_a_box_reaching_an_invalid_plant_is_refused_when_the_campaign_is_read(lines, match):
    with pytest.raises(CampaignError, match=r"^box\.toml: \[plant\.uncertain\] reaches a plant that is not a valid "
                                            r"vehicle .*" + match + r".*; narrow the box$"):
        cp.loads_campaign(_BOX.format(lines=lines), origin="box.toml")


def test_a_box_inside_the_valid_ranges_is_read():
    c = cp.loads_campaign(_BOX.format(lines='"mass.m_h" = { dist = "uniform_factor", lo = 0.9, hi = 1.1 }\n'
                                            '"mass.m_w" = { dist = "uniform_factor", lo = 0.9, hi = 1.1 }'),
                          origin="box.toml")
    assert [u.key for u in c.uncertain] == ["mass.m_h", "mass.m_w"]
