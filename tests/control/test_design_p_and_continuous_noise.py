"""Two corners of the crossover-exact search: a P controller is refused where the plant's
phase is more than 5 deg from the margin's (a P adds no phase), and a continuous (h = 0)
design under a noise limit takes the measurement low-pass it needs, its noise gain checked
by an independent quadrature of the filtered PD's |C(j w)|^2 over the band the tuner
states (wc / 10 to 1e3 wc)."""

from __future__ import annotations

import math

import control
import pytest
import scipy.integrate

from petrel_ctrl.control.tuning import LoopTarget, tune_pid
from petrel_ctrl.control.tuning.design import _design


@pytest.mark.parametrize("off_deg, is_p", [(4.0, True), (-4.0, True), (6.0, False), (-6.0, False)])
def test_a_p_needs_the_plant_within_5_deg_of_the_margins_phase(off_deg, is_p):
    a = math.radians(-180.0 + 60.0 + off_deg)
    Gd = 0.5 * complex(math.cos(a), math.sin(a))
    g = _design(Gd, 1.0, LoopTarget(structure="P"))
    if is_p:
        assert g is not None and g.kp == pytest.approx(2.0, rel=1e-12) and g.ki == g.kd == 0.0
    else:
        assert g is None


def test_a_continuous_noise_limited_pid_takes_the_low_pass_it_needs():
    G = control.tf([1.0], [1.0, 1.0, 0.0])
    free = tune_pid(G, LoopTarget(max_crossover=2.0), h=0.0)
    loop = tune_pid(G, LoopTarget(max_crossover=2.0, max_noise_gain=2.0), h=0.0)
    g, wc = loop.gains, loop.crossover
    assert g.t_y > 0 and free.gains.t_y == 0.0

    def c2(w):
        s = 1j * w
        return abs((g.kp + g.kd * s / (g.t_f * s + 1)) / (g.t_y * s + 1)) ** 2

    w_hi = 1e3 * wc
    # the band split at the corners, where |C|^2 turns
    pts = sorted({wc / 10, 1 / g.t_f, 1 / g.t_y, 10 / g.t_y, w_hi})
    total = sum(scipy.integrate.quad(c2, lo, hi, limit=200)[0] for lo, hi in zip(pts[:-1], pts[1:]))
    rms = math.sqrt(total / w_hi)
    assert rms == pytest.approx(loop.noise_gain, rel=1e-3)
    assert rms <= 2.0
    assert free.noise_gain > 2.0  # the unfiltered design breaks the limit
