"""Frequency responses and margins of the closed loops (loops.frequency, loops.margins):
shapes, the unit circle's round-off, phase and disk margins."""

from __future__ import annotations

import cmath
import math

import control
import numpy as np
import pytest

from petrel_ctrl.analysis.channels import frequency_response
from petrel_ctrl.analysis.modal import modes
from petrel_ctrl.errors import InputError
from petrel_ctrl.loops.sensitivity import phase_and_disk_margins


# --- test_frequency_response_shapes -----------------------------------------------
# frequency_response returns one value per frequency, continuous or discrete, for a scalar
# frequency too, and a discrete model's equals its z-transform evaluated on the unit circle.

@pytest.mark.parametrize("omega", [0.3, [0.3], np.array([0.1, 0.3, 1.0])])
def test_one_value_per_frequency(omega):
    G = control.tf([1.0], [2.0, 1.0])
    Gd = control.tf([0.2], [1.0, -0.8], 0.5)
    n = np.size(omega)
    for sys in (G, Gd):
        r = frequency_response(sys, omega)
        assert r.shape == (n,)
    w = np.atleast_1d(omega).astype(float)
    np.testing.assert_allclose(frequency_response(Gd, omega), [0.2 / (cmath.exp(0.5j * x) - 0.8) for x in w],
                               rtol=1e-12)
    np.testing.assert_allclose(frequency_response(G, omega), [1.0 / (2j * x + 1.0) for x in w], rtol=1e-12)


# --- test_discrete_unit_circle_roundoff -------------------------------------------
# A discrete mode on the unit circle is judged by |z|, not by the sign of its continuous
# equivalent: ln|z| can round to just below 0 (-1e-17) where |z| rounds to exactly 1, and
# the label must then agree with the z-plane verdict.

def test_a_rotation_on_the_unit_circle_is_judged_in_the_z_plane():
    disagree = 0  # rotations whose |z| is 1.0 exactly while Re ln z rounds below zero
    for theta in np.linspace(0.1, 3.0, 60):
        c, s = np.cos(theta), np.sin(theta)
        A = np.array([[c, -s], [s, c]])  # z = c +- i s, |z| = 1 up to round-off
        sys = control.ss(A, np.zeros((2, 1)), np.eye(2), np.zeros((2, 1)), 0.5,
                         states=["theta", "q"])
        (m,) = modes(sys)
        on_circle = not abs(m.z) < 1.0
        assert m.stable == (not on_circle)
        assert m.label.startswith("UNSTABLE ") == on_circle, (theta, m.z, m.label)
        if on_circle and m.eigenvalue.real < 0.0:
            disagree += 1
    # the case the test is about must occur (21 of these 60 rotations on numpy's LAPACK)
    assert disagree > 0


# --- test_phase_and_disk_margins --------------------------------------------------
# One frequency response for a screen's phase and disk margins: checked against closed
# forms and against the transfer function evaluated directly (no state space).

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
