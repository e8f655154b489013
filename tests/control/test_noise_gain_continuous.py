"""The continuous-time noise gain (h = 0): the RMS of |C(jw)| over [wc / 10, 1e3 wc] with the
integral left out, against its closed form for P and PD controllers: with no low-pass,
|C(jw)|^2 = (kp^2 + (kp t_f + kd)^2 w^2) / (1 + t_f^2 w^2), whose mean integrates with an
arctangent (to 1e-6: a coarse quadrature grid misses that)."""

from __future__ import annotations

import math

import pytest

from petrel_ctrl.control.pid import PIDGains
from petrel_ctrl.control.tuning import noise_gain


def _closed_form(kp, kd, t_f, wc):
    a, b, c = kp**2, (kp * t_f + kd) ** 2, t_f**2
    w1, w2 = wc / 10, 1e3 * wc
    integral = (b / c) * (w2 - w1) + (a - b / c) / math.sqrt(c) * (math.atan(math.sqrt(c) * w2)
                                                                   - math.atan(math.sqrt(c) * w1))
    return math.sqrt(integral / w2)


@pytest.mark.parametrize("kp, kd, t_f, wc", [(1.0, 0.5, 0.05, 1.0), (1.0, 2.0, 0.5, 1.0), (0.5, 1.0, 0.02, 2.0)])
def test_the_continuous_noise_gain_is_the_closed_form(kp, kd, t_f, wc):
    g = PIDGains(kp=kp, ki=0.3, kd=kd, t_f=t_f)  # ki is left out: it cannot change the answer
    assert noise_gain(g, wc, 0.0) == pytest.approx(_closed_form(kp, kd, t_f, wc), rel=1e-6)


def test_a_proportional_gain_passes_noise_at_its_own_gain():
    wc = 0.5
    # |C| = kp everywhere: sqrt(kp^2 (w_hi - wc / 10) / w_hi), the trapezoid exact on a constant
    assert noise_gain(PIDGains(kp=3.0, ki=0.7), wc, 0.0) == pytest.approx(3.0 * math.sqrt(1.0 - 1e-4), rel=1e-12)
