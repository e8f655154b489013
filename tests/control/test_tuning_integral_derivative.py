"""Below a lightly damped resonance (1 rad/s, zeta 0.02) with the crossover held under it,
the plant has more phase than the margin needs: the damping-first design drops kp and is
integral plus derivative, named so in its explanation, crossing over where asked, |C G| = 1
with C = ki / jw + kd jw / (t_f jw + 1) written out here (and the zero-order hold's
half-sample delay)."""

from __future__ import annotations

import cmath

import control
import pytest

from petrel_ctrl.control.tuning import LoopTarget, tune_pid


@pytest.mark.parametrize("max_crossover", [0.3, 0.5])
def test_below_the_resonance_the_design_is_integral_plus_derivative(max_crossover):
    h = 0.1
    loop = tune_pid(control.tf([1.0], [1.0, 0.04, 1.0]), LoopTarget(max_crossover=max_crossover, min_damping=0.3), h=h)
    g = loop.gains
    assert g.kp == 0.0 and g.ki > 0 and g.kd > 0
    assert loop.explanation.startswith("I + D (kp = 0) with the derivative chosen first for damping")
    wc = loop.crossover
    assert wc == pytest.approx(max_crossover, rel=1e-9)
    jw = 1j * wc
    C = g.ki / jw + g.kd * jw / (g.t_f * jw + 1)
    L = C / (jw**2 + 0.04 * jw + 1.0) * cmath.exp(-jw * h / 2)
    assert abs(L) == pytest.approx(1.0, rel=1e-6)
