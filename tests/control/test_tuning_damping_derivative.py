"""The PID tuner's damping derivative on a lightly damped second-order plant (closed-form
mode), and its failure message counting the designs it checked."""

from __future__ import annotations

import re

import control
import pytest

from petrel_ctrl.control.tuning import design
from petrel_ctrl.control.tuning.loop import LoopTarget
from petrel_ctrl.errors import TuningError

WN, ZETA = 0.5, 0.05


def _plant():
    return control.tf([WN**2], [1.0, 2 * ZETA * WN, WN**2])


def test_the_filter_corner_is_a_multiple_of_the_mode_frequency():
    out = design._damping_derivative(_plant(), 0.0, LoopTarget(derivative_filter=10.0))
    assert out is not None
    kd, t_f, zeta_plant, w_plant, zeta_damped = out
    assert w_plant == pytest.approx(WN, rel=1e-9) and zeta_plant == pytest.approx(ZETA, rel=1e-9)
    # corner 10 w_r = 5 rad/s: t_f = 0.2 s
    assert t_f == pytest.approx(1.0 / (10.0 * WN), rel=1e-12)
    assert kd > 0 and zeta_damped > ZETA


def test_the_failure_message_counts_every_design_checked(monkeypatch):
    check, calls = design._check, []

    def counting(*args, **kwargs):
        calls.append(args)
        return check(*args, **kwargs)

    monkeypatch.setattr(design, "_check", counting)
    # a closed-loop damping floor of 0.95 with an 88 deg phase margin: no PID on this plant
    # meets both, with or without the damping derivative
    with pytest.raises(TuningError) as err:
        design.tune_pid(_plant(), LoopTarget(min_damping=0.95, phase_margin_deg=88.0), h=0.1)
    m = re.search(r"\((\d+) feasible designs checked, with and without a derivative", str(err.value))
    assert m is not None, str(err.value)
    assert int(m.group(1)) == len(calls) > 80
