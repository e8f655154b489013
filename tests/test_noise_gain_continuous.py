"""The continuous-time noise gain (h = 0): the RMS of |C(jw)| over [wc / 10, 1e3 wc] with the
integral left out, against its closed form for P and PD controllers."""

from __future__ import annotations

import math

import pytest

from petrel_ctrl.control.pid import PIDGains
from petrel_ctrl.control.tuning import noise_gain


def test_a_proportional_gain_passes_noise_at_its_own_gain():
    wc = 0.5
    # |C| = kp everywhere: sqrt(kp^2 (w_hi - wc / 10) / w_hi), the trapezoid exact on a constant
    assert noise_gain(PIDGains(kp=3.0, ki=0.7), wc, 0.0) == pytest.approx(3.0 * math.sqrt(1.0 - 1e-4), rel=1e-12)


def test_a_filtered_derivative_against_its_integral_written_out():
    wc, kp, kd, t_f = 0.5, 1.0, 2.0, 0.1
    lo, hi = wc / 10, 1e3 * wc

    # |kp + kd jw / (t_f jw + 1)|^2 = kp^2 + (2 kp kd t_f + kd^2) w^2 / (1 + t_f^2 w^2), and
    # the integral of w^2 / (1 + t_f^2 w^2) is (w - atan(t_f w) / t_f) / t_f^2
    def F(w):
        return kp**2 * w + (2 * kp * kd * t_f + kd**2) * (w - math.atan(t_f * w) / t_f) / t_f**2

    expected = math.sqrt((F(hi) - F(lo)) / hi)
    assert noise_gain(PIDGains(kp=kp, ki=0.3, kd=kd, t_f=t_f), wc, 0.0) == pytest.approx(expected, rel=1e-4)
