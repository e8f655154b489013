"""The damping derivative (rate feedback chosen first to damp the plant's least-damped
mode) against an independent search: the inner loop 1 + kd s / (t_f s + 1) G(s) e^(-s h/2)
(the half-sample delay as a 3rd-order Pade, as the tuner's docstring states), scanned over
500 gains from 1e-4 to 1e3 times 1 / (w_r |G(j w_r)|) with the gain margin kept; the
tuner's kd gives the damping that scan finds best (to the grids' resolution), below
that nominal gain when a long sample leaves room only there, and it damps the
least-damped of several oscillatory modes."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

from petrel_ctrl.control.tuning import LoopTarget
from petrel_ctrl.control.tuning.design import _damping_derivative


def _zeta(poles, h):
    w_max = math.pi / h if h > 0 else math.inf
    osc = [p for p in poles if p.imag > 1e-9 and abs(p) < w_max]
    return min((-p.real / abs(p) for p in osc), default=1.0)


def _scan(Gs, h, t_f, w_r, gain_margin_db):
    s = control.tf("s")
    base = control.tf(s / (t_f * s + 1) * Gs * control.tf(*control.pade(h / 2, 3)))
    k0 = 1.0 / (w_r * abs(Gs(1j * w_r)))
    k_gm = 10 ** (gain_margin_db / 20)
    best = -math.inf
    for kd in k0 * np.geomspace(1e-4, 1e3, 500):
        if not np.all(control.feedback(kd * k_gm * base, 1).poles().real < 0):
            break
        best = max(best, _zeta(control.feedback(kd * base, 1).poles(), h))
    return best, k0


@pytest.mark.parametrize("zeta, h", [(0.05, 2.0), (0.1, 2.0)])
def test_the_derivative_gives_the_best_damping_an_independent_scan_finds(zeta, h):
    Gs = control.tf([1.0], [1.0, 2 * zeta, 1.0])
    target = LoopTarget(derivative_filter=2.0)
    kd, t_f, zeta_r, w_r, zeta_in = _damping_derivative(Gs, h, target)
    assert w_r == pytest.approx(1.0) and zeta_r == pytest.approx(zeta)
    assert t_f == pytest.approx(1.0 / (2.0 * w_r))
    best, k0 = _scan(Gs, h, t_f, w_r, target.gain_margin_db)
    assert zeta_r < zeta_in
    # the two grids differ: each finds the other's best to a tenth of the improvement
    assert zeta_in == pytest.approx(best, abs=0.1 * (best - zeta_r) + 1e-4)
    assert kd < k0  # the 2 s sample's delay leaves room only under the nominal gain


def test_of_two_oscillatory_modes_the_least_damped_is_damped():
    # 1 rad/s at zeta 0.02 and 3 rad/s at zeta 0.2 (the static gain 1)
    Gs = control.tf([9.0], np.polymul([1.0, 0.04, 1.0], [1.0, 1.2, 9.0]))
    kd, t_f, zeta_r, w_r, zeta_in = _damping_derivative(Gs, 0.1, LoopTarget(derivative_filter=10.0))
    assert w_r == pytest.approx(1.0) and zeta_r == pytest.approx(0.02)
    assert t_f == pytest.approx(1.0 / (10.0 * w_r)) and zeta_in > 0.02 and kd > 0
