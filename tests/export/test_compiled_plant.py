"""The compiled plant (issue 37, item 5): the parametric model equals the model it stands
for, the compiled closed loop flies the interpreted one's runs to round-off, one library
serves every plant of a campaign's box, and a campaign flies the generated controller on
the compiled plant with the Python path's records.  Needs a C compiler (``.ci/run``
installs one where missing)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

from petrel_ctrl import closed_loop, codegen, flight, kinds, model
from petrel_ctrl.campaign.spec import perturbed_plant
from petrel_ctrl.cli import main
from petrel_ctrl.errors import CampaignError, ExportError, InputError
from petrel_ctrl.scenario import load_scenario
from petrel_ctrl.trim import trim_cruise, trim_glide


@pytest.fixture(scope="module", autouse=True)
def _compiler():
    if codegen.c_compiler() is None:
        pytest.fail("the compiled-plant tests need a C compiler ($CC, cc, gcc or clang) on the PATH")


def _perturbed(v, seed):
    """A plant off the readings in every kind of parametric number the campaigns sample."""
    rng = np.random.default_rng(seed)
    keys = ("viscous.Z_alpha", "viscous.M_q", "viscous.N_dv", "mass.z_w", "mass.l_b", "propeller.C_T")
    return perturbed_plant(v, tuple((k, getattr(getattr(v, k.split(".")[0]), k.split(".")[1]) * rng.uniform(0.8, 1.2))
                                    for k in keys) + (("viscous.Y_p", 0.05),))


@pytest.mark.parametrize("name", ["petrel", "petrel_turn_calibrated"])
def test_the_parametric_model_is_the_model_at_trims_and_far_from_them(name, r1, reading_b):
    base = r1 if name == "petrel" else reading_b
    for v in (base, _perturbed(base, 7)):
        f, names = model.parametric_dynamics(base)  # built on the base, evaluated at v's numbers
        g = model.dynamics_in_current(v, True)
        rng = np.random.default_rng(11)
        tc, tg = trim_cruise(v, 1.5), trim_glide(v, -0.5, m0=0.5)
        points = [np.r_[tc.x, tc.u], np.r_[tg.x, tg.u]] + [np.r_[1.2, rng.normal(0, 0.3, 17)] for _ in range(30)]
        for x in points:
            u, c = rng.normal(0, 0.1, 6), np.r_[0.1, -0.2, 0.0, 0.1, 50.0, 0.01]
            a = np.array(f(x, u, c, model.parametric_values(v, names))).ravel()
            b = np.array(g(x, u, c)).ravel()
            assert np.all(np.isfinite(a))
            np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-13)


def test_the_key_builds_in_what_the_parametric_model_does_not_take():
    from petrel_ctrl import params

    r1, b = params.bundled("petrel"), params.bundled("petrel_turn_calibrated")
    assert model.parametric_key(r1) == model.parametric_key(_perturbed(r1, 1))
    assert model.parametric_key(r1) != model.parametric_key(b)  # another reading of the equations


@pytest.mark.parametrize("name, plant_kind", [("cruise_depth_heading", "r1"), ("glide_sawtooth_current", "b")])
def test_the_compiled_closed_loop_flies_the_interpreted_run(name, plant_kind, r1, reading_b):
    plant = r1 if plant_kind == "r1" else _perturbed(reading_b, 3)
    sc = load_scenario(name)
    runs = {code: closed_loop.run(plant, sc, kinds.get("pid").build(r1, sc), duration=600.0, plant_code=code)
            for code in ("interpreted", "compiled")}
    a, b = runs["interpreted"], runs["compiled"]
    for k in ("u", "w", "q", "theta", "psi", "z", "x", "y"):
        np.testing.assert_allclose(b[k], a[k], rtol=0, atol=1e-9, err_msg=k)
    for k, v in a.metrics.items():
        if isinstance(v, float) and k != "wall_time_s":
            assert b.metrics[k] == pytest.approx(v, rel=1e-9, abs=1e-9), k


def test_one_library_serves_every_plant_of_a_box(r1, monkeypatch):
    built = []
    real = flight.compile_function
    monkeypatch.setattr(flight, "compile_function", lambda F: built.append(F.name()) or real(F))
    monkeypatch.setattr(flight, "_COMPILED", {})
    for seed in range(3):
        flight.Flight(_perturbed(r1, 100 + seed), 0.1, code="compiled")
    assert built == ["petrel_flight_step"]


def test_plant_code_is_checked_and_auto_falls_back_without_a_compiler(monkeypatch):
    with pytest.raises(InputError, match="plant code = 'fast'.*expected one of"):
        flight.plant_code("fast")
    monkeypatch.setenv(flight.PLANT_CODE_ENV, "compiled")
    assert flight.plant_code() == "compiled"
    monkeypatch.setattr(flight, "c_compiler", lambda: None)
    assert flight.plant_code("auto") == "interpreted"
    monkeypatch.setattr(codegen, "c_compiler", lambda: None)
    with pytest.raises(ExportError, match="needs a C compiler"):
        codegen.compile_function(flight.parametric_flight_step(*_cheap_plant())[0])


def _cheap_plant():
    from petrel_ctrl import params

    return params.bundled(), 0.1


_CAMPAIGN = """name = "tiny"
description = "two plants, two samples"
samples = 2
seed = 41
controllers = ["pid"]
duration = 60.0
[[scenario]]
name = "cruise_depth_heading"
[plant]
alternatives = ["petrel", "petrel_turn_calibrated"]
[plant.uncertain]
"viscous.M_alpha" = { dist = "uniform_factor", lo = 0.7, hi = 1.3 }
"mass.z_w" = { dist = "uniform_factor", lo = 0.7, hi = 1.3 }
"""


def _records(folder):
    import pyarrow.parquet as pq

    return sorted(pq.read_table(folder / "runs").to_pylist(), key=lambda r: r["case_id"])


def test_a_campaign_flies_the_generated_controller_on_the_compiled_plant(tmp_path, monkeypatch):
    monkeypatch.delenv(flight.PLANT_CODE_ENV, raising=False)
    (tmp_path / "tiny.toml").write_text(_CAMPAIGN)
    exp = tmp_path / "exp"
    assert CliRunner().invoke(main, ["export", "pid", "--out", str(exp)]).exit_code == 0
    base = ["campaign", "run", str(tmp_path / "tiny.toml"), "--serial", "--no-progress"]
    res = CliRunner().invoke(main, [*base, "--out", str(tmp_path / "py")])
    assert res.exit_code == 0, res.output
    res = CliRunner().invoke(main, [*base, "--out", str(tmp_path / "c"), "--sil", f"pid={exp}", "--compiled-plant"])
    assert res.exit_code == 0, res.output
    monkeypatch.delenv(flight.PLANT_CODE_ENV, raising=False)  # the command set it for its workers
    py, c = _records(tmp_path / "py"), _records(tmp_path / "c")
    assert [r["case_id"] for r in py] == [r["case_id"] for r in c] and len(py) == 2
    for a, b in zip(py, c):
        assert a["status"] == b["status"] == "ok" and a["meets_spec"] == b["meets_spec"]
        for k, v in a.items():
            if k.startswith("m.") and isinstance(v, float) and v == v:
                assert b[k] == pytest.approx(v, rel=1e-9, abs=1e-9), k
    text = json.loads((tmp_path / "c" / "campaign.json").read_text())["text"]
    assert "[sil]" in text and "sources_sha256" in text
    # an export changed since: the campaign refuses to resume on it
    design = exp / "src" / "petrel_design.c"
    design.write_text(design.read_text().replace(".mode = PETREL_CRUISE", ".mode = PETREL_CRUISE "))
    from petrel_ctrl.campaign import loads_campaign

    with pytest.raises(CampaignError, match="has changed since the campaign was started"):
        loads_campaign(text, "campaign.json")
