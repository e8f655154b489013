"""limit_violation on actuator histories whose excess is known by construction: over the
range (as a fraction of the range) and over the rate (as a fraction of the rate)."""

from __future__ import annotations

import numpy as np
import pytest

from petrel_ctrl.closed_loop import limit_violation


def _inside(r1, n=5):
    lo, hi = np.array(r1.limits.lower), np.array(r1.limits.upper)
    return np.tile(0.5 * (lo + hi) + 0.1 * (hi - lo), (n, 1))  # a tenth of the range above the middle


def test_a_history_inside_the_range_and_slow_has_none(r1):
    assert limit_violation(r1, _inside(r1), 0.1) == 0.0


@pytest.mark.parametrize("k, side", [(0, "low"), (1, "high"), (3, "low"), (5, "high")])
def test_an_excess_over_an_end_of_the_range(r1, k, side):
    lo, hi = np.array(r1.limits.lower), np.array(r1.limits.upper)
    A = np.tile(0.5 * (lo + hi), (3, 1))
    span = hi[k] - lo[k]
    A[:, k] = lo[k] - 0.05 * span if side == "low" else hi[k] + 0.05 * span  # held: no rate
    assert limit_violation(r1, A, 0.1) == pytest.approx(0.05, rel=1e-9)


def test_a_rate_excess_on_the_one_step_of_two_samples(r1):
    # two samples, the ballast m0 (rate 0.02 kg/s) moving 0.006 kg in 0.1 s: 0.06 kg/s, three
    # times its rate, an excess of 2 rates
    A = _inside(r1, 2)
    A[1, 0] += 0.006
    assert limit_violation(r1, A, 0.1) == pytest.approx(2.0, rel=1e-9)
    # one sample has no rate
    assert limit_violation(r1, A[:1], 0.1) == 0.0


def test_the_larger_of_the_two_and_the_round_off_floor(r1):
    A = _inside(r1, 3)
    A[2, 3] = 17.0 + 0.34  # n: 1 % of its 34 rev/s range over, after a jump far past its rate
    excess_rate = (abs(A[2, 3] - A[1, 3]) / 0.1 - 10.0) / 10.0
    assert limit_violation(r1, A, 0.1) == pytest.approx(max(0.01, excess_rate), rel=1e-9)
    B = _inside(r1, 2)
    B[1, 0] += 0.002 * (1 + 5e-10)  # 1 + 5e-10 rates: below the 1e-9 floor, none
    assert limit_violation(r1, B, 0.1) == 0.0
