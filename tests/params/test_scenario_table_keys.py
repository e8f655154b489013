"""An unknown key in an optional scenario table is named with its table."""

from __future__ import annotations

import re

import pytest

from petrel_ctrl.errors import ScenarioError
from petrel_ctrl.scenario import bundled_scenario_text, loads_scenario


def test_an_unknown_current_key_names_the_current_table():
    text = bundled_scenario_text("cruise_depth_step") + "\n[current]\nspeed_top = 0.2\n"
    with pytest.raises(ScenarioError, match=re.escape("s.toml: [current] unknown key(s) ['speed_top']")):
        loads_scenario(text, origin="s.toml")


def test_an_unknown_noise_key_names_the_noise_table():
    text = bundled_scenario_text("cruise_depth_step").replace("[noise]", "[noise]\nyaw_deg = 0.1", 1)
    with pytest.raises(ScenarioError, match=re.escape("s.toml: [noise] unknown key(s) ['yaw_deg']")):
        loads_scenario(text, origin="s.toml")
