"""The crossover-exact design on plant responses whose phase is known exactly: where the
plant already has the margin's phase a PD is a pure proportional gain 1 / |G| (kd = 0 is a
design, not a refusal); with a lead to supply, the PD meets |C G| = 1 and the margin's phase
at the crossover, checked against the filtered derivative written out; and a tuned loop's
explanation states the half-sample delay it designed for.  A filtered PD's lead is
bounded: beyond asin(N / (N + 2)) there is no design."""

from __future__ import annotations

import cmath
import math

import control
import pytest

from petrel_ctrl.control.tuning import LoopTarget, tune_pid
from petrel_ctrl.control.tuning.design import _design


def _exact_phase_response(magnitude, phase_margin_deg):
    """G(j wc) with arg exactly -180 + PM in doubles (checked), and |G| = magnitude."""
    a = math.radians(-180.0 + phase_margin_deg)
    Gd = magnitude * complex(math.cos(a), math.sin(a))
    assert cmath.phase(Gd) == a
    return Gd


@pytest.mark.parametrize("pm", [25, 45, 60])
def test_a_pd_where_the_plant_has_the_margins_phase_is_a_pure_gain(pm):
    Gd = _exact_phase_response(0.5, pm)
    g = _design(Gd, 2.0, LoopTarget(structure="PD", phase_margin_deg=pm))
    assert g is not None
    assert g.kp == pytest.approx(2.0, rel=1e-12)
    assert g.kd == 0.0 and g.ki == 0.0


@pytest.mark.parametrize("lead_deg", [10.0, 30.0, 50.0])
def test_a_pd_supplies_the_lead_the_margin_needs(lead_deg):
    wc, pm, N = 1.5, 50.0, 8.0
    a = math.radians(-180.0 + pm - lead_deg)
    Gd = 0.25 * complex(math.cos(a), math.sin(a))
    g = _design(Gd, wc, LoopTarget(structure="PD", phase_margin_deg=pm, derivative_filter=N))
    assert g is not None and g.kd > 0 and g.ki == 0.0
    assert g.t_f == pytest.approx(g.kd / g.kp / N, rel=1e-9)
    s = 1j * wc
    L = (g.kp + g.kd * s / (g.t_f * s + 1)) * Gd
    assert abs(L) == pytest.approx(1.0, abs=1e-6)
    assert math.degrees(cmath.phase(L)) == pytest.approx(-180.0 + pm, abs=1e-4)


def test_no_pd_supplies_more_lead_than_its_filtered_derivative_has():
    # kp (1 + Td s / (Td/N s + 1)) is a lead of ratio N + 1: at most asin(N / (N + 2)) of
    # phase, 53.13 deg for N = 8
    N = 8.0
    max_lead = math.degrees(math.asin(N / (N + 2)))
    a = math.radians(-180.0 + 50.0 - (max_lead + 2.0))
    Gd = 0.25 * complex(math.cos(a), math.sin(a))
    assert _design(Gd, 1.5, LoopTarget(structure="PD", phase_margin_deg=50.0, derivative_filter=N)) is None


def test_the_explanation_states_the_half_sample_delay():
    loop = tune_pid(control.tf([1.0], [1.0, 1.0]), LoopTarget(structure="PI"), h=0.5)
    assert "incl. the ZOH delay h/2 = 0.25 s" in loop.explanation
