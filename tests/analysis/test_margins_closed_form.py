"""Loop margins of loops whose margins are known in closed form."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

from petrel_ctrl import analysis as an

s = control.tf("s")


def test_a_third_order_lag_has_its_textbook_margins():
    # L = 2 / (s + 1)^3: the phase is -180 deg at w = sqrt(3), where |L| = 2 / 8: GM = 4
    L = 2.0 / (s + 1) ** 3
    m = an.margins(L)
    assert m.w_phase_crossover == pytest.approx(math.sqrt(3.0), rel=1e-6)
    assert m.gain_margin == pytest.approx(4.0, rel=1e-6)
    assert m.gain_margin_db == pytest.approx(20 * math.log10(4.0), rel=1e-6)
    # |L| = 1 at (1 + w^2)^(3/2) = 2: w = sqrt(2^(2/3) - 1); PM = 180 - 3 atan(w)
    wc = math.sqrt(2 ** (2 / 3) - 1)
    pm = 180.0 - 3 * math.degrees(math.atan(wc))
    assert m.w_gain_crossover == pytest.approx(wc, rel=1e-6)
    assert m.phase_margin == pytest.approx(pm, abs=1e-4)
    assert m.delay_margin == pytest.approx(math.radians(pm) / wc, rel=1e-5)
    # disk margin: the minimum over w of 2 |1 + L| / |1 - L|, and its gain range
    w = np.geomspace(1e-4, 1e3, 200_000)
    Lw = 2.0 / (1j * w + 1) ** 3
    alpha = np.min(2 * np.abs(1 + Lw) / np.abs(1 - Lw))
    assert m.disk_margin == pytest.approx(alpha, rel=1e-4)
    lo, hi = m.disk_gain_range
    assert lo == pytest.approx((1 - alpha / 2) / (1 + alpha / 2), rel=1e-4)
    assert hi == pytest.approx((1 + alpha / 2) / (1 - alpha / 2), rel=1e-4)
    assert lo < 1 < hi < m.gain_margin


def test_an_integrator_never_crosses_minus_180_deg():
    # L = 2 / s: crossover at 2 rad/s, PM 90 deg, no phase crossover
    m = an.margins(2.0 / s)
    assert m.gain_margin == math.inf and math.isnan(m.w_phase_crossover)
    assert m.w_gain_crossover == pytest.approx(2.0, rel=1e-6)
    assert m.phase_margin == pytest.approx(90.0, abs=1e-6)
    assert m.delay_margin == pytest.approx(math.pi / 4, rel=1e-6)
    # |1 + L| = |1 - L| on the imaginary axis: alpha = 2 everywhere, gain range [0, inf)
    assert m.disk_margin == pytest.approx(2.0, rel=1e-9)
    assert m.disk_gain_range[1] == math.inf


def test_a_loop_below_unit_gain_has_no_crossover_and_an_infinite_delay_margin():
    m = an.margins(0.5 / (s + 1))
    assert math.isnan(m.w_gain_crossover)
    assert m.delay_margin == math.inf
    # 2 |1 + L| / |1 - L| falls from 6 at w = 0 to 2 as L -> 0: the grid's end, 1e3 rad/s
    w_end = 1e3
    L_end = 0.5 / (1j * w_end + 1)
    assert m.disk_margin == pytest.approx(2 * abs(1 + L_end) / abs(1 - L_end), rel=1e-9)
