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
