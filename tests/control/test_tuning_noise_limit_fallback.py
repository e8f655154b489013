"""A PID target with a noise limit settles for its PI when the PID's derivative is what
breaks the limit, before it filters the measurement or lowers the crossover."""

from __future__ import annotations

import cmath
import math

import control
import pytest

from petrel_ctrl.control.tuning import LoopTarget, noise_gain, tune_pid

G = control.tf([1], [1, 1, 0])  # 1 / (s (s + 1)): an attitude-like plant
H = 0.1


def _L(g, w):
    """C(jw) G(jw) of a PI, written out: kp + ki / (j w) over j w (j w + 1)."""
    s = 1j * w
    return (g.kp + g.ki / s) / (s * (s + 1))


def test_the_pi_is_taken_at_the_cap_when_only_the_derivative_breaks_the_limit():
    cap = 0.4
    pid = tune_pid(G, LoopTarget(max_crossover=cap), h=H)
    assert pid.gains.kd > 0 and pid.crossover == pytest.approx(cap)  # unlimited: a PID at the cap
    # the PI alone at the cap is a proportional gain to the noise (kp); the PID's derivative
    # more than doubles it
    limit = 0.6
    assert noise_gain(pid.gains, cap, H) > 2 * limit
    noisy = tune_pid(G, LoopTarget(max_crossover=cap, max_noise_gain=limit), h=H)
    g = noisy.gains
    assert g.kd == 0.0 and g.t_y == 0.0 and g.ki > 0
    assert noisy.crossover == pytest.approx(cap)
    assert noisy.noise_gain == pytest.approx(g.kp, rel=1e-12) and g.kp <= limit
    # the PI is designed at the cap: |C G| = 1 there, and 60 deg of phase margin with the
    # ZOH's half-sample delay
    L = _L(g, cap)
    assert abs(L) == pytest.approx(1.0, rel=1e-9)
    pm = 180.0 + math.degrees(cmath.phase(L * cmath.exp(-1j * cap * H / 2)))
    assert pm == pytest.approx(60.0, abs=1e-6)


@pytest.mark.parametrize("structure", ["PD", "P"])
@pytest.mark.parametrize("limit", [0.3, 0.5, 1.0])
def test_a_target_without_an_integral_never_falls_back_to_one(structure, limit):
    loop = tune_pid(G, LoopTarget(max_crossover=1.0, structure=structure, max_noise_gain=limit), h=H)
    g = loop.gains
    assert g.ki == 0.0 and (structure == "PD" or g.kd == 0.0)
    assert noise_gain(g, loop.crossover, H) <= limit
