"""Two messages read whole: each own inertia J_h, J_w, J_p, J_r out of range is named
under the [inertia] table it is read from (not [mass], whose dataclass holds it), and a
loop target's noise-gain ceiling that is not positive says what it got and what it takes."""

from __future__ import annotations

import dataclasses
import math
import re

import pytest

from petrel_ctrl.control.tuning import LoopTarget
from petrel_ctrl.errors import InputError, ParameterError


@pytest.mark.parametrize("key", ["J_h", "J_w", "J_p", "J_r"])
def test_an_own_inertia_is_named_under_the_inertia_table(r1, key):
    expected = f"inertia.{key} = (-1.0, 1.0, 1.0) kg m^2: expected each value in (0, 100000] kg m^2"
    with pytest.raises(ParameterError, match="^" + re.escape(expected) + "$"):
        dataclasses.replace(r1.mass, **{key: (-1.0, 1.0, 1.0)})


@pytest.mark.parametrize("value", [0.0, -2.0, math.nan])
def test_a_noise_gain_ceiling_that_is_not_positive_is_refused_by_name(value):
    with pytest.raises(InputError, match="^" + re.escape(f"max_noise_gain = {value}: expected > 0 or None") + "$"):
        LoopTarget(max_noise_gain=value)
