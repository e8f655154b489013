"""A reference table's time that is not a time (negative, or not a number) is refused naming
the file, the reference and the value, for each of the three references."""

from __future__ import annotations

import pytest

from petrel_ctrl.errors import ScenarioError
from petrel_ctrl.scenario import bundled_scenario_text, loads_scenario

CRUISE = bundled_scenario_text("cruise_depth_step")
LINES = {"depth": ("depth = [[0.0, 10.0], [20.0, 30.0]]", "10.0"), "heading_deg": ("heading_deg = [[0.0, 0.0]]", "0.0"),
         "speed": ("speed = [[0.0, 1.5]]", "1.5")}


@pytest.mark.parametrize("key", sorted(LINES))
@pytest.mark.parametrize("time, why", [("-20.0", "-20.0: expected a value >= 0"),
                                       ('"later"', "'later': expected a number")])
def test_a_bad_time_names_the_file_the_reference_and_the_value(key, time, why):
    line, value = LINES[key]
    text = CRUISE.replace(line, f"{key} = [[0.0, {value}], [{time}, {value}]]")
    with pytest.raises(ScenarioError) as err:
        loads_scenario(text, origin="plan.toml")
    assert str(err.value) == f"plan.toml: reference.{key} time = {why}"
