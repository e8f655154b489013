"""A tuned loop's summary lists its closed-loop poles (one of each conjugate pair), the
slowest and the least damping, as python-control finds them for the loop closed afresh."""

from __future__ import annotations

import control
import pytest

from petrel_ctrl.control.tuning import LoopTarget, tune_pid


def test_the_summary_poles_are_the_closed_loops():
    P = control.tf([1.0], [1.0, 0.1, 1.0])  # a lightly damped pendulum
    loop = tune_pid(P, LoopTarget(max_crossover=2.0, min_damping=0.4, derivative_filter=5.0), h=0.5)
    s = loop.summary()
    poles = control.feedback(loop.loop, 1).poles()
    upper = sorted((p for p in poles if p.imag >= -1e-12), key=lambda p: (p.real, p.imag))
    assert len(s["poles"]) == len(upper) > 2
    for got, want in zip(sorted(s["poles"], key=lambda d: (d["re"], d["im"])), upper):
        assert set(got) == {"re", "im"}
        assert got["re"] == pytest.approx(want.real, abs=1e-6) and got["im"] == pytest.approx(want.imag, abs=1e-6)
    assert s["slowest_pole"] == pytest.approx(max(p.real for p in poles), abs=1e-6)
    osc = [p for p in poles if p.imag > 1e-9]
    assert s["least_damping"] == pytest.approx(min(-p.real / abs(p) for p in osc), abs=1e-6)
