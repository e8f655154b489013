"""Identification from steady observations: recovery of known coefficients, honest
uncertainty, unidentifiable combinations named, and bad files rejected clearly."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from click.testing import CliRunner

from petrel_ctrl import params
from petrel_ctrl.cli import main
from petrel_ctrl.errors import InputError
from petrel_ctrl.identify import (ObservationError, Observations, SteadyCase, fit_steady, fitted_toml,
                                  load_observations, loads_observations, predict)

KEYS = ("viscous.Z_alpha", "viscous.X0", "viscous.N_dv", "mass.z_w")
TRUE = {"viscous.Z_alpha": 8.3, "viscous.X0": -0.30, "viscous.N_dv": 0.15, "mass.z_w": 0.118}


def _perturbed(v: params.Vehicle) -> params.Vehicle:
    visc = dataclasses.replace(v.viscous, Z_alpha=TRUE["viscous.Z_alpha"], X0=TRUE["viscous.X0"],
                               N_dv=TRUE["viscous.N_dv"])
    return dataclasses.replace(v, viscous=visc, mass=dataclasses.replace(v.mass, z_w=TRUE["mass.z_w"]))


def _synthetic(v: params.Vehicle, noise_seed: int | None = None) -> Observations:
    """The paper's cases and quantities, observed on the perturbed vehicle (with the paper
    file's sigmas), noiseless or with Gaussian noise of those sigmas."""
    paper = load_observations("paper")
    truth = _perturbed(v)
    rows = predict(truth, paper, KEYS, np.array([TRUE[k] for k in KEYS]))
    rng = np.random.default_rng(noise_seed) if noise_seed is not None else None
    cases, k = [], 0
    for c in paper.cases:
        obs = []
        for q, _, sig in c.observed:
            val = rows[k]["model"] + (0.0 if rng is None else sig * rng.standard_normal())
            obs.append((q, abs(val), sig))
            k += 1
        cases.append(SteadyCase(c.name, c.controls, tuple(obs)))
    return Observations("synthetic", "", tuple(cases))


def test_noiseless_synthetic_data_recover_the_coefficients(r1):
    fit = fit_steady(r1, _synthetic(r1), KEYS)
    assert fit.converged and not fit.unidentifiable and not fit.at_bound
    for k, e in zip(fit.keys, fit.estimate):
        assert e == pytest.approx(TRUE[k], rel=1e-6), k
    assert fit.chi2 < 1e-12


@pytest.mark.slow
def test_standard_errors_match_the_spread_over_replicates(r1):
    """50 noisy replicates: every estimate within 3 sigma of the truth on the first seeds,
    and the reported standard errors within 30 % of the estimates' spread."""
    est, ses = [], []
    for seed in range(50):
        fit = fit_steady(r1, _synthetic(r1, seed), KEYS)
        assert fit.converged
        est.append(fit.estimate)
        ses.append(fit.std_error)
        if seed < 5:
            for k, e, se in zip(fit.keys, fit.estimate, fit.std_error):
                assert abs(e - TRUE[k]) < 3 * se, (seed, k)
    spread = np.std(np.array(est), axis=0, ddof=1)
    reported = np.mean(np.array(ses), axis=0)
    np.testing.assert_allclose(reported, spread, rtol=0.30)


def test_a_pair_seen_only_in_combination_is_unidentifiable(r1):
    """One straight cruise's speed: thrust C_F n^2 against drag X0 V^2, only their ratio
    matters; the fit names the combination and gives no confident standard error."""
    obs = Observations("one", "", (SteadyCase("surge", (0, 0, 0, 13.3, 0, 0), (("speed", 1.92, 0.05),)),))
    fit = fit_steady(r1, obs, ("propeller.C_F", "viscous.X0"))
    assert len(fit.unidentifiable) == 1
    assert "propeller.C_F" in fit.unidentifiable[0] and "viscous.X0" in fit.unidentifiable[0]
    assert np.all(np.isinf(fit.std_error))


