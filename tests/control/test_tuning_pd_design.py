"""The crossover design of a PD (tuning.design._design): it exists only where the plant
needs phase lead at the crossover.  Where the margin asks for lag (the plant has more phase
than it needs), a PD would need a negative derivative gain, and there is no design; where it
asks for lead, |C G| = 1 and arg C G = -180 + PM at the crossover, C evaluated here from
its own formula kp + kd jw / (t_f jw + 1)."""

from __future__ import annotations

import cmath
import math

import pytest

from petrel_ctrl.control.tuning.design import _design
from petrel_ctrl.control.tuning.loop import LoopTarget


@pytest.mark.parametrize("plant_phase_deg", [-100.0, -90.0, -60.0])
def test_no_pd_where_the_margin_asks_for_lag(plant_phase_deg):
    # PM 60: the controller must give -120 - plant phase = -20, -30, -60 deg (a lag)
    Gd = 2.0 * cmath.exp(1j * math.radians(plant_phase_deg))
    assert _design(Gd, 1.0, LoopTarget(structure="PD")) is None


@pytest.mark.parametrize("plant_phase_deg, wc", [(-150.0, 1.0), (-170.0, 0.3)])
def test_a_pd_where_lead_is_needed_meets_the_margin(plant_phase_deg, wc):
    Gd = 2.0 * cmath.exp(1j * math.radians(plant_phase_deg))
    g = _design(Gd, wc, LoopTarget(structure="PD", derivative_filter=10.0))
    assert g is not None and g.kp > 0 and g.kd > 0 and g.ki == 0.0
    assert g.t_f == pytest.approx(g.kd / g.kp / 10.0, rel=1e-12)
    jw = 1j * wc
    L = (g.kp + g.kd * jw / (g.t_f * jw + 1)) * Gd
    assert abs(L) == pytest.approx(1.0, rel=1e-6)
    assert math.degrees(cmath.phase(L)) == pytest.approx(-120.0, abs=1e-4)
