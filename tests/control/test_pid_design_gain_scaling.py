"""The exact-crossover PID design is invariant to the plant's scale: a plant k times
larger at the crossover gets the gains divided by k (the same filter time), for k from
1e-6 to 1e6, and each design meets |C G| = 1 at the phase the margin needs, checked by
evaluating the controller's own transfer function at j wc."""

from __future__ import annotations

import cmath
import math

import numpy as np
import pytest

from petrel_ctrl.control.tuning import LoopTarget
from petrel_ctrl.control.tuning.design import _design
from petrel_ctrl.control.tuning.loop import pid_tf

# plant phases at the crossover for which the PID branch (phase lead up to 80 deg, and
# the lag of the integral) is needed at PM 60 deg: controller phases -5 to +40 deg (the
# filtered derivative, N = 10, leads by at most 55 deg)
PLANT_PHASES_DEG = [-115.0, -130.0, -150.0, -160.0]


@pytest.mark.parametrize("wc", [0.05, 0.6, 4.0])
@pytest.mark.parametrize("plant_phase_deg", PLANT_PHASES_DEG)
def test_gains_scale_inversely_with_the_plant(wc, plant_phase_deg):
    target = LoopTarget()
    Gd = cmath.rect(1.0, math.radians(plant_phase_deg))
    g1 = _design(Gd, wc, target)
    assert g1 is not None and g1.kd > 0
    for k in 10.0 ** np.arange(-6, 7, 2):
        g = _design(k * Gd, wc, target)
        assert g is not None, f"no design for the plant scaled by {k:g}"
        np.testing.assert_allclose([g.kp * k, g.ki * k, g.kd * k], [g1.kp, g1.ki, g1.kd], rtol=1e-9)
        assert g.t_f == pytest.approx(g1.t_f, rel=1e-9)
        L = complex(pid_tf(g)(1j * wc)) * k * Gd
        assert abs(L) == pytest.approx(1.0, rel=1e-6)
        assert math.degrees(cmath.phase(L)) == pytest.approx(-180.0 + target.phase_margin_deg, abs=1e-4)
