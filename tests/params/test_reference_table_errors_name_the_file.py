"""A bad reference table in a scenario file is refused naming the file first, for each of
the three references (depth, heading, speed), whichever way the table is wrong."""

from __future__ import annotations

import pytest

from petrel_ctrl.errors import ScenarioError
from petrel_ctrl.scenario import bundled_scenario_text, loads_scenario

CRUISE = bundled_scenario_text("cruise_depth_step")
LINES = {"depth": "depth = [[0.0, 10.0], [20.0, 30.0]]", "heading_deg": "heading_deg = [[0.0, 0.0]]",
         "speed": "speed = [[0.0, 1.5]]"}


@pytest.mark.parametrize("key", sorted(LINES))
@pytest.mark.parametrize("bad, why", [
    ("[[5.0, 1.0]]", "times must start at 0 and increase"),
    ("[[0.0, 1.0], [9.0, 1.2], [4.0, 1.3]]", "times must start at 0 and increase"),
    ("[]", "expected [[time_s, value], ...]"),
    ("[[0.0]]", "expected [[time_s, value], ...]"),
])
def test_a_bad_table_names_the_file_and_the_reference(key, bad, why):
    assert LINES[key] in CRUISE
    text = CRUISE.replace(LINES[key], f"{key} = {bad}")
    with pytest.raises(ScenarioError) as err:
        loads_scenario(text, origin="mission.toml")
    msg = str(err.value)
    assert msg.startswith(f"mission.toml: reference.{key}"), msg
    assert msg.endswith(why), msg


@pytest.mark.parametrize("key, value", [("depth", -5.0), ("heading_deg", 900.0), ("speed", 9.0)])
def test_a_reference_value_out_of_range_names_the_file(key, value):
    text = CRUISE.replace(LINES[key], f"{key} = [[0.0, {value}]]")
    with pytest.raises(ScenarioError) as err:
        loads_scenario(text, origin="mission.toml")
    assert str(err.value).startswith(f"mission.toml: reference.{key} = {value}"), str(err.value)
