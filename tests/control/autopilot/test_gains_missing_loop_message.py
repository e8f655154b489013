"""A gains file without one of its loops, or with a loop that is not an object, names the
loop by its dotted key and lists the gains a loop holds (the whole message a user reads)."""

from __future__ import annotations

import json
import re

import pytest

from petrel_ctrl.control import autopilot as ap
from petrel_ctrl.errors import GainsError

GAIN_KEYS = "['kp', 'ki', 'kd', 't_f', 'b', 't_y']"  # written out: the file format's loop keys


@pytest.fixture(scope="module")
def data(tmp_path_factory, glide_design_r1):
    path = tmp_path_factory.mktemp("gains") / "glide.json"
    ap.save_gains(glide_design_r1.autopilot_gains(), str(path))
    return json.loads(path.read_text())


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
