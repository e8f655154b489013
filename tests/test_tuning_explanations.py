"""What a tuned loop or a tuning failure says about itself: the structure it took (a PID
that kept its derivative, the PI fallback of a noise-limited target), and how many designs
a failure checked, with no trailing decoration."""

from __future__ import annotations

import re

import control
import pytest

from petrel_ctrl.control.tuning import LoopTarget, tune_pid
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
