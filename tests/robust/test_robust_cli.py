"""``tune pid --robust`` and ``review --robust``: what they refuse, naming the option, before
any work (the tuning and the review themselves are in analyses/robust_design.py and the
module tests)."""

from __future__ import annotations

import pytest
from click.testing import CliRunner

from petrel_ctrl.cli import main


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
