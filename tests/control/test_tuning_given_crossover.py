"""A PID tuned at a given crossover says so, and a design whose gain margin equals the
target exactly is accepted (the margin is a closed bound: '>=')."""

from __future__ import annotations

import dataclasses

import control
import pytest

from petrel_ctrl.control.tuning import LoopTarget, tune_pid

G = control.tf([1.0], [1.0, 1.0, 0.0])  # 1 / (s (s + 1))


def test_the_explanation_says_the_crossover_was_given():
    loop = tune_pid(G, LoopTarget(crossover=0.3), h=0.1)
    assert loop.crossover == pytest.approx(0.3)
    assert "at crossover 0.3 rad/s (given);" in loop.explanation


def test_a_gain_margin_met_exactly_is_accepted():
    target = LoopTarget(crossover=0.5)
    first = tune_pid(G, target, h=0.1)
    gm_db = first.margins.gain_margin_db
    assert 6.0 < gm_db < 60.0
    again = tune_pid(G, dataclasses.replace(target, gain_margin_db=gm_db), h=0.1)
    assert again.gains == first.gains
