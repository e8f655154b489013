"""One frequency response for a screen's phase and disk margins: checked against closed
forms and against the transfer function evaluated directly (no state space)."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

from petrel_ctrl.errors import InputError
from petrel_ctrl.loops.sensitivity import phase_and_disk_margins


def _direct(num, den, w, dt=0.0):
    """L on the grid from the polynomials themselves."""
    x = np.exp(1j * w * dt) if dt else 1j * w
    return np.polyval(num, x) / np.polyval(den, x)


@pytest.mark.parametrize("k", [0.5, 1.0, 4.0])
def test_integrator_and_lag_against_the_closed_form(k):
    # L = k / (s (s + 1)): |L| = 1 at w^2 = (sqrt(1 + 4 k^2) - 1) / 2, PM = 90 deg - atan(w_c)
    loop = control.ss(control.tf([k], [1.0, 1.0, 0.0]))
    w = np.geomspace(1e-3, 1e3, 3000)
    pm, dm = phase_and_disk_margins(loop, w)
    wc = math.sqrt((math.sqrt(1 + 4 * k * k) - 1) / 2)
    assert pm == pytest.approx(90.0 - math.degrees(math.atan(wc)), abs=1e-8)
    L = _direct([k], [1.0, 1.0, 0.0], w)
    assert dm == pytest.approx(float(np.min(2 * np.abs(1 + L) / np.abs(1 - L))), rel=1e-9)


def test_discrete_loop_against_the_polynomials():
    # a sampled double lag with gain: the margins on the unit circle
    h = 0.5
    num, den = [0.3, 0.1], [1.0, -1.2, 0.4]
    loop = control.ss(control.tf(num, den, h))
    w = np.geomspace(1e-3, math.pi / h, 2000)
    pm, dm = phase_and_disk_margins(loop, w)
    L = _direct(num, den, w, h)
    assert dm == pytest.approx(float(np.min(2 * np.abs(1 + L) / np.abs(1 - L))), rel=1e-9)
    # the phase margin at the gain crossover, found here on a 20x finer grid of the polynomials
    wf = np.geomspace(1e-3, math.pi / h, 40000)
    Lf = _direct(num, den, wf, h)
    i = int(np.argmin(np.abs(np.abs(Lf) - 1.0)))
    assert abs(abs(Lf[i]) - 1.0) < 1e-3
    assert pm == pytest.approx(np.remainder(np.degrees(np.angle(Lf[i])), 360.0) - 180.0, abs=0.05)


def test_no_crossover_is_an_infinite_phase_margin():
    loop = control.ss(control.tf([0.2], [1.0, 1.0]))  # |L| < 1 everywhere
    pm, dm = phase_and_disk_margins(loop, np.geomspace(1e-3, 1e3, 500))
    assert pm == math.inf
    # L = 0.2 / (1 + j w): alpha(w) = 2 sqrt(1.44 + w^2) / sqrt(0.64 + w^2), falling with w
    # from 3 at w = 0 towards 2: the smallest at the grid's top, 1e3 rad/s
    assert dm == pytest.approx(2 * math.sqrt(1.44 + 1e6) / math.sqrt(0.64 + 1e6), rel=1e-9)


def test_a_mimo_loop_is_refused_by_name():
    with pytest.raises(InputError, match="phase_and_disk_margins: a SISO loop"):
        phase_and_disk_margins(control.ss(np.eye(2) * -1.0, np.eye(2), np.eye(2), np.zeros((2, 2))),
                               np.geomspace(1e-2, 1e2, 10))
