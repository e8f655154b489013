"""linear_validity takes amplitudes as numbers of any kind and reports them as floats."""

from __future__ import annotations

import numpy as np

from petrel_ctrl import trim
from petrel_ctrl.analysis import linear_validity


def test_integer_amplitudes_give_the_float_answer(r1):
    tp = trim.trim_cruise(r1, 1.0)
    as_int = linear_validity(tp, "n", ["u"], [1, -2], duration=10.0)
    as_float = linear_validity(tp, "n", ["u"], [1.0, -2.0], duration=10.0)
    assert as_int.amplitudes.dtype == np.float64
    np.testing.assert_array_equal(as_int.amplitudes, [1.0, -2.0])
    np.testing.assert_array_equal(as_int.errors, as_float.errors)
    assert np.all(np.isfinite(as_int.errors)) and np.all(as_int.errors > 0)
