"""Scenario files: known answers of what a scenario computes, defaults, and every refusal
of loads_scenario named (the parse errors a first test file, test_closed_loop.py, does not
cover)."""

from __future__ import annotations

import dataclasses
import math
import re

import pytest

from petrel_ctrl.scenario import (
    Current,
    Glide,
    MPCOptions,
    Scenario,
    ScenarioError,
    bundled_scenario_text,
    load_scenario,
    loads_scenario,
)

CRUISE = bundled_scenario_text("cruise_depth_step")
GLIDE = bundled_scenario_text("glide_sawtooth")


def test_references_are_piecewise_constant_from_each_time_on():
    table = ((0.0, 10.0), (20.0, 30.0), (50.0, 5.0))
    for t, expected in ((0.0, 10.0), (19.999, 10.0), (20.0, 30.0), (49.9, 30.0), (50.0, 5.0), (1e6, 5.0)):
        assert Scenario.reference_at(table, t) == expected


@pytest.mark.parametrize("direction, north, east", [(0.0, 1.0, 0.0), (90.0, 0.0, 1.0), (180.0, -1.0, 0.0),
                                                    (-90.0, 0.0, -1.0), (30.0, math.sqrt(3) / 2, 0.5)])
def test_current_directions_are_where_the_water_flows_clockwise_from_north(direction, north, east):
    c = Current(speed_surface=0.4, direction_surface_deg=direction, speed_deep=0.2,
                direction_deep_deg=direction + 90.0, depth_deep=60.0, down=-0.01)
    p = c.parameters()
    assert p[0] == pytest.approx(0.4 * north, abs=1e-15) and p[1] == pytest.approx(0.4 * east, abs=1e-15)
    # the deep current a quarter turn clockwise from the surface one: (n, e) -> (-e, n)
    assert p[2] == pytest.approx(-0.2 * east, abs=1e-15) and p[3] == pytest.approx(0.2 * north, abs=1e-15)
    assert p[4:] == (60.0, -0.01)


def test_a_current_is_there_when_any_part_of_it_is():
    assert not Current().any
    assert Current(speed_surface=0.1).any and Current(speed_deep=0.1).any
    assert Current(down=0.01).any and Current(down=-0.01).any


def test_defaults_of_a_minimal_cruise_file():
    text = "\n".join(line for line in CRUISE.splitlines()
                     if not line.startswith(("heading_deg = [[", "speed = [[")))
    text = text.replace("duration = 300.0", "duration = 300").replace("[noise]", "[noise_unused]")
    text = text.split("[noise_unused]")[0]
    sc = loads_scenario(text)
    assert sc.heading_ref_deg == ((0.0, 0.0),) and sc.speed_ref == ((0.0, 1.5),)
    assert sc.duration == 300.0 and type(sc.duration) is float
    assert sc.noise == type(sc.noise)() and sc.spec == type(sc.spec)() and sc.mpc == MPCOptions()
    assert sc.glide is None and sc.current == Current()


def test_a_glide_file_has_no_speed_and_its_depth_reference_is_the_start():
    sc = load_scenario("glide_sawtooth")
    assert sc.initial_speed is None and sc.speed_ref == ((0.0, 0.0),)
    assert sc.depth_ref == ((0.0, sc.initial_depth),)
    assert sc.glide == Glide(path_angle_deg=30.0, m0=0.5, depth_top=10.0, depth_bottom=100.0, heading_deg=45.0,
                             yos=2)


