"""A range error names the range the way it is checked: open or closed, one- or two-sided."""

from __future__ import annotations

import math

import pytest

from petrel_ctrl.errors import ParameterError
from petrel_ctrl.params.fields import check_number

INF = math.inf


@pytest.mark.parametrize("rng, value, expected", [
    ((0.0, INF, False, False), -1.0, "expected a value >= 0 kg"),
    ((0.0, INF, True, False), 0.0, "expected a value > 0 kg"),
    ((-INF, 5.0, False, False), 6.0, "expected a value <= 5 kg"),
    ((-INF, 5.0, False, True), 5.0, "expected a value < 5 kg"),
    ((0.0, 2.0, True, False), 0.0, "expected a value in (0, 2] kg"),
    ((0.0, 2.0, False, True), 2.0, "expected a value in [0, 2) kg"),
])
def test_the_message_states_the_checked_range(rng, value, expected):
    with pytest.raises(ParameterError) as err:
        check_number("mass.m", value, "kg", rng)
    assert str(err.value) == f"mass.m = {value!r} kg: {expected}"


@pytest.mark.parametrize("rng, value", [((0.0, INF, False, False), 0.0), ((-INF, 5.0, False, False), 5.0),
                                        ((0.0, 2.0, False, False), 2.0)])
def test_a_closed_end_is_accepted(rng, value):
    check_number("mass.m", value, "kg", rng)
