"""The damping derivative (rate feedback chosen first to damp the plant's least-damped
mode) against an independent search: the inner loop 1 + kd s / (t_f s + 1) G(s) e^(-s h/2)
(the half-sample delay as a 3rd-order Pade, as the tuner's docstring states), scanned over
500 gains from 1e-4 to 1e3 times 1 / (w_r |G(j w_r)|) with the gain margin kept; the
tuner's kd gives the damping that scan finds best (to the grids' resolution), below
that nominal gain when a long sample leaves room only there, and it damps the
least-damped of several oscillatory modes, the slower or the faster.  Where the best gain lies near the gain-margin
bound (a short sample, a fast derivative filter: above half the bound, so a margin check
6 dB too strict would miss it), the tuner finds it there."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

from petrel_ctrl.control.tuning import LoopTarget
from petrel_ctrl.control.tuning.design import _damping_derivative


def _mode(w, z):
    """A unit-gain second-order mode at w [rad/s] with damping ratio z."""
    return control.tf([w * w], [1.0, 2.0 * z * w, w * w])


def _zeta(poles, h):
    w_max = math.pi / h if h > 0 else math.inf
    osc = [p for p in poles if p.imag > 1e-9 and abs(p) < w_max]
    return min((-p.real / abs(p) for p in osc), default=1.0)


def _scan(Gs, h, t_f, w_r, gain_margin_db, lo=1e-4, hi=1e3, n=500):
    """Over n gains from lo to hi times k0 = 1 / (w_r |G(j w_r)|), up to the first that
    loses the gain margin: (best damping, its kd, the last kd that keeps the margin, k0)."""
    s = control.tf("s")
    base = control.tf(s / (t_f * s + 1) * Gs * control.tf(*control.pade(h / 2, 3)))
    k0 = 1.0 / (w_r * abs(Gs(1j * w_r)))
    k_gm = 10 ** (gain_margin_db / 20)
    best, kd_best, kd_last = -math.inf, None, None
    for kd in k0 * np.geomspace(lo, hi, n):
        if not np.all(control.feedback(kd * k_gm * base, 1).poles().real < 0):
            break
        kd_last = kd
        z = _zeta(control.feedback(kd * base, 1).poles(), h)
        if z > best:
            best, kd_best = z, kd
    return best, kd_best, kd_last, k0


@pytest.mark.parametrize("zeta, h", [(0.05, 2.0), (0.1, 2.0)])
def test_the_derivative_gives_the_best_damping_an_independent_scan_finds(zeta, h):
    Gs = control.tf([1.0], [1.0, 2 * zeta, 1.0])
    target = LoopTarget(derivative_filter=2.0)
    kd, t_f, zeta_r, w_r, zeta_in = _damping_derivative(Gs, h, target)
    assert w_r == pytest.approx(1.0) and zeta_r == pytest.approx(zeta)
    assert t_f == pytest.approx(1.0 / (2.0 * w_r))
    best, _, _, k0 = _scan(Gs, h, t_f, w_r, target.gain_margin_db)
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


def test_the_least_damped_mode_is_damped_when_it_is_the_faster():
    # 1 rad/s at zeta 0.05 beside 0.1 rad/s at zeta 0.3 (a slow mode with the smaller |Re p|
    # and |p|: the least damped is not the slowest, nor the one of least |Re p| |p|)
    Gs = _mode(1.0, 0.05) + _mode(0.1, 0.3)
    kd, t_f, zeta_r, w_r, zeta_in = _damping_derivative(Gs, 0.5, LoopTarget(derivative_filter=10.0))
    assert w_r == pytest.approx(1.0) and zeta_r == pytest.approx(0.05)
    assert t_f == pytest.approx(0.1) and zeta_in > 0.05 and kd > 0


def test_no_derivative_when_none_damps_the_mode_more():
    # 1 rad/s at zeta 0.05 in series with 0.1 rad/s at zeta 0.3, a 0.5 s sample: the
    # independent scan finds no gain (with the margin kept) that damps the 1 rad/s mode past
    # its own 0.05, so the tuner proposes none
    Gs = _mode(1.0, 0.05) * _mode(0.1, 0.3)
    target = LoopTarget(derivative_filter=10.0)
    best, _, _, _ = _scan(Gs, 0.5, 1.0 / (10.0 * 1.0), 1.0, target.gain_margin_db, n=150)
    assert best <= 0.05
    assert _damping_derivative(Gs, 0.5, target) is None


@pytest.mark.parametrize("zeta", [0.02, 0.05])
def test_the_derivative_reaches_the_gain_margin_bound(zeta):
    Gs = control.tf([1.0], [1.0, 2 * zeta, 1.0])
    h, target = 1.0, LoopTarget(derivative_filter=10.0)
    kd, t_f, zeta_r, w_r, zeta_in = _damping_derivative(Gs, h, target)
    best, kd_best, kd_last, _ = _scan(Gs, h, t_f, w_r, target.gain_margin_db, 1e-3, 1e2, 1000)
    # the scan's best is past half the bound (0.71 and 0.68 of it) ...
    assert kd_best > 0.6 * kd_last
    # ... and the tuner's kd (8 % steps) is within one of its steps of it, with the damping
    # the scan finds to a twentieth of the improvement
    assert kd_best / 1.09 < kd < kd_best * 1.09 and kd <= kd_last
    assert zeta_in == pytest.approx(best, abs=0.05 * (best - zeta_r))
