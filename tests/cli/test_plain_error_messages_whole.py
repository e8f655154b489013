"""The fixed (non-formatted) refusals, compared whole: a user reads the whole sentence, so a
test that matches only a fragment of it would not see the rest go wrong."""

from __future__ import annotations

import dataclasses

import control
import numpy as np
import pytest

from petrel_ctrl import trim
from petrel_ctrl.analysis.modal import modes
from petrel_ctrl.errors import InputError, ScenarioError, TrimError
from petrel_ctrl.scenario import load_scenario

CASES = [
    (lambda v: trim.trim_cruise(v, 1.0, n=10.0),
     "cruise trim: give exactly one of speed [m/s] or n [rev/s]"),
    (lambda v: trim.trim_cruise(v),
     "cruise trim: give exactly one of speed [m/s] or n [rev/s]"),
    (lambda v: trim.trim_glide(v, -0.5, 0.4, m0=0.3),
     "glide trim: give exactly one of speed [m/s] or m0 [kg]"),
    (lambda v: trim.trim_glide(v, -0.5),
     "glide trim: give exactly one of speed [m/s] or m0 [kg]"),
    (lambda v: trim.equilibrium(v, {}),
     "equilibrium: with n = 0 and m0 = 0 there is no steady motion to trim "
     "(the vehicle comes to rest); give n > 0 or m0 != 0"),
    (lambda v: trim.trim_turn(v, n=13.3),
     "turn trim: give exactly one of delta_v [rad] or radius [m]"),
    (lambda v: trim.trim_turn(v, n=13.3, delta_v=0.3, radius=30.0),
     "turn trim: give exactly one of delta_v [rad] or radius [m]"),
    (lambda v: trim.trim_spiral(v, m0=0.0, lp=0.01, gamma_r=0.3),
     "spiral trim: m0 = 0: a glide spiral needs net buoyancy (m0 != 0)"),
    (lambda v: trim.trim_spiral(v, m0=0.5, lp=0.01),
     "spiral trim: give exactly one of gamma_r [rad] or radius [m]"),
    (lambda v: trim.trim_spiral(v, m0=0.5, lp=0.01, gamma_r=0.3, radius=300.0),
     "spiral trim: give exactly one of gamma_r [rad] or radius [m]"),
]


@pytest.mark.parametrize("call, message", CASES)
def test_a_trim_refusal_is_the_whole_sentence(r1, call, message):
    with pytest.raises(TrimError) as err:
        call(r1)
    assert str(err.value) == message


def test_an_unspecified_sample_time_is_refused_in_full():
    sys = control.ss(-np.eye(2), np.zeros((2, 1)), np.eye(2), np.zeros((2, 1)), True,
                     states=["q", "theta"])
    with pytest.raises(InputError) as err:
        modes(sys)
    assert str(err.value) == ("the model is discrete with an unspecified sample time (dt=True); "
                              "give its sample time [s]")


def test_a_cruise_without_its_initial_speed_is_refused_in_full():
    sc = load_scenario("cruise_depth_step")
    with pytest.raises(ScenarioError) as err:
        dataclasses.replace(sc, initial_speed=None)
    assert str(err.value) == "initial.speed: a cruise scenario needs its initial speed"
