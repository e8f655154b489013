"""The command line as a user runs it."""

from __future__ import annotations

import json

from click.testing import CliRunner

from petrel_ctrl.cli import main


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
    res = CliRunner().invoke(main, ["trim", "cruise", "--speed", "2.6"])
    assert res.exit_code == 2 and "no equilibrium found" in res.stderr and "n=max" in res.stderr
    assert "Traceback" not in res.stderr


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
        names = [str(s).strip() for s in d["state_names"]]
        assert names == ["u", "v", "w", "p", "q", "r", "phi", "theta"]
    res = CliRunner().invoke(main, ["linearize", "cruise", "--n", "13.3", "--out", str(tmp_path / "x.txt")])
    assert res.exit_code != 0 and "expected a .npz or .mat" in res.output
