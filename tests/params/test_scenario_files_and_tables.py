"""Scenario files by name or path (with or without a suffix), and the optional tables'
errors naming their table."""

from __future__ import annotations

import re

import pytest

from petrel_ctrl.errors import ScenarioError
from petrel_ctrl.scenario import bundled_scenario_text, load_scenario, loads_scenario


def test_a_file_without_a_suffix_is_read(tmp_path):
    p = tmp_path / "my_glide"
    p.write_text(bundled_scenario_text("glide_sawtooth"), encoding="utf-8")
    sc = load_scenario(p)
    assert sc.mode == "glide" and sc == load_scenario("glide_sawtooth")


def test_a_missing_file_with_a_suffix_is_an_unreadable_file(tmp_path):
    p = tmp_path / "nope.toml"
    with pytest.raises(ScenarioError, match=re.escape(f"scenario file {str(p)!r} cannot be read")):
        load_scenario(p)


def test_a_name_neither_bundled_nor_a_file_lists_the_bundled_ones():
    with pytest.raises(ScenarioError, match=r"scenario 'glide_sawtoth': not a bundled scenario \[.*'glide_sawtooth'.*\] and no such file"):
        load_scenario("glide_sawtoth")


def test_a_bad_current_names_its_table():
    text = bundled_scenario_text("cruise_depth_step")
    assert "[current]" not in text
    with pytest.raises(ScenarioError, match=r"^s\.toml: current\.speed_surface = 2\.0 m/s"):
        loads_scenario(text + "\n[current]\nspeed_surface = 2.0\n", origin="s.toml")


def test_a_bad_noise_names_its_table():
    text = bundled_scenario_text("cruise_depth_step")
    assert "\ndepth = 0.02\n" in text
    with pytest.raises(ScenarioError, match=r"^s\.toml: noise\.depth = -1\.0 m"):
        loads_scenario(text.replace("\ndepth = 0.02\n", "\ndepth = -1.0\n"), origin="s.toml")


def test_the_description_is_kept():
    text = bundled_scenario_text("cruise_depth_step")
    desc = re.search(r'^description = "(.*)"$', text, flags=re.M).group(1)
    assert loads_scenario(text).description == desc and desc
