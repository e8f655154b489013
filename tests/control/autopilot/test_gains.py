"""Gains files and the autopilots' settings: written and read back, every malformed file refused with its whole message (a missing key, loop or trim key, an unknown one, numpy scalars, the settings table and its bounds)."""

from __future__ import annotations

import copy
import dataclasses
import json
import pytest
from petrel_ctrl.control import autopilot as ap
from petrel_ctrl.errors import GainsError
from petrel_ctrl.control.autopilot.settings import load_gains
import functools
import re
import numpy as np
from petrel_ctrl.control.pid import PIDGains
import math
from petrel_ctrl.control.autopilot import AutopilotSettings
from petrel_ctrl.errors import InputError


# --- from test_gains.py: Gains files: written, read back exactly, and every mistake named (issue 10).

@pytest.fixture(scope="module")
def glide_file(tmp_path_factory, glide_design_r1):
    path = tmp_path_factory.mktemp("gains") / "glide.json"
    ap.save_gains(glide_design_r1.autopilot_gains(), str(path))
    return path


def _paths(d, prefix=()):
    for k, v in d.items():
        yield prefix + (k,)
        if isinstance(v, dict) and k != "settings":
            yield from _paths(v, prefix + (k,))


def test_round_trip_is_exact(glide_file, glide_design_r1):
    g = ap.load_gains(str(glide_file))
    again = glide_design_r1.autopilot_gains()
    assert g.gains == again.gains and g.trims == again.trims and g.h == again.h
    assert any(x.t_y > 0 for x in g.gains.values())  # the heading low-pass survives the file


def test_settings_off_their_defaults_survive_the_file(glide_design_r1, tmp_path):
    """Every setting moved off its default (the bundled designs use the defaults, so a
    loader that dropped the settings would still read them back 'right')."""
    base = glide_design_r1.autopilot_gains()
    settings = ap.AutopilotSettings(theta_max_deg=12.5, gamma_r_max_deg=35.0, anti_windup="conditional")
    assert all(getattr(settings, f.name) != getattr(ap.AutopilotSettings(), f.name)
               for f in dataclasses.fields(settings))
    g = dataclasses.replace(base, settings=settings)
    path = tmp_path / "g.json"
    ap.save_gains(g, str(path))
    assert ap.load_gains(str(path)) == g


def test_every_missing_key_is_named(glide_file, tmp_path):
    data = json.loads(glide_file.read_text())
    paths = [p for p in _paths(data) if p[-1] != "t_y"]  # t_y may be left out (older files)
    assert len(paths) > 25
    for p in paths:
        d = copy.deepcopy(data)
        node = d
        for k in p[:-1]:
            node = node[k]
        del node[p[-1]]
        f = tmp_path / "g.json"
        f.write_text(json.dumps(d))
        with pytest.raises(GainsError) as err:
            ap.load_gains(str(f))
        assert repr(p[-1]) in str(err.value) or p[-1] in str(err.value), (p, str(err.value))


@pytest.mark.parametrize("edit, match", [
    (lambda d: d["gains"]["pitch dive"].update(kp="fast"), r"gains\.pitch dive\.kp = 'fast': expected a number"),
    (lambda d: d["gains"]["pitch dive"].update(kp=True), r"kp = True: expected a number"),
    (lambda d: d["gains"]["pitch dive"].update(t_f=-1.0), r"t_f = -1.0 s: expected a value >= 0 s"),
    (lambda d: d["gains"].update(extra={}), r"unknown loop\(s\) \['extra'\]"),
    (lambda d: d.update(mode="hover"), r"mode = 'hover'"),
    (lambda d: d.update(h=0), r"h = 0.0: expected the sample time"),
    (lambda d: d.update(gains=[1, 2]), r"gains = \[1, 2\]: expected an object"),
    (lambda d: d["settings"].update(gamma_r_max=60), r"settings has unknown key\(s\) \['gamma_r_max'\]"),
    (lambda d: d["settings"].update(gamma_r_max_deg=400.0), r"gamma_r_max_deg = 400.0 deg: expected a value in \[1, 90\] deg"),
    (lambda d: d["settings"].update(anti_windup="clamp"), r"anti_windup = 'clamp'"),
])
def test_bad_values_are_named(glide_file, tmp_path, edit, match):
    d = json.loads(glide_file.read_text())
    edit(d)
    f = tmp_path / "g.json"
    f.write_text(json.dumps(d))
    with pytest.raises(GainsError, match=match):
        ap.load_gains(str(f))


