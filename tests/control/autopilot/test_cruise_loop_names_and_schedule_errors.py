"""Each tuned cruise loop is named by its key, the input it drives and the output it feeds
back, as its plant's own signals are (reports and gains files show the names); a bad speed
schedule is refused with the speeds and what is expected."""

from __future__ import annotations

import re

import numpy as np
import pytest

from petrel_ctrl.control import autopilot as ap
from petrel_ctrl.errors import InputError


def test_each_loop_is_named_after_the_signals_of_its_plant(r1):
    d = ap.design_cruise(r1, 1.5, 0.1)
    assert set(d.loops) == {"pitch", "depth", "heading", "speed"}
    for key, loop in d.loops.items():
        (u,), (y,) = loop.plant.input_labels, loop.plant.output_labels
        assert loop.name == f"{key} ({u} <- {y})"
    assert d.loops["heading"].plant.input_labels == ["delta_v"]  # not some other rudder


@pytest.mark.parametrize("speeds", [[1.5, 1.0], [1.5], [1.0, 1.0, 2.0]])
def test_a_schedule_that_is_not_increasing_is_named(r1, speeds):
    s = np.array(speeds)
    with pytest.raises(InputError, match="^" + re.escape(f"speeds = {s!r}: expected at least two increasing values")):
        ap.schedule_cruise(r1, s, 0.1)
