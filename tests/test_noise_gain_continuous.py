"""The continuous (h = 0) noise gain against its closed form: with the integral left out
and no low-pass, |C(jw)|^2 = (kp^2 + (kp t_f + kd)^2 w^2) / (1 + t_f^2 w^2), whose mean
over wc/10 .. 1e3 wc integrates with an arctangent."""

from __future__ import annotations

import math

import pytest

from petrel_ctrl.control.pid import PIDGains
from petrel_ctrl.control.tuning.loop import noise_gain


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


def test_a_unit_p_controller_passes_noise_at_unit_gain():
    # |C| = 1 everywhere: the mean over the band is 1 less the band's missing bottom tenth of wc
    assert noise_gain(PIDGains(kp=1.0), 1.0, 0.0) == pytest.approx(math.sqrt(1 - 1e-4), rel=1e-12)
