"""Scenario files: known answers of what a scenario computes, defaults, and every refusal
of loads_scenario named (the parse errors a first test file, test_closed_loop.py, does not
cover)."""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest

from petrel_ctrl import trim
from petrel_ctrl.errors import ScenarioError
from petrel_ctrl.scenario import (
    Current,
    Glide,
    MPCOptions,
    Scenario,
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


# --- test_reference_table_errors_name_the_file ------------------------------------
# A bad reference table in a scenario file is refused naming the file first, for each of
# the three references (depth, heading, speed), whichever way the table is wrong.

CRUISE_REFERENCE_TABLE_ERRORS_NAME_THE_FILE = bundled_scenario_text("cruise_depth_step")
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
    assert LINES[key] in CRUISE_REFERENCE_TABLE_ERRORS_NAME_THE_FILE
    text = CRUISE_REFERENCE_TABLE_ERRORS_NAME_THE_FILE.replace(LINES[key], f"{key} = {bad}")
    with pytest.raises(ScenarioError) as err:
        loads_scenario(text, origin="mission.toml")
    msg = str(err.value)
    assert msg.startswith(f"mission.toml: reference.{key}"), msg
    assert msg.endswith(why), msg


@pytest.mark.parametrize("key, value", [("depth", -5.0), ("heading_deg", 900.0), ("speed", 9.0)])
def test_a_reference_value_out_of_range_names_the_file(key, value):
    text = CRUISE_REFERENCE_TABLE_ERRORS_NAME_THE_FILE.replace(LINES[key], f"{key} = [[0.0, {value}]]")
    with pytest.raises(ScenarioError) as err:
        loads_scenario(text, origin="mission.toml")
    assert str(err.value).startswith(f"mission.toml: reference.{key} = {value}"), str(err.value)


# --- test_reference_times_name_the_file -------------------------------------------
# A reference table's time that is not a time (negative, or not a number) is refused naming
# the file, the reference and the value, for each of the three references.

CRUISE_REFERENCE_TIMES_NAME_THE_FILE = bundled_scenario_text("cruise_depth_step")
LINES_REFERENCE_TIMES_NAME_THE_FILE = {"depth": ("depth = [[0.0, 10.0], [20.0, 30.0]]", "10.0"), "heading_deg": ("heading_deg = [[0.0, 0.0]]", "0.0"),
         "speed": ("speed = [[0.0, 1.5]]", "1.5")}


@pytest.mark.parametrize("key", sorted(LINES_REFERENCE_TIMES_NAME_THE_FILE))
@pytest.mark.parametrize("time, why", [("-20.0", "-20.0: expected a value >= 0"),
                                       ('"later"', "'later': expected a number")])
def test_a_bad_time_names_the_file_the_reference_and_the_value(key, time, why):
    line, value = LINES_REFERENCE_TIMES_NAME_THE_FILE[key]
    text = CRUISE_REFERENCE_TIMES_NAME_THE_FILE.replace(line, f"{key} = [[0.0, {value}], [{time}, {value}]]")
    with pytest.raises(ScenarioError) as err:
        loads_scenario(text, origin="plan.toml")
    assert str(err.value) == f"plan.toml: reference.{key} time = {why}"


# --- test_scenario_origin_and_newton_count ----------------------------------------
# Edges a mutation sample found untested: a scenario read from a string names
# "<string>" in its errors; a trim reports the Newton iterations CasADi's
# rootfinder took (a warm start from the answer needs fewer than a cold one, and a cold one
# needs some).

def test_a_scenario_string_names_its_origin_as_string():
    with pytest.raises(ScenarioError) as err:
        loads_scenario("x = 1")
    assert str(err.value) == "<string>: name is missing or not a string"


def test_a_trim_counts_its_newton_iterations(r1):
    cold = trim.trim_glide(r1, -0.5, speed=0.4)
    warm = trim.trim_glide(r1, -0.5, speed=0.4, guess=cold)
    assert cold.iterations >= 2 and warm.iterations < cold.iterations
    np.testing.assert_allclose(warm.x, cold.x, atol=1e-9)


# --- test_scenario_refusals_name_the_file -----------------------------------------
# Every kind of refusal of a scenario file, in each of its tables, starts with the file it is
# in and names the key at fault.

CRUISE_SCENARIO_REFUSALS_NAME_THE_FILE = bundled_scenario_text("cruise_depth_step")
GLIDE_SCENARIO_REFUSALS_NAME_THE_FILE = bundled_scenario_text("glide_sawtooth")


def _edit(text, old, new):
    assert old in text, old
    return text.replace(old, new, 1)


CASES = [
    # (text, the key named right after the file)
    (_edit(CRUISE_SCENARIO_REFUSALS_NAME_THE_FILE, "duration = 300.0", "duration = -1.0"), "duration = -1.0"),
    (_edit(CRUISE_SCENARIO_REFUSALS_NAME_THE_FILE, "seed = 1 ", "seed = 1.5 "), "seed = 1.5"),
    (_edit(CRUISE_SCENARIO_REFUSALS_NAME_THE_FILE, "depth = 10.0         # m", "depth = -3.0"), "initial.depth = -3.0"),
    (_edit(CRUISE_SCENARIO_REFUSALS_NAME_THE_FILE, "heading_deg = 0.0\n", "heading_deg = 1000.0\n"), "initial.heading_deg = 1000.0"),
    (_edit(CRUISE_SCENARIO_REFUSALS_NAME_THE_FILE, "speed = 1.5          # m/s", "speed = 9.0"), "initial.speed = 9.0"),
    (_edit(CRUISE_SCENARIO_REFUSALS_NAME_THE_FILE, "depth = 0.02", "depth = -0.02"), "noise.depth = -0.02"),
    (_edit(CRUISE_SCENARIO_REFUSALS_NAME_THE_FILE, "heading_tol_deg = 2.0", "heading_tol_deg = 0.0"), "spec.heading_tol_deg = 0.0"),
    (CRUISE_SCENARIO_REFUSALS_NAME_THE_FILE + "\n[current]\nspeed_surface = 3.0\n", "current.speed_surface = 3.0"),
    (CRUISE_SCENARIO_REFUSALS_NAME_THE_FILE + "\n[mpc]\ndepth_min = -4.0\n", "mpc.depth_min = -4.0"),
    (_edit(CRUISE_SCENARIO_REFUSALS_NAME_THE_FILE, 'mode = "cruise"', 'mode = "hover"'), "mode = 'hover'"),
    (_edit(CRUISE_SCENARIO_REFUSALS_NAME_THE_FILE, 'name = "cruise_depth_step"', "name = 3"), "name is missing"),
    (_edit(CRUISE_SCENARIO_REFUSALS_NAME_THE_FILE, "[noise]", "[glide]\npath_angle_deg = 30.0\n[noise]"), "[glide] is for mode = 'glide' only"),
    (_edit(CRUISE_SCENARIO_REFUSALS_NAME_THE_FILE, "depth = [[0.0, 10.0], [20.0, 30.0]]", ""), "a cruise scenario needs reference.depth"),
    (_edit(CRUISE_SCENARIO_REFUSALS_NAME_THE_FILE, "[reference]", "[reference]\npitch = [[0.0, 1.0]]"), "[reference] unknown key(s) ['pitch']"),
    (_edit(CRUISE_SCENARIO_REFUSALS_NAME_THE_FILE, "[noise]", "[spare]"), "[top level] unknown key(s) ['spare']"),
    (_edit(CRUISE_SCENARIO_REFUSALS_NAME_THE_FILE.split("[noise]")[0], "seed = 1 ", "noise = 3\nseed = 1 ") + "[spec]" + CRUISE_SCENARIO_REFUSALS_NAME_THE_FILE.split("[spec]")[1],
     "[noise] = 3: expected a table"),
    (_edit(GLIDE_SCENARIO_REFUSALS_NAME_THE_FILE, "[glide]", "[glide_]"), "[top level] unknown key(s) ['glide_']"),
    (GLIDE_SCENARIO_REFUSALS_NAME_THE_FILE.split("[glide]")[0] + "[noise]" + GLIDE_SCENARIO_REFUSALS_NAME_THE_FILE.split("[noise]")[1], "a glide scenario needs a [glide] table"),
]


@pytest.mark.parametrize("text, head", CASES, ids=[c[1] for c in CASES])
def test_a_refusal_starts_with_the_file_and_the_key(text, head):
    with pytest.raises(ScenarioError) as err:
        loads_scenario(text, origin="plan.toml")
    assert str(err.value).startswith(f"plan.toml: {head}"), str(err.value)


# --- test_scenario_table_keys -----------------------------------------------------
# An unknown key in an optional scenario table is named with its table.

def test_an_unknown_current_key_names_the_current_table():
    text = bundled_scenario_text("cruise_depth_step") + "\n[current]\nspeed_top = 0.2\n"
    with pytest.raises(ScenarioError, match=re.escape("s.toml: [current] unknown key(s) ['speed_top']")):
        loads_scenario(text, origin="s.toml")


def test_an_unknown_noise_key_names_the_noise_table():
    text = bundled_scenario_text("cruise_depth_step").replace("[noise]", "[noise]\nyaw_deg = 0.1", 1)
    with pytest.raises(ScenarioError, match=re.escape("s.toml: [noise] unknown key(s) ['yaw_deg']")):
        loads_scenario(text, origin="s.toml")


# --- test_scenario_files_and_tables -----------------------------------------------
# Scenario files by name or path (with or without a suffix), and the optional tables'
# errors naming their table.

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


# --- test_scenario_messages -------------------------------------------------------
# Scenario-file errors name the file, the table and what is wrong, for tables left out and
# options that do not fit the mode.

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
