"""Every model reading (docs/model.md sec. 10) against the independent evaluation of the
equations in tests/spec_model.py, on a vehicle in which no coefficient is zero or repeated
(the bundled sets have K_beta = K_dv = Y_p = K_r = 0, so a term multiplied by one of them
could be dropped unseen)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from petrel_ctrl import model, params

import spec_model

#: one reading changed at a time from R1, then every switch off its R1 value at once
_VARIANTS = [
    {},
    {"am_coriolis": "no_munk"}, {"am_coriolis": "full"},
    {"am_offdiag": "derivatives"}, {"am_offdiag": "drop"},
    {"am_axes": "swapped"},
    {"rate_nd": 1.0},
    {"moment_len": "none"},
    {"force_frame": "wind"},
    {"y_sign": 1}, {"z_sign": 1},
    {"rudder_factor": 0.5},
    {"roll_unit": "p+r"},
    {"roll_inertia_rotates": False},
    {"prop_torque_sign": -1},
    {"am_coriolis": "full", "am_offdiag": "derivatives", "am_axes": "swapped", "rate_nd": 1.0,
     "moment_len": "none", "force_frame": "wind", "y_sign": 1, "z_sign": 1, "rudder_factor": 1.7,
     "roll_unit": "p+r", "roll_inertia_rotates": False, "prop_torque_sign": -1},
    {"am_coriolis": "no_munk", "am_axes": "swapped", "force_frame": "wind", "roll_unit": "p+r"},
]


@pytest.fixture(scope="module")
def odd(r1):
    """R1 with every viscous, added-mass and propeller coefficient non-zero and distinct."""
    rep = dataclasses.replace
    visc = params.Viscous(X0=-0.31, Y_beta=2.7, Y_dv=0.23, Y_p=0.11, Y_r=-0.52, Z_alpha=9.1, Z_dh=-0.71,
                          Z_q=1.9, K_beta=0.07, K_dv=0.05, K_p=-0.19, K_r=0.03, M_alpha=-0.63, M_dh=0.22,
                          M_q=-0.16, N_beta=0.41, N_dv=0.13, N_p=-0.08, N_r=-0.15)
    am = params.AddedMass(l11=11.0, l22=165.0, l33=128.0, l44=13.0, l55=160.0, l66=121.0, l26=29.0, l35=-44.0)
    mp = rep(r1.mass, J_p=(0.03, 0.07, 0.09), J_r=(0.004, 0.05, 0.052), z_w=0.11)
    return rep(r1, viscous=visc, added_mass=am, mass=mp,
               propeller=rep(r1.propeller, C_F=0.19, C_T=0.036),
               environment=rep(r1.environment, rho=1021.0, g=9.79))


_rng = np.random.default_rng(20261217)
#: (state, controls): forward flight, a sideslipping dive, backwards drift with the
#: propeller reversed, and a steep roll; every component non-zero
_POINTS = [
    (np.array([1.1, 0.12, 0.09, 0.04, -0.03, 0.05, 0.2, -0.35, 0.7, 3.0, -4.0, 25.0]),
     np.array([0.4, 0.08, 0.6, 9.0, 0.2, -0.15])),
    (np.array([0.5, -0.2, 0.3, -0.1, 0.06, -0.08, -0.5, 0.9, -2.0, 0.0, 0.0, 80.0]),
     np.array([-0.6, -0.15, -1.2, 0.0, -0.4, 0.3])),
    (np.array([-0.3, 0.05, -0.1, 0.02, 0.01, -0.03, 1.2, 0.3, 3.0, 1.0, 2.0, 5.0]),
     np.array([0.1, 0.02, 0.3, -6.0, 0.7, 0.7])),
    (np.r_[_rng.uniform(0.2, 1.5), _rng.uniform(-0.3, 0.3, 5), _rng.uniform(-1.2, 1.2, 3), _rng.uniform(-9, 9, 3)],
     np.r_[_rng.uniform(-0.7, 0.7), _rng.uniform(-0.2, 0.2), _rng.uniform(-1.5, 1.5), _rng.uniform(-17, 17),
           _rng.uniform(-0.78, 0.78, 2)]),
]


@pytest.mark.parametrize("readings", _VARIANTS, ids=lambda d: ",".join(f"{k}={v}" for k, v in d.items()) or "R1")
def test_the_model_equals_an_independent_evaluation_of_its_equations(odd, readings):
    v = dataclasses.replace(odd, model=dataclasses.replace(odd.model, **readings))
    f = model.dynamics(v)
    for x, u in _POINTS:
        expected = spec_model.xdot(v, x, u)
        got = np.array(f(x, u)[0]).ravel()
        # the package regularises the speed by 1e-6 m/s (hydrodynamics.V_EPS): ~1e-12 relative here
        np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-10 * np.abs(expected).max(),
                                   err_msg=f"readings {readings}, x = {x}, u = {u}")


def test_the_readings_change_the_evaluated_derivative(odd):
    """Each variant above is a different model at these points (else its case tests nothing)."""
    x, u = _POINTS[0]
    base = spec_model.xdot(odd, x, u)
    for readings in _VARIANTS[1:]:
        v = dataclasses.replace(odd, model=dataclasses.replace(odd.model, **readings))
        # 100 times the tolerance the comparison above allows
        assert np.abs(spec_model.xdot(v, x, u) - base).max() > 1e-8 * np.abs(base).max(), readings