def test_the_paper_fit_and_its_file(r1, tmp_path):
    """The bundled paper set: N_dv comes out near the 0.126 the published turns need; the
    fitted file loads, carries the values, says where they came from and marks the paper's
    results it used as calibration targets."""
    obs = load_observations("paper")
    fit = fit_steady(r1, obs, KEYS)
    assert fit.converged and fit.n_observations == 15
    assert fit.estimate[KEYS.index("viscous.N_dv")] == pytest.approx(0.126, rel=0.05)
    v = params.loads(fitted_toml(params.bundled_text(), fit, obs), "fitted")
    assert v.name.endswith("(fitted)")
    assert v.viscous.N_dv == pytest.approx(fit.estimate[KEYS.index("viscous.N_dv")], rel=1e-9)
    assert "4.4 spiral/turning diameter" in v.calibration_targets()
    src = next(s for s in v.sources if s.key.endswith("N_dv"))
    assert src.identified and "identified by petrel-ctrl identify" in src.source
    # no parameter set meets the paper's numbers (docs/model.md sec. 11): R1's fit is rejected
    # by its chi2, and the errors quoted, the file's too, are inflated by the Birge ratio
    assert fit.dof == 15 - len(KEYS) and fit.rejected and fit.p_value < 1e-6
    assert np.allclose(fit.std_error_inflated, fit.std_error * math.sqrt(fit.chi2 / fit.dof))
    assert "fit rejected" in src.source and f"+- {fit.std_error_inflated[KEYS.index('viscous.N_dv')]:.3g}" in src.source


@pytest.mark.parametrize("text, words", [
    ("name = 'x'\n", "no [[case]]"),
    ("[[case]]\nname = 'a'\ncontrols = { n = 13.3 }\n[case.observed]\nspeed = [1.9, -0.1]\n", "sigma = -0.1"),
    ("[[case]]\nname = 'a'\ncontrols = { n = 13.3 }\n[case.observed]\nspeeed = [1.9, 0.1]\n", "unknown quantity"),
    ("[[case]]\nname = 'a'\ncontrols = { thrust = 13.3 }\n[case.observed]\nspeed = [1.9, 0.1]\n", "unknown ['thrust']"),
    ("[[case]]\nname = 'a'\n[case.observed]\nspeed = 1.9\n", "expected [value, sigma]"),
    ("[[case]]\nname = 'a'\n[case.observed]\nspeed = [1.9, 0.1]\n[[case]]\nname = 'a'\n[case.observed]\n"
     "speed = [1.9, 0.1]\n", "more than once"),
    ("[[case]]\nname = 'a'\n[case.observed]\nspeed = [nan, 0.1]\n", "finite"),
])
def test_bad_observation_files_get_clear_errors(text, words):
    with pytest.raises(ObservationError, match=None) as e:
        loads_observations(text, "obs.toml")
    assert words in str(e.value) and "obs.toml" in str(e.value)


def test_bad_free_keys_and_bounds(r1):
    obs = load_observations("paper")
    with pytest.raises(InputError, match="not identifiable here"):
        fit_steady(r1, obs, ("mass.m_h",))
    with pytest.raises(InputError, match="bounds of viscous.Z_alpha"):
        fit_steady(r1, obs, ("viscous.Z_alpha",), bounds={"viscous.Z_alpha": (11.0, 20.0)})