def test_unreadable_files(tmp_path, glide_file):
    with pytest.raises(GainsError, match="cannot be read"):
        ap.load_gains(str(tmp_path / "missing.json"))
    bad = tmp_path / "bad.json"
    bad.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(GainsError, match="not JSON"):
        ap.load_gains(str(bad))
    bom = tmp_path / "bom.json"  # as some editors save: accepted
    bom.write_bytes(b"\xef\xbb\xbf" + glide_file.read_bytes())
    assert ap.load_gains(str(bom)).mode == "glide"


# --- from test_gains_file_errors_whole.py: A gains file that cannot be read is refused in one plain sentence: the file and the

def test_a_missing_gains_file_says_so_plainly(tmp_path):
    p = str(tmp_path / "nope.json")
    with pytest.raises(GainsError) as err:
        load_gains(p)
    assert str(err.value) == f"gains file {p!r} cannot be read: No such file or directory"


def test_a_folder_as_the_gains_file_says_so_plainly(tmp_path):
    with pytest.raises(GainsError) as err:
        load_gains(str(tmp_path))
    assert str(err.value) == f"gains file {str(tmp_path)!r} cannot be read: Is a directory"


# --- from test_gains_missing_key_messages.py: A gains file's missing key, or a value of the wrong type, is named by its full dotted

@pytest.fixture(scope="module")
def data(tmp_path_factory, glide_design_r1):
    path = tmp_path_factory.mktemp("gains") / "glide.json"
    ap.save_gains(glide_design_r1.autopilot_gains(), str(path))
    return json.loads(path.read_text())


@pytest.mark.parametrize("path, what", [
    (("mode",), "'cruise' or 'glide'"),
    (("h",), "the sample time [s], a number > 0"),
    (("trims",), "an object of trim specs"),
    (("trims", "climb"), "a trim spec object"),
])
def test_the_message_is_the_dotted_key_and_what_it_holds(data, tmp_path, path, what):
    d = json.loads(json.dumps(data))
    del functools.reduce(dict.__getitem__, path[:-1], d)[path[-1]]
    f = tmp_path / "g.json"
    f.write_text(json.dumps(d))
    expected = f"gains file {str(f)!r}: missing key {'.'.join(path)!r} ({what})"
    with pytest.raises(GainsError, match="^" + re.escape(expected) + "$"):
        ap.load_gains(str(f))


def test_a_file_that_is_not_an_object_says_so(tmp_path):
    f = tmp_path / "g.json"
    f.write_text("[1, 2]")
    with pytest.raises(GainsError, match="^" + re.escape(f"gains file {str(f)!r}: the top level must be an object, "
                                                        "got list") + "$"):
        ap.load_gains(str(f))


@pytest.mark.parametrize("path, value, what", [
    (("mode",), 3, "'cruise' or 'glide'"),
    (("h",), "0.1", "the sample time [s], a number > 0"),
    (("h",), True, "the sample time [s], a number > 0"),
    (("trims",), [], "an object of trim specs"),
    (("settings",), 1.0, "an object"),
    (("trims", "climb"), "x", "a trim spec object"),
])
def test_the_message_is_the_dotted_key_its_value_and_what_it_holds(data, tmp_path, path, value, what):
    d = json.loads(json.dumps(data))
    functools.reduce(dict.__getitem__, path[:-1], d)[path[-1]] = value
    f = tmp_path / "g.json"
    f.write_text(json.dumps(d))
    expected = f"gains file {str(f)!r}: {'.'.join(path)} = {value!r}: expected {what}"
    with pytest.raises(GainsError, match="^" + re.escape(expected) + "$"):
        ap.load_gains(str(f))


# --- from test_gains_missing_loop_message.py: A gains file without one of its loops, or with a loop that is not an object, names the

GAIN_KEYS = "['kp', 'ki', 'kd', 't_f', 'b', 't_y']"  # written out: the file format's loop keys


@pytest.mark.parametrize("loop", ["pitch dive", "heading climb"])
def test_a_missing_loop_is_named_with_the_gains_it_holds(data, tmp_path, loop):
    d = json.loads(json.dumps(data))
    del d["gains"][loop]
    f = tmp_path / "g.json"
    f.write_text(json.dumps(d))
    expected = f"gains file {str(f)!r}: missing key 'gains.{loop}' (the {loop} loop's gains {GAIN_KEYS})"
    with pytest.raises(GainsError, match="^" + re.escape(expected) + "$"):
        ap.load_gains(str(f))


