"""A key out of place in any table of a parameter file is refused naming the file, the table
(or the entry) and what it expected: the tables the loader reads by name (limits,
actuators, model, energy, reading_targets) as well as the value sections."""

from __future__ import annotations

import re

import pytest

from petrel_ctrl import params
from petrel_ctrl.errors import ParameterError

TEXT = params.bundled_text("petrel")


def _edit(old, new):
    assert old in TEXT, old
    return TEXT.replace(old, new, 1)


CASES = [
    (_edit("[limits]\n", "[limits]\nrudder = { min = 0.0, max = 1.0, unit = \"rad\", source = \"x\" }\n"),
     r"f\.toml: limits: unknown key\(s\) \['rudder'\]; expected \['delta_h', 'delta_v', 'gamma_r', 'lp', 'm0', 'n'\]$"),
    (_edit("[actuators]\n", "[actuators]\nrudder = { tau = 1.0, rate = 1.0, unit = \"rad\", source = \"x\" }\n"),
     r"f\.toml: actuators: unknown key\(s\) \['rudder'\]; expected \['delta_h', 'delta_v', 'gamma_r', 'lp', 'm0', 'n'\]$"),
    (_edit('n = { min = -17.0, max = 17.0, unit = "rev/s",', 'n = { min = -17.0, max = 17.0, step = 1, unit = "rev/s",'),
     r"f\.toml: limits\.n: unknown key\(s\) \['step'\]; expected \['max', 'min', 'source', 'unit'\]$"),
    (_edit('n = { tau = 0.5, rate = 10.0, unit = "rev/s",', 'n = { tau = 0.5, unit = "rev/s",'),
     r"f\.toml: actuators\.n: missing key\(s\) \['rate'\]$"),
    (_edit('am_axes = "standard"', 'am_axes = "standard"\nstall = "none"'),
     r"f\.toml: model: unknown key\(s\) \['stall'\]; expected \[.*'am_axes'.*\]$"),
    (_edit("hotel_load = {", "radio_load = { value = 1.0, unit = \"W\", source = \"x\" }\nhotel_load = {"),
     r"f\.toml: energy: unknown key\(s\) \['radio_load'\]; expected \[.*'hotel_load'.*\]$"),
    (_edit('hotel_load = { value = 2.0, unit = "W",', 'hotel_load = { value = 2.0, unit = "W", min = 1.0,'),
     r"f\.toml: energy\.hotel_load: unknown key\(s\) \['min'\]; expected \['source', 'unit', 'value'\]$"),
    (_edit('hotel_load = { value = 2.0,', 'hotel_load = { value = "two",'),
     r"f\.toml: energy\.hotel_load\.value = 'two': expected a number$"),
    (_edit('n = { min = -17.0,', 'n = { min = "low",'),
     r"f\.toml: limits\.n\.min = 'low': expected a number$"),
    (_edit('n = { tau = 0.5,', 'n = { tau = "fast",'),
     r"f\.toml: actuators\.n\.tau = 'fast': expected a number$"),
]


@pytest.mark.parametrize("text, message", CASES)
def test_a_key_out_of_place_is_named_with_its_table(text, message):
    with pytest.raises(ParameterError) as err:
        params.loads(text, origin="f.toml")
    assert re.match(message, str(err.value)), str(err.value)


def test_reading_targets_must_be_strings():
    text = re.sub(r"(?m)^reading_targets = .*$", "reading_targets = [1, 2]", TEXT, count=1)
    assert text != TEXT
    with pytest.raises(ParameterError) as err:
        params.loads(text, origin="f.toml")
    assert str(err.value) == "f.toml: reading_targets = [1, 2]: expected a list of strings"