def test_cli_identify_paper_and_its_guards(tmp_path):
    out = tmp_path / "fitted.toml"
    res = CliRunner().invoke(main, ["identify", "paper", "--free", "viscous.N_dv", "--out", str(out)])
    assert res.exit_code == 0, res.output
    assert "viscous.N_dv" in res.stdout and "4.4 spiral" in res.stdout
    assert params.load(out).viscous.N_dv != params.load().viscous.N_dv
    bundled = str(params.BUNDLED_SETS and __import__("petrel_ctrl").__path__[0]) + "/data/petrel_fit.toml"
    res = CliRunner().invoke(main, ["identify", "paper", "--free", "viscous.N_dv", "--out", bundled])
    assert res.exit_code == 2 and "bundled parameter sets are not overwritten" in res.output
    res = CliRunner().invoke(main, ["identify", "paper", "--free", "viscous.nope"])
    assert res.exit_code == 2 and "not identifiable here" in res.output and "Traceback" not in res.output
    # the output is never one of the command's inputs: the user's parameter file stays as it was
    mine = tmp_path / "mine.toml"
    mine.write_text(params.bundled_text())
    before = mine.read_bytes()
    res = CliRunner().invoke(main, ["identify", "paper", "--free", "viscous.N_dv", "--params", str(mine),
                                    "--out", str(tmp_path / "." / "mine.toml")])
    assert res.exit_code == 2 and "is the command's --params input" in res.output and mine.read_bytes() == before


@pytest.mark.slow
def test_cli_report_page(tmp_path):
    """--report: the page, its figures and a validation table with R1, B and the fitted set
    side by side (the paper's 17 published numbers)."""
    import json
    out = tmp_path / "rep"
    res = CliRunner().invoke(main, ["identify", "paper", "--free", "viscous.N_dv,viscous.Z_alpha", "--report", str(out)])
    assert res.exit_code == 0, res.output
    s = json.loads((out / "summary.json").read_text())
    assert s["validation_sets"] == ["R1", "B", "fitted"] and len(s["validation"]) == 17
    assert len(s["loo"]) == 15
    html = (out / "index.html").read_text()
    assert "Leave one case out" in html and "Validation against the paper" in html
    for f in ("fig_residuals.png", "fig_correlation.png"):
        assert (out / f).stat().st_size > 10_000


# --- time series --------------------------------------------------------------------------------

SERIES_KEYS = ("viscous.Z_alpha", "viscous.X0", "mass.z_w")
SERIES_SIGMA = {"z": 0.05, "theta_deg": 0.2, "phi_deg": 0.2, "speed": 0.01}


def _dive_truth(v):
    return dataclasses.replace(v, viscous=dataclasses.replace(v.viscous, Z_alpha=8.3, X0=-0.30),
                               mass=dataclasses.replace(v.mass, z_w=0.118))


def _dive(v, seed):
    from petrel_ctrl.identify import simulate_series
    from petrel_ctrl.identify.series import steady_start
    truth = _dive_truth(v)
    t = np.arange(0.0, 200.5, 1.0)
    u = np.zeros((len(t), 6))
    u[:, 0], u[:, 1] = 0.5, np.where(t < 100, 0.05, 0.02)
    return simulate_series(truth, steady_start(truth, u[0], depth=10.0), t, u, SERIES_SIGMA, seed=seed)


@pytest.mark.slow
def test_noiseless_series_recover_the_coefficients(r1):
    from petrel_ctrl.identify import fit_series
    fit = fit_series(r1, [_dive(r1, None)], SERIES_KEYS)
    assert fit.converged and not fit.unidentifiable
    for k, e in zip(fit.keys, fit.estimate):
        assert e == pytest.approx({"viscous.Z_alpha": 8.3, "viscous.X0": -0.30, "mass.z_w": 0.118}[k], rel=1e-6), k


@pytest.mark.slow
def test_series_and_steady_fits_of_one_vehicle_agree(r1):
    """A noisy dive series and noisy steady observations of the same vehicle: each
    estimate from one within three combined standard errors of the other's."""
    from petrel_ctrl.identify import fit_series
    truth = _dive_truth(r1)
    paper = load_observations("paper")
    rows = predict(truth, paper, SERIES_KEYS, np.array([8.3, -0.30, 0.118]))
    rng = np.random.default_rng(4)
    cases, k = [], 0
    for c in paper.cases:
        obs = []
        for q, _, sig in c.observed:
            obs.append((q, abs(rows[k]["model"] + sig * rng.standard_normal()), sig))
            k += 1
        cases.append(SteadyCase(c.name, c.controls, tuple(obs)))
    steady = fit_steady(r1, Observations("s", "", tuple(cases)), SERIES_KEYS)
    series = fit_series(r1, [_dive(r1, 3)], SERIES_KEYS)
    for e1, s1, e2, s2 in zip(steady.estimate, steady.std_error, series.estimate, series.std_error):
        assert abs(e1 - e2) < 3 * math.hypot(s1, s2)