@pytest.mark.parametrize("text, match", [
    (CRUISE.replace("depth = [[0.0, 10.0], [20.0, 30.0]]", "depth = 10.0"),
     r"reference\.depth = 10\.0: expected \[\[time_s, value\], \.\.\.\]"),
    (CRUISE.replace("depth = [[0.0, 10.0], [20.0, 30.0]]", "depth = []"), r"reference\.depth = \[\]"),
    (CRUISE.replace("depth = [[0.0, 10.0], [20.0, 30.0]]", "depth = [[0.0, 10.0, 3.0]]"), r"reference\.depth"),
    (CRUISE.replace("depth = [[0.0, 10.0], [20.0, 30.0]]", "depth = [[0.0, 10.0], [20.0, 30.0], [10.0, 5.0]]"),
     r"reference\.depth: times must start at 0 and increase"),
    (CRUISE.replace("depth = [[0.0, 10.0], [20.0, 30.0]]", "depth = [[0.0, 10.0], [-1.0, 30.0]]"),
     r"reference\.depth time = -1\.0"),
    (CRUISE.replace("depth = [[0.0, 10.0], [20.0, 30.0]]", "depth = [[0.0, 10.0], [20.0, 600.0]]"),
     r"reference\.depth = 600\.0: expected a value in \[0, 500\]"),
    (CRUISE.replace("speed = [[0.0, 1.5]]", "speed = [[0.0, 2.4]]"), r"reference\.speed = 2\.4"),
    (CRUISE.replace("heading_deg = [[0.0, 0.0]]", "heading_deg = [[0.0, 721.0]]"), r"reference\.heading_deg = 721\.0"),
    (CRUISE.replace("heading_deg = [[0.0, 0.0]]", "yaw = [[0.0, 0.0]]"),
     r"\[reference\] unknown key\(s\) \['yaw'\]"),
    (CRUISE.replace("depth = [[0.0, 10.0], [20.0, 30.0]]\n", ""), "a cruise scenario needs reference.depth"),
    (re.sub(r"\[reference\].*?\n\n", "", CRUISE, flags=re.S).replace("[initial]", "reference = 3\n[initial]"),
     r"\[reference\] = 3: expected a table"),
    (CRUISE.replace('name = "cruise_depth_step"\n', ""), "name is missing or not a string"),
    (CRUISE.replace('description = "', 'description = 3\n#'), "description is missing or not a string"),
    (CRUISE.replace("speed = 1.5          # m/s\n", ""), r"initial.*missing key\(s\) \['speed'\]"),
    (CRUISE.replace("heading_deg = 0.0\n", "", 1), r"initial.*missing key\(s\) \['heading_deg'\]"),
    (CRUISE + "\n[mpc]\nschedule_speeds = [1.0]\n", r"mpc\.schedule_speeds = \(1\.0,\): expected a list of >= 2"),
    (CRUISE + "\n[mpc]\nschedule_speeds = [1.0, 1.0]\n", r"expected increasing speeds"),
    (CRUISE + "\n[mpc]\nschedule_speeds = [1.0, 2.5]\n", r"mpc\.schedule_speeds = 2\.5 m/s"),
    (CRUISE + "\n[mpc]\nschedule = \"yes\"\n", r"mpc\.schedule = 'yes': expected true or false"),
    (CRUISE + "\n[mpc]\ndepth_min = 20.0\ndepth_max = 20.0\n", r"mpc\.depth_min = 20\.0 must be < depth_max"),
    (CRUISE + "\n[mpc]\nheading_leash_deg = 181.0\n", r"mpc\.heading_leash_deg = 181\.0 deg"),
    (GLIDE.replace("depth_bottom = 100.0", "depth_bottom = 10.0"), "glide.depth_top = 10.0 must be < depth_bottom"),
    (re.sub(r"\[glide\].*?\n\n", "", GLIDE, flags=re.S), r"a glide scenario needs a \[glide\] table"),
    (GLIDE.replace("yos = 2 ", "yos = 21 "), r"glide\.yos = 21"),
    (GLIDE.replace("[initial]            # trimmed straight dive\n", "[initial]\nspeed = 1.0\n"), None),
], ids=lambda x: (x or "accepted")[:40] if not (x or "").startswith("#") else "")
def test_refusals_name_the_key(text, match):
    if match is None:  # a glide may state an initial speed: it is ignored by the trim, not an error
        assert loads_scenario(text, origin="f.toml").mode == "glide"
        return
    with pytest.raises(ScenarioError, match=match):
        loads_scenario(text, origin="f.toml")


def test_each_refusal_starts_with_the_file_it_is_in():
    for text in (CRUISE.replace("dt = 0.1", "dt = 9.0"), CRUISE + "\n[spec]\nsettle_band = 0.9\n",
                 CRUISE.replace("depth = [[0.0, 10.0], [20.0, 30.0]]", "depth = [[3.0, 10.0]]")):
        with pytest.raises(ScenarioError, match=r"^f\.toml: "):
            loads_scenario(text, origin="f.toml")


def test_a_cruise_needs_its_initial_speed_when_built_directly():
    sc = load_scenario("cruise_depth_step")
    with pytest.raises(ScenarioError, match="a cruise scenario needs its initial speed"):
        dataclasses.replace(sc, initial_speed=None)
    g = load_scenario("glide_sawtooth")
    assert dataclasses.replace(g, initial_speed=None).initial_speed is None
