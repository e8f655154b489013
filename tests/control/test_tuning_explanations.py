"""What a tuned loop or a tuning failure says about itself: the structure it took (a PID
that kept its derivative, the PI fallback of a noise-limited target), and how many designs
a failure checked, with no trailing decoration."""

from __future__ import annotations

import re

import control
import pytest

from petrel_ctrl.control.tuning import LoopTarget, tune_pid
from petrel_ctrl.control.tuning.design import PM_TOLERANCE_DEG
from petrel_ctrl.errors import TuningError

G = control.tf([1.0], [1.0, 1.0, 0.0])  # 1 / (s (s + 1))


def test_the_structure_taken_opens_the_explanation():
    pid = tune_pid(G, LoopTarget(max_crossover=0.4), h=0.1)
    assert pid.gains.kd > 0 and pid.gains.ki > 0 and pid.explanation.startswith("PID at crossover 0.4 rad/s")
    pi = tune_pid(G, LoopTarget(max_crossover=0.4, max_noise_gain=0.6), h=0.1)
    assert pi.gains.kd == 0 and pi.gains.ki > 0 and pi.explanation.startswith("PI at crossover 0.4 rad/s")


def test_a_failure_counts_the_designs_it_checked():
    P = control.tf([1.0], [1.0, 0.04, 1.0])  # a pendulum at zeta = 0.02 no PI can damp
    with pytest.raises(TuningError) as err:
        tune_pid(P, LoopTarget(structure="PI", max_crossover=0.15, min_damping=0.3), h=0.5)
    msg = str(err.value)
    assert re.search(r"; tried crossovers from 0\.15 down to 1e-4 rad/s \(\d+ feasible designs checked\)$", msg), msg


def test_a_non_minimal_transfer_function_is_reduced_and_says_so():
    """ss2tf of a plant with states the channel does not see keeps their poles cancelled by
    zeros: tune_pid reduces it, designs what it designs on the minimal form, and says so;
    a minimal plant is designed on as given."""
    G = control.tf([1.0], [1.0, 1.0, 0.0]) * control.tf([1.0], [1.0, 0.5])  # an integrating plant
    extra = control.tf([1.0, 0.3], [1.0, 0.3]) * control.tf([1.0, 0.0], [1.0, 0.0])  # a lag and an integrator cancelled
    G_big = control.tf(G * extra)
    assert len(G_big.poles()) == 5
    small, big = tune_pid(G, h=0.1, name="minimal"), tune_pid(G_big, h=0.1, name="padded")
    assert big.crossover == pytest.approx(small.crossover, rel=1e-9)
    for k in ("kp", "ki", "kd"):
        assert getattr(big.gains, k) == pytest.approx(getattr(small.gains, k), rel=1e-6)
    assert "reduced to order 3 (2 cancelling pole-zero pair(s))" in big.explanation
    assert "reduced" not in small.explanation


def test_the_explanation_states_the_phase_margin_as_checked():
    """The search accepts a PM down to PM_TOLERANCE_DEG under the target: the explanation
    says that bound, not the target, and the achieved margin meets it."""
    t = tune_pid(G, LoopTarget(max_crossover=0.4), h=0.1, name="pitch")
    bound = LoopTarget().phase_margin_deg - PM_TOLERANCE_DEG
    assert f"meeting PM >= {bound:g} deg (the 60 deg target less {PM_TOLERANCE_DEG:g} deg)" in t.explanation
    assert t.margins.phase_margin >= bound