def test_bad_series_files_get_clear_errors(tmp_path):
    (tmp_path / "d.csv").write_text("t,m0,lp,z\n0,0.5,0.05,10\n1,0.5,0.05,10.3\n2,0.5,0.05,10.6\n")
    head = "[[series]]\nname = 'd'\nfile = 'd.csv'\n"
    cases = [("sigma = { theta_deg = 0.2 }\n", "column 'theta_deg' missing"),
             ("sigma = { depth = 0.2 }\n", "unknown channels ['depth']"),
             ("sigma = { z = -1.0 }\n", "sigma of z = -1.0"),
             ("", "expected name (text), file (a CSV path) and sigma")]
    for tail, words in cases:
        (tmp_path / "o.toml").write_text(head + tail)
        with pytest.raises(ObservationError) as e:
            load_observations(tmp_path / "o.toml")
        assert words in str(e.value), (tail, str(e.value))
    (tmp_path / "o.toml").write_text(head.replace("d.csv", "missing.csv") + "sigma = { z = 0.05 }\n")
    with pytest.raises(ObservationError, match="cannot be read"):
        load_observations(tmp_path / "o.toml")


def test_cli_bounds_and_priors():
    """A prior pulls the estimate towards its mean (MAP), a bound holds it; a malformed or
    foreign key is a usage error naming the option."""
    base = ["identify", "paper", "--free", "viscous.N_dv"]
    free = CliRunner().invoke(main, base + ["--json"])
    held = CliRunner().invoke(main, base + ["--bound", "viscous.N_dv=0.15:0.3", "--json"])
    pulled = CliRunner().invoke(main, base + ["--prior", "viscous.N_dv=0.21:0.002", "--json"])
    import json
    est = {k: json.loads(r.stdout)["steady"]["parameters"][0]["estimate"]
           for k, r in (("free", free), ("held", held), ("pulled", pulled))}
    assert est["free"] < 0.15 and est["held"] == pytest.approx(0.15, abs=1e-6)
    assert est["free"] < est["pulled"] < 0.21
    bad = CliRunner().invoke(main, base + ["--prior", "viscous.N_dv=abc"])
    assert bad.exit_code == 2 and "--prior" in bad.output and "KEY=NUMBER:NUMBER" in bad.output


@pytest.mark.parametrize("chi2, rejected", [(10.0, True), (4.0, False)])
def test_goodness_of_fit_against_the_closed_form_of_two_degrees_of_freedom(chi2, rejected):
    """With 2 degrees of freedom P(chi2 >= x) = exp(-x / 2): 10 gives 0.0067 (rejected at
    0.01, errors inflated by sqrt(10 / 2)), 4 gives 0.135 (kept, errors as stated)."""
    from petrel_ctrl.identify import REJECT_BELOW, FitResult
    se = np.array([0.1, 2.0])
    f = FitResult(("a", "b"), np.zeros(2), np.ones(2), se, np.eye(2), np.ones(2), (), [], chi2, 0.0, 0.0, 4, True, "ok")
    assert f.dof == 2 and f.p_value == pytest.approx(math.exp(-chi2 / 2), rel=1e-12)
    assert f.rejected is rejected and REJECT_BELOW == 0.01
    assert np.allclose(f.std_error_inflated, se * (math.sqrt(chi2 / 2) if rejected else 1.0))
    g = f.summary()["goodness_of_fit"]
    assert g["dof"] == 2 and g["rejected"] is rejected
    none = dataclasses.replace(f, n_observations=2)  # as many parameters as observations
    assert none.dof == 0 and math.isnan(none.p_value) and not none.rejected
    assert np.array_equal(none.std_error_inflated, se)
