"""A campaign flies a gains file instead of a kind's nominal design: given in [gains] (a
file or its JSON text), checked on load against the campaign's controllers, modes and pitch
bound, used by the runs and the screen, and kept with the results by ``campaign run --gains``."""

from __future__ import annotations

import dataclasses
import json

import pytest
from click.testing import CliRunner

from petrel_ctrl import autopilots
from petrel_ctrl import campaign as cp
from petrel_ctrl.cli import main
from petrel_ctrl.control.autopilot import gains_dict, save_gains
from petrel_ctrl.errors import CampaignError
from petrel_ctrl.scenario import load_scenario

TEXT = """
name = "tiny"
description = "a test campaign"
samples = 1
seed = 3
controllers = ["pid", "mpc"]
duration = 10.0
[[scenario]]
name = "cruise_depth_step"
"""


@pytest.fixture(scope="module")
def softer(r1):
    """The nominal cruise gains with a softer heading loop (half its kp)."""
    g = autopilots.pid_autopilot(r1, load_scenario("cruise_depth_step")).gains
    h = g.gains["heading"]
    return dataclasses.replace(g, gains={**g.gains, "heading": dataclasses.replace(h, kp=h.kp / 2)})


def test_gains_given_as_json_text_are_the_pid_runs_and_screen(r1, softer):
    text = TEXT + f"[gains]\npid = '''{json.dumps(gains_dict(softer))}'''\n"
    c = cp.loads_campaign(text, origin="tiny.toml")
    assert c.build_options("pid")["gains"] == softer and c.build_options("mpc") == {}
    case = next(k for k in cp.campaign_cases(c) if k.controller == "pid")
    rec = cp.run_case(c, case)
    nominal = cp.run_case(cp.loads_campaign(TEXT, origin="tiny.toml"), case)
    assert rec["status"] == "ok" and rec["m.heading_rmse_deg"] != nominal["m.heading_rmse_deg"]
    from petrel_ctrl.campaign.screen import screen_case

    assert screen_case(c, case)["screen.disk_margin"] != screen_case(cp.loads_campaign(TEXT, "tiny.toml"),
                                                                     case)["screen.disk_margin"]


@pytest.mark.parametrize(("table", "match"), [
    ("lqi = 'x.json'", r"gains.lqi: not one of the campaign's controllers \['pid', 'mpc'\]"),
    ("pid = 3", r"gains.pid = 3: expected a gains file's name or its JSON text"),
    ("pid = 'missing.json'", r"gains.pid: gains file .*missing.json' cannot be read"),
    ("pid = '{\"mode\": 1}'", r"gains.pid: gains.pid: mode = 1: expected 'cruise' or 'glide'"),
])
def test_bad_gains_are_named(table, match, tmp_path):
    with pytest.raises(CampaignError, match=match):
        cp.loads_campaign(TEXT + "[gains]\n" + table + "\n", origin=str(tmp_path / "tiny.toml"), base=tmp_path)


def test_gains_of_another_mode_or_pitch_bound_are_refused(r1, softer):
    glide = autopilots.pid_autopilot(r1, load_scenario("glide_sawtooth")).gains
    with pytest.raises(CampaignError, match=r"gains.pid are glide gains; scenario 'cruise_depth_step' is cruise"):
        cp.loads_campaign(TEXT + f"[gains]\npid = '''{json.dumps(gains_dict(glide))}'''\n", origin="tiny.toml")
    tilted = dataclasses.replace(softer, settings=dataclasses.replace(softer.settings, theta_max_deg=30.0))
    with pytest.raises(CampaignError, match=r"theta_max_deg = 30 deg; scenario 'cruise_depth_step' flies every "
                                            r"controller under 20 deg"):
        cp.loads_campaign(TEXT + f"[gains]\npid = '''{json.dumps(gains_dict(tilted))}'''\n", origin="tiny.toml")


def test_campaign_run_gains_keeps_them_with_the_results(tmp_path, softer):
    (tmp_path / "tiny.toml").write_text(TEXT.replace('["pid", "mpc"]', '["pid"]'), encoding="utf-8")
    save_gains(softer, str(tmp_path / "soft.json"))
    out = tmp_path / "res"
    r = CliRunner().invoke(main, ["campaign", "run", str(tmp_path / "tiny.toml"), "--gains",
                                  f"pid={tmp_path / 'soft.json'}", "--serial", "--out", str(out), "--no-progress"])
    assert r.exit_code == 0, r.output
    again = cp.campaign_of_results(out)
    assert again.build_options("pid")["gains"] == softer  # the results hold what was flown
    (tmp_path / "soft.json").unlink()  # and need the file no more
    assert cp.campaign_of_results(out).build_options("pid")["gains"] == softer
    bad = CliRunner().invoke(main, ["campaign", "run", str(tmp_path / "tiny.toml"), "--gains", "pid", "--serial"])
    assert bad.exit_code == 2 and "expected CONTROLLER=FILE" in bad.output
