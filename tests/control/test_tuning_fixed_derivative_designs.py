"""The tuner's designs around a derivative chosen first (for damping), against the crossover
conditions written out: C(jw) = kp + ki / (jw) + kd jw / (t_f jw + 1) with |C G| = 1 at the
crossover, and arg C G = -180 + PM where kp and ki are both free; a PI target never gets a
derivative; a damping-first PID says how it met the margin."""

from __future__ import annotations

import cmath
import math

import control
import pytest

from petrel_ctrl.control.tuning import LoopTarget, tune_pid
from petrel_ctrl.control.tuning.design import _design_fixed_d
from petrel_ctrl.errors import TuningError


def _C(g, w):
    s = 1j * w
    return g.kp + g.ki / s + g.kd * s / (g.t_f * s + 1)


def test_kp_and_ki_meet_magnitude_and_phase_at_the_crossover():
    Gd, wc, kd, t_f = 0.5 * cmath.exp(-1j * math.radians(100.0)), 1.0, 0.2, 0.05  # 20 deg of lag to add
    (g,) = _design_fixed_d(Gd, wc, LoopTarget(phase_margin_deg=60.0), kd, t_f)
    assert g.kp > 0 and g.ki > 0 and (g.kd, g.t_f) == (kd, t_f)
    L = _C(g, wc) * Gd
    assert abs(L) == pytest.approx(1.0, rel=1e-12)
    assert math.degrees(cmath.phase(L)) == pytest.approx(-120.0, abs=1e-9)


def test_without_room_for_kp_the_integral_alone_meets_the_magnitude():
    # the plant has more phase than 60 deg of margin needs: kp would be negative
    Gd, wc, kd, t_f = 2.0 * cmath.exp(-0.5j), 1.0, 1.0, 0.05
    designs = _design_fixed_d(Gd, wc, LoopTarget(phase_margin_deg=60.0), kd, t_f)
    assert len(designs) == 2
    for g in designs:
        assert g.kp == 0.0 and g.ki > 0 and (g.kd, g.t_f) == (kd, t_f)
        assert abs(_C(g, wc) * Gd) == pytest.approx(1.0, rel=1e-12)


def test_a_tangent_magnitude_circle_gives_the_double_root():
    # D(j1) = 1j / (1 + 1j) = 0.5 + 0.5j exactly and |G| = 2: |ki / j + D| = 1/2 touches once
    Gd = 2.0 * cmath.exp(-0.3j)
    designs = _design_fixed_d(Gd, 1.0, LoopTarget(phase_margin_deg=60.0), 1.0, 1.0)
    assert [g.ki for g in designs] == [pytest.approx(0.5, abs=1e-12)] * 2
    assert all(g.kp == 0.0 for g in designs)


def test_a_pi_target_never_gets_a_derivative():
    P = control.tf([1.0], [1.0, 0.04, 1.0])  # a pendulum at zeta = 0.02: PI cannot damp it
    with pytest.raises(TuningError, match="no PI controller"):
        tune_pid(P, LoopTarget(structure="PI", max_crossover=0.15, min_damping=0.3), h=0.5)


def test_a_damping_first_pid_meets_the_margin_with_kp_and_ki():
    P = control.tf([1.0], [1.0, 0.04, 1.0])
    h = 0.1
    loop = tune_pid(P, LoopTarget(max_crossover=2.0, min_damping=0.3), h=h)
    g = loop.gains
    assert g.kp > 0 and g.kd > 0 and "derivative chosen first for damping" in loop.explanation
    assert "then kp and ki meet PM at the crossover" in loop.explanation
    wc = loop.crossover
    Gjw = 1.0 / ((1j * wc) ** 2 + 0.04j * wc + 1.0)
    L = _C(g, wc) * Gjw * cmath.exp(-1j * wc * h / 2)  # the ZOH's half-sample delay
    assert abs(L) == pytest.approx(1.0, rel=1e-9)
    assert 180.0 + math.degrees(cmath.phase(L)) == pytest.approx(60.0, abs=1e-6)
