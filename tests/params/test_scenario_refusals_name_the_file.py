"""Every kind of refusal of a scenario file, in each of its tables, starts with the file it is
in and names the key at fault."""

from __future__ import annotations

import pytest

from petrel_ctrl.errors import ScenarioError
from petrel_ctrl.scenario import bundled_scenario_text, loads_scenario

CRUISE = bundled_scenario_text("cruise_depth_step")
GLIDE = bundled_scenario_text("glide_sawtooth")


def _edit(text, old, new):
    assert old in text, old
    return text.replace(old, new, 1)


CASES = [
    # (text, the key named right after the file)
    (_edit(CRUISE, "duration = 300.0", "duration = -1.0"), "duration = -1.0"),
    (_edit(CRUISE, "seed = 1 ", "seed = 1.5 "), "seed = 1.5"),
    (_edit(CRUISE, "depth = 10.0         # m", "depth = -3.0"), "initial.depth = -3.0"),
    (_edit(CRUISE, "heading_deg = 0.0\n", "heading_deg = 1000.0\n"), "initial.heading_deg = 1000.0"),
    (_edit(CRUISE, "speed = 1.5          # m/s", "speed = 9.0"), "initial.speed = 9.0"),
    (_edit(CRUISE, "depth = 0.02", "depth = -0.02"), "noise.depth = -0.02"),
    (_edit(CRUISE, "heading_tol_deg = 2.0", "heading_tol_deg = 0.0"), "spec.heading_tol_deg = 0.0"),
    (CRUISE + "\n[current]\nspeed_surface = 3.0\n", "current.speed_surface = 3.0"),
    (CRUISE + "\n[mpc]\ndepth_min = -4.0\n", "mpc.depth_min = -4.0"),
    (_edit(CRUISE, 'mode = "cruise"', 'mode = "hover"'), "mode = 'hover'"),
    (_edit(CRUISE, 'name = "cruise_depth_step"', "name = 3"), "name is missing"),
    (_edit(CRUISE, "[noise]", "[glide]\npath_angle_deg = 30.0\n[noise]"), "[glide] is for mode = 'glide' only"),
    (_edit(CRUISE, "depth = [[0.0, 10.0], [20.0, 30.0]]", ""), "a cruise scenario needs reference.depth"),
    (_edit(CRUISE, "[reference]", "[reference]\npitch = [[0.0, 1.0]]"), "[reference] unknown key(s) ['pitch']"),
    (_edit(CRUISE, "[noise]", "[spare]"), "[top level] unknown key(s) ['spare']"),
    (_edit(CRUISE.split("[noise]")[0], "seed = 1 ", "noise = 3\nseed = 1 ") + "[spec]" + CRUISE.split("[spec]")[1],
     "[noise] = 3: expected a table"),
    (_edit(GLIDE, "[glide]", "[glide_]"), "[top level] unknown key(s) ['glide_']"),
    (GLIDE.split("[glide]")[0] + "[noise]" + GLIDE.split("[noise]")[1], "a glide scenario needs a [glide] table"),
]


@pytest.mark.parametrize("text, head", CASES, ids=[c[1] for c in CASES])
def test_a_refusal_starts_with_the_file_and_the_key(text, head):
    with pytest.raises(ScenarioError) as err:
        loads_scenario(text, origin="plan.toml")
    assert str(err.value).startswith(f"plan.toml: {head}"), str(err.value)
