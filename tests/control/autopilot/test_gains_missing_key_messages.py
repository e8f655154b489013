"""A gains file's missing key, or a value of the wrong type, is named by its full dotted
path (and the value) and what it should hold, at the top level (no leading dot) as well as
inside a table; a boolean is not taken for a number (the message is the whole error a user
reads)."""

from __future__ import annotations

import functools
import json
import re

import pytest

from petrel_ctrl.control import autopilot as ap
from petrel_ctrl.errors import GainsError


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
