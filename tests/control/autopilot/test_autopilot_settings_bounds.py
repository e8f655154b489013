"""The autopilot settings' documented ranges are closed: their ends are accepted, a hair
past them is refused with the setting, its value and the range."""

from __future__ import annotations

import re

import pytest

from petrel_ctrl.control.autopilot import AutopilotSettings
from petrel_ctrl.errors import InputError


@pytest.mark.parametrize("name, lo, hi", [("theta_max_deg", 1.0, 80.0), ("gamma_r_max_deg", 1.0, 90.0)])
def test_the_ends_are_in_and_a_hair_past_them_is_out(name, lo, hi):
    for v in (lo, hi):
        assert getattr(AutopilotSettings(**{name: v}), name) == v
    for v in (lo - 1e-9, hi + 1e-9):
        with pytest.raises(InputError, match="^" + re.escape(f"autopilot setting {name} = {v!r} deg: expected a value "
                                                             f"in [{lo:g}, {hi:g}] deg") + "$"):
            AutopilotSettings(**{name: v})