def test_a_loop_that_is_a_number_says_what_it_should_be(data, tmp_path):
    d = json.loads(json.dumps(data))
    d["gains"]["pitch climb"] = 3
    f = tmp_path / "g.json"
    f.write_text(json.dumps(d))
    expected = f"gains file {str(f)!r}: gains.pitch climb = 3: expected the pitch climb loop's gains {GAIN_KEYS}"
    with pytest.raises(GainsError, match="^" + re.escape(expected) + "$"):
        ap.load_gains(str(f))


# --- from test_gains_numpy_scalars.py: A gains file from numpy scalars (a trim speed taken from a float32 log, a sample time from

def test_numpy_scalars_are_written_as_numbers(tmp_path):
    gains = {k: PIDGains(kp=0.5 + i, ki=0.01 * i) for i, k in enumerate(("pitch", "depth", "heading", "speed"))}
    g = ap.AutopilotGains("cruise", np.float32(0.25), {"cruise": {"speed": np.float32(1.5)}}, gains)
    path = tmp_path / "cruise.json"
    ap.save_gains(g, str(path))
    data = json.loads(path.read_text())
    assert data["trims"]["cruise"]["speed"] == 1.5 and data["h"] == 0.25
    back = ap.load_gains(str(path))
    assert back.trims == {"cruise": {"speed": 1.5}} and back.h == 0.25
    assert back.gains == gains


# --- from test_gains_settings_table.py: A gains file whose settings are not an object is refused with the key and what it needs.

@pytest.fixture(scope="module")
def glide_gains(glide_design_r1, tmp_path_factory):
    path = tmp_path_factory.mktemp("gains") / "glide.json"
    ap.save_gains(glide_design_r1.autopilot_gains(), str(path))
    return json.loads(path.read_text())


@pytest.mark.parametrize("settings", [[1, 2], "pid", 3])
def test_settings_must_be_an_object(glide_gains, tmp_path, settings):
    d = dict(glide_gains, settings=settings)
    path = tmp_path / "g.json"
    path.write_text(json.dumps(d))
    with pytest.raises(GainsError, match=re.escape(f"settings = {settings!r}: expected an object") + "$"):
        ap.load_gains(str(path))


# --- from test_gains_trim_unknown_keys.py: A gains file's trim spec with a key it does not have is named with the keys it expects.

def test_an_unknown_trim_key_is_named_with_the_expected_ones(tmp_path, glide_design_r1):
    path = tmp_path / "glide.json"
    ap.save_gains(glide_design_r1.autopilot_gains(), str(path))
    d = json.loads(path.read_text())
    d["trims"]["dive"]["speed"] = 1.0
    path.write_text(json.dumps(d))
    expected = (f"gains file {str(path)!r}: trims.dive has unknown key(s) ['speed']; "
                "expected ['path_angle', 'm0']")
    with pytest.raises(GainsError, match="^" + re.escape(expected) + "$"):
        ap.load_gains(str(path))


# --- from test_glide_gains_settings.py: A glide design's targets reach the gains it hands an autopilot: the roll-mass command

def test_the_targets_roll_limit_and_anti_windup_reach_the_autopilot(glide_design_r1):
    targets = dataclasses.replace(glide_design_r1.targets, gamma_r_max_deg=35.0, anti_windup="conditional")
    design = dataclasses.replace(glide_design_r1, targets=targets)
    s = design.autopilot_gains().settings
    assert (s.gamma_r_max_deg, s.anti_windup) == (35.0, "conditional")
    pilot = ap.GlideAutopilot.from_design(design, 20.0, 80.0)
    for phase in ("dive", "climb"):
        lim = pilot.pids[f"heading {phase}"].limits
        # the vehicle allows +-90 deg: the setting is the tighter bound
        assert (lim.u_min, lim.u_max) == pytest.approx((-math.radians(35.0), math.radians(35.0)), rel=1e-12)
        assert lim.anti_windup == "conditional"
        assert pilot.pids[f"pitch {phase}"].limits.anti_windup == "conditional"


# --- from test_autopilot_settings_bounds.py: The autopilot settings' documented ranges are closed: their ends are accepted, a hair

@pytest.mark.parametrize("name, lo, hi", [("theta_max_deg", 1.0, 80.0), ("gamma_r_max_deg", 1.0, 90.0)])
def test_the_ends_are_in_and_a_hair_past_them_is_out(name, lo, hi):
    for v in (lo, hi):
        assert getattr(AutopilotSettings(**{name: v}), name) == v
    for v in (lo - 1e-9, hi + 1e-9):
        with pytest.raises(InputError, match="^" + re.escape(f"autopilot setting {name} = {v!r} deg: expected a value "
                                                             f"in [{lo:g}, {hi:g}] deg") + "$"):
            AutopilotSettings(**{name: v})
