"""A family's values are floats whatever numbers they were given as (whole speeds too),
and values that are not numbers are a named TrimError, not NumPy's ValueError: a string
that reads as a number, or a flag, included."""

from __future__ import annotations

import re

import numpy as np
import pytest

from petrel_ctrl import trim
from petrel_ctrl.errors import TrimError


def test_whole_number_values_are_floats(r1):
    fam = trim.family(r1, "cruise", "speed", [1, 2])
    assert fam.values.dtype == np.float64 and fam.values.tolist() == [1.0, 2.0]
    assert [p.spec["speed"] for p in fam.points] == [1.0, 2.0]


@pytest.mark.parametrize("values", [["fast"], [1.0, "two"], [[1.0, 2.0], [3.0]], [], "12", ["0.3"],
                                    [True, 1.0], [1.0, np.bool_(False)], 1.0, None, np.array(1.0),
                                    [1.0, np.inf]])
def test_values_that_are_not_numbers_are_named(r1, values):
    with pytest.raises(TrimError, match="^" + re.escape(f"family: values = {values!r}: expected a non-empty "
                                                        "list of finite numbers") + "$"):
        trim.family(r1, "cruise", "speed", values)
