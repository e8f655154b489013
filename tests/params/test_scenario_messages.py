"""Scenario-file errors name the file, the table and what is wrong, for tables left out and
options that do not fit the mode."""

from __future__ import annotations

import re

import pytest

from petrel_ctrl.errors import ScenarioError
from petrel_ctrl.scenario import bundled_scenario_text, loads_scenario


def _without_table(text: str, table: str) -> str:
    """The text with one [table] and its lines removed."""
    out, skip = [], False
    for line in text.splitlines():
        if line.startswith("["):
            skip = line.split("]")[0] == f"[{table}"
        if not skip:
            out.append(line)
    return "\n".join(out) + "\n"


def test_an_unknown_top_level_key_names_the_file():
    text = bundled_scenario_text("glide_sawtooth").replace("mode = ", "colour = 'red'\nmode = ", 1)
    with pytest.raises(ScenarioError, match=r"^my\.toml: \[top level\] unknown key\(s\) \['colour'\]"):
        loads_scenario(text, origin="my.toml")


def test_a_missing_initial_table_names_its_missing_keys():
    text = _without_table(bundled_scenario_text("glide_sawtooth"), "initial")
    assert "[initial]" not in text
    with pytest.raises(ScenarioError, match=re.escape("my.toml: [initial] missing key(s) ['depth', 'heading_deg']")):
        loads_scenario(text, origin="my.toml")


def test_speed_scheduling_in_a_glide_is_refused_with_why():
    text = bundled_scenario_text("glide_sawtooth") + "\n[mpc]\nschedule = true\n"
    if text.count("[mpc]") > 1:  # the file has its own [mpc]: add the key there instead
        text = bundled_scenario_text("glide_sawtooth").replace("[mpc]", "[mpc]\nschedule = true", 1)
    with pytest.raises(ScenarioError, match=re.escape(
            "my.toml: mpc.schedule is for mode = 'cruise' only (the glide MPC switches its dive and climb models)")):
        loads_scenario(text, origin="my.toml")
