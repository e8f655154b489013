"""Model readings and actuator rates at their edges: a whole number for a fractional
reading (rate_nd = 1) is that reading, the rudder factor's range ends at 2, and a bad
actuator rate is named with its unit."""

from __future__ import annotations

import dataclasses
import re

import pytest

from petrel_ctrl.errors import ParameterError


def test_an_integer_rate_nd_is_the_float_reading(r1):
    m = dataclasses.replace(r1.model, rate_nd=1)
    assert m.rate_nd == 1.0
    with pytest.raises(ParameterError, match="rate_nd"):
        dataclasses.replace(r1.model, rate_nd=2)


@pytest.mark.parametrize("rf", [2.0000001, 2.5, 3.0])
def test_the_rudder_factor_ends_at_2(r1, rf):
    assert dataclasses.replace(r1.model, rudder_factor=2.0).rudder_factor == 2.0
    with pytest.raises(ParameterError, match=re.escape(f"model.rudder_factor = {rf!r}: expected a number in [0, 2]")):
        dataclasses.replace(r1.model, rudder_factor=rf)


def test_a_bad_rate_is_named_with_its_unit(r1):
    a = r1.actuators
    rate = list(a.rate)
    rate[4] = -1.0  # delta_h [rad/s]
    with pytest.raises(ParameterError, match=re.escape("actuators.delta_h.rate = -1.0 rad/s: expected")):
        dataclasses.replace(a, rate=tuple(rate))
