"""The delay margin against closed forms: L = 1 / (s (s + 1)) crosses over at
w^2 = (sqrt(5) - 1) / 2 with PM = 180 - 90 - atan(w) deg, so the delay margin is
PM [rad] / w; a loop with a negative phase margin (10 / (s + 1)^3, unstable closed) tolerates
no delay, 0 s, not an infinite one; and a loop that never reaches gain 1 has no delay
that destabilises it (inf)."""

from __future__ import annotations

import math

import control
import pytest

from petrel_ctrl.analysis import margins


def test_the_delay_margin_of_an_integrator_and_lag():
    w = math.sqrt((math.sqrt(5.0) - 1.0) / 2.0)
    pm = math.pi / 2 - math.atan(w)
    m = margins(control.tf([1.0], [1.0, 1.0, 0.0]))
    assert m.w_gain_crossover == pytest.approx(w, rel=1e-6)
    assert m.delay_margin == pytest.approx(pm / w, rel=1e-6)


def test_a_negative_phase_margin_tolerates_no_delay():
    m = margins(control.tf([10.0], [1.0, 3.0, 3.0, 1.0]))
    assert m.phase_margin < 0 and m.gain_margin < 1
    assert m.delay_margin == 0.0


def test_no_gain_crossover_no_destabilising_delay():
    m = margins(control.tf([0.5], [1.0, 1.0]))
    assert math.isnan(m.w_gain_crossover) and m.delay_margin == math.inf
