"""Where the best-damping rate gain lies near the gain-margin bound (a short sample, a fast
derivative filter: above half the bound, so a margin check 6 dB too strict would miss
it), the damping derivative finds it: against an
independent scan of the inner loop 1 + kd s / (t_f s + 1) G(s) e^(-s h/2) (3rd-order Pade)
that keeps every gain stable with the target's gain margin more gain."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

from petrel_ctrl.control.tuning import LoopTarget
from petrel_ctrl.control.tuning.design import _damping_derivative


def _scan(Gs, h, t_f, w_r, gain_margin_db):
    """(best damping, its kd, the last kd that keeps the margin) over 1000 gains."""
    s = control.tf("s")
    base = control.tf(s / (t_f * s + 1) * Gs * control.tf(*control.pade(h / 2, 3)))
    k0 = 1.0 / (w_r * abs(Gs(1j * w_r)))
    k_gm = 10 ** (gain_margin_db / 20)
    best, kd_best, kd_last = -math.inf, None, None
    for kd in k0 * np.geomspace(1e-3, 1e2, 1000):
        if not np.all(control.feedback(kd * k_gm * base, 1).poles().real < 0):
            break
        w_max = math.pi / h
        osc = [p for p in control.feedback(kd * base, 1).poles() if p.imag > 1e-9 and abs(p) < w_max]
        z = min((-p.real / abs(p) for p in osc), default=1.0)
        kd_last = kd
        if z > best:
            best, kd_best = z, kd
    return best, kd_best, kd_last


@pytest.mark.parametrize("zeta", [0.02, 0.05])
def test_the_derivative_reaches_the_gain_margin_bound(zeta):
    Gs = control.tf([1.0], [1.0, 2 * zeta, 1.0])
    h, target = 1.0, LoopTarget(derivative_filter=10.0)
    kd, t_f, zeta_r, w_r, zeta_in = _damping_derivative(Gs, h, target)
    best, kd_best, kd_last = _scan(Gs, h, t_f, w_r, target.gain_margin_db)
    # the scan's best is past half the bound (0.71 and 0.68 of it) ...
    assert kd_best > 0.6 * kd_last
    # ... and the tuner's kd (8 % steps) is within one of its steps of it, with the damping
    # the scan finds to a twentieth of the improvement
    assert kd_best / 1.09 < kd < kd_best * 1.09 and kd <= kd_last
    assert zeta_in == pytest.approx(best, abs=0.05 * (best - zeta_r))
