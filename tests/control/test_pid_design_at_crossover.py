"""The PID design at one crossover: which structure a needed controller phase takes, and
|C G| = 1 with arg C G = -180 deg + PM, checked from the gains' own transfer function."""

from __future__ import annotations

import cmath
import math

import numpy as np
import pytest

from petrel_ctrl.control.tuning.design import _design
from petrel_ctrl.control.tuning.loop import LoopTarget

WC = 0.4  # rad/s


def _plant_for(controller_phase_deg: float, pm_deg: float = 60.0, gain: float = 0.5) -> complex:
    """G(j wc) that needs the controller phase given (phi = -180 + PM - arg G)."""
    return gain * cmath.exp(1j * math.radians(-180.0 + pm_deg - controller_phase_deg))


def _C(g, w):
    """The controller's frequency response from its gains, written out: kp + ki/s + kd s/(t_f s + 1)."""
    s = 1j * w
    return g.kp + g.ki / s + g.kd * s / (g.t_f * s + 1)


@pytest.mark.parametrize("phi_deg", [-10.0, -5.0, 0.0, 5.0, 40.0])
def test_a_pid_where_the_phase_needs_it_has_its_integral_zero_at_wc_over_a(phi_deg):
    # with a = 5 the PI branch takes phases below -atan(1/5) = -11.3 deg; above, a PID
    target = LoopTarget(structure="PID", integral_ratio=5.0)
    G = _plant_for(phi_deg)
    g = _design(G, WC, target)
    assert g is not None
    assert g.kd > 0 and g.ki == pytest.approx(g.kp * WC / 5.0, rel=1e-12)
    L = _C(g, WC) * G
    assert abs(L) == pytest.approx(1.0, abs=1e-6)
    assert math.degrees(cmath.phase(L)) == pytest.approx(-120.0, abs=1e-4)


@pytest.mark.parametrize("phi_deg", [-12.0, -30.0, -80.0])
def test_below_minus_atan_one_over_a_it_is_a_pi(phi_deg):
    target = LoopTarget(structure="PID", integral_ratio=5.0)
    G = _plant_for(phi_deg)
    g = _design(G, WC, target)
    assert g is not None and g.kd == 0.0 and g.kp > 0
    # PI phase -atan(ki / (kp wc)) = phi
    assert -math.degrees(math.atan(g.ki / (g.kp * WC))) == pytest.approx(phi_deg, abs=1e-9)
    L = _C(g, WC) * G
    assert abs(L) == pytest.approx(1.0, abs=1e-9)
    assert math.degrees(cmath.phase(L)) == pytest.approx(-120.0, abs=1e-6)


@pytest.mark.parametrize("pm_deg, n_filter", [(45.0, 10.0), (60.0, 10.0), (60.0, 5.0), (70.0, 20.0)])
def test_every_needed_phase_the_pid_branch_takes_gets_a_pid(pm_deg, n_filter):
    # from -atan(1/a) up to 35 deg of lead (a filtered derivative's lead is bounded) a PID
    # meets the crossover; fsolve started next to the
    # root used to flag "not making good progress" at some phases (-4.3 deg at PM 60, N 10)
    # and the design was refused
    target = LoopTarget(structure="PID", integral_ratio=5.0, derivative_filter=n_filter, phase_margin_deg=pm_deg)
    lo = -math.degrees(math.atan(1 / 5.0))
    for phi_deg in np.linspace(lo + 1e-6, 35.0, 400):
        G = _plant_for(phi_deg, pm_deg)
        g = _design(G, WC, target)
        assert g is not None, phi_deg
        L = _C(g, WC) * G
        assert abs(L) == pytest.approx(1.0, abs=1e-6)
        assert math.degrees(cmath.phase(L)) == pytest.approx(-180.0 + pm_deg, abs=1e-4)
