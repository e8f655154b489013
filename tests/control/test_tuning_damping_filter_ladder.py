"""The damping-first PID makes its derivative filter lighter in steps (the target's corner,
then 2x and 4x it) only as far as the damping needs: on a lightly damped pendulum sampled
slowly the target's own corner adds too much lag and the tuner takes the next rung, and the
design is the one a target asking for that corner gets at once."""

from __future__ import annotations

import control
import pytest

from petrel_ctrl.control.tuning import LoopTarget, tune_pid

# a pendulum at w_r = 1 rad/s, zeta = 0.05, under a 0.5 s sample: the filter corner is
# derivative_filter * w_r, so t_f = 1 / (N * rung) with rung 1, 2 or 4
P = control.tf([1.0], [1.0, 0.1, 1.0])
H = 0.5


@pytest.mark.parametrize("filter_, max_crossover, rung", [(5.0, 2.0, 2), (2.0, 4.0, 4)])
def test_the_filter_is_lightened_to_the_rung_the_damping_needs(filter_, max_crossover, rung):
    loop = tune_pid(P, LoopTarget(max_crossover=max_crossover, min_damping=0.4, derivative_filter=filter_), h=H)
    g = loop.gains
    assert g.kp > 0 and g.kd > 0
    assert g.t_f == pytest.approx(1.0 / (filter_ * rung), rel=1e-12)
    assert loop.explanation.startswith("PID with the derivative chosen first for damping, at crossover ")
    # the same corner asked for directly is found on the first rung: the same design
    direct = tune_pid(P, LoopTarget(max_crossover=max_crossover, min_damping=0.4,
                                    derivative_filter=filter_ * rung), h=H)
    assert direct.gains == g
