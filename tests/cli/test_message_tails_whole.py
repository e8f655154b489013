"""Refusals whose last sentence is fixed text after the formatted part: compared whole, so the
advice at the end (what to do instead) is checked, not only the formatted head."""

from __future__ import annotations

import dataclasses
import math

import pytest

from petrel_ctrl import analysis as an
from petrel_ctrl import params, trim
from petrel_ctrl.errors import InputError, ParameterError, ScenarioError, TrimError
from petrel_ctrl.linearization import linearize
from petrel_ctrl.scenario import bundled_scenario_text, loads_scenario


def _weightless(v):
    return dataclasses.replace(v, environment=dataclasses.replace(v.environment, g=0.0))


@pytest.mark.parametrize("call, message", [
    (lambda v: trim.trim_glide(_weightless(v), -0.5, 0.4),
     "glide trim: environment.g = 0 m/s^2: a buoyancy-driven glide needs gravity; there is no equilibrium"),
    (lambda v: trim.equilibrium(_weightless(v), {"m0": 0.3}),
     "equilibrium trim: environment.g = 0 m/s^2: a buoyancy-driven glide needs gravity; there is no equilibrium"),
    (lambda v: trim.trim_glide(v, math.radians(0.5), 0.4),
     "glide trim: path_angle = 0.5 deg: a buoyancy glide needs |path angle| >= 1 deg "
     "(a level glide has no equilibrium without thrust)"),
    (lambda v: trim.equilibrium(v, {"n": -5.0}),
     "equilibrium: n = -5 rev/s: reverse thrust is outside the model's forward-flight domain "
     "(body-axis drag, docs/model.md sec. 8)"),
])
def test_trim_refusals_whole(r1, call, message):
    with pytest.raises(TrimError) as err:
        call(r1)
    assert str(err.value) == message


def test_a_vehicle_far_from_neutral_is_refused_whole(r1):
    with pytest.raises(ParameterError) as err:
        dataclasses.replace(r1, mass=dataclasses.replace(r1.mass, m_displaced=144.5))
    assert str(err.value) == (f"mass: m_h + m_w + m_p + m_r = {r1.mass.m_fixed:g} kg against m_displaced = 144.5 kg; "
                              "expected within 10 % (a near-neutral vehicle: the ballast trims the rest)")


def test_a_propeller_wider_than_the_hull_is_long_is_refused_whole(r1):
    with pytest.raises(ParameterError) as err:
        dataclasses.replace(r1, geometry=dataclasses.replace(r1.geometry, D=3.2))
    assert str(err.value) == (f"geometry: A = {r1.geometry.A:g} m^2 and D = 3.2 m against l = {r1.geometry.l:g} m; "
                              "expected A <= l^2 and D <= l")


def test_a_parameter_file_that_is_not_utf8_is_refused_whole(tmp_path):
    p = tmp_path / "latin1.toml"
    p.write_bytes(b'name = "caf\xe9"\n')
    with pytest.raises(ParameterError) as err:
        params.load(p)
    assert str(err.value) == (f"parameter file {str(p)!r} is not UTF-8 text (byte 11: b'\\xe9'); "
                              "save it as UTF-8")


def test_a_discrete_model_has_no_design_channel_whole(r1):
    tp = trim.trim_cruise(r1, speed=1.2)
    with pytest.raises(InputError) as err:
        an.siso(linearize(tp, dt=0.1), "delta_h", "theta")
    assert str(err.value) == ("siso: the model is discrete (dt = 0.1 s); design channels are built from "
                              "the continuous linearisation (linearize(tp) without dt)")


def test_a_scheduled_mpc_in_a_glide_is_refused_whole():
    text = bundled_scenario_text("glide_sawtooth") + "\n[mpc]\nschedule = true\n"
    with pytest.raises(ScenarioError) as err:
        loads_scenario(text, origin="g.toml")
    assert str(err.value) == ("g.toml: mpc.schedule is for mode = 'cruise' only (the glide MPC "
                              "switches its dive and climb models)")
