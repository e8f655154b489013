"""The CasADi model: interface, exact Jacobians, invariants, singularities (issue 2)."""

from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np
import pytest
import spec_model

from petrel_ctrl import model, params
from petrel_ctrl.errors import SimulationError
from petrel_ctrl.signals import OUTPUT_NAMES
from petrel_ctrl.simulate import Segment, simulate

rng = np.random.default_rng(20261213)


def _random_state() -> np.ndarray:
    x = np.zeros(12)
    x[0] = rng.uniform(0.2, 2.0)
    x[1:3] = rng.uniform(-0.2, 0.2, 2)
    x[3:6] = rng.uniform(-0.2, 0.2, 3)
    x[6:9] = rng.uniform(-0.6, 0.6, 3)
    x[9:] = rng.uniform(-50, 50, 3)
    return x


def _random_controls() -> np.ndarray:
    return np.array([rng.uniform(-0.7, 0.7), rng.uniform(-0.2, 0.2), rng.uniform(-1.5, 1.5),
                     rng.uniform(-17, 17), rng.uniform(-0.78, 0.78), rng.uniform(-0.78, 0.78)])


def test_function_interface(r1):
    f = model.dynamics(r1)
    assert f.name() == "f"
    assert f.name_in() == ["x", "u"]
    assert f.name_out() == ["xdot", *OUTPUT_NAMES]
    out = f(x=[1.0, 0, 0.1, 0, 0, 0, 0, 0.2, 0, 0, 0, 5.0], u=np.zeros(6))
    assert float(out["speed"]) == pytest.approx(np.hypot(1.0, 0.1))
    assert float(out["alpha"]) == pytest.approx(np.arctan2(0.1, 1.0))
    assert float(out["depth"]) == 5.0
    # path angle: nose 0.2 rad up minus alpha ~ 0.1 rad -> climbing at ~0.1003 rad
    assert float(out["path_angle"]) == pytest.approx(0.2 - np.arctan2(0.1, 1.0), rel=1e-12)


@pytest.mark.parametrize("reading", ["R1", "B", "full"])
def test_casadi_jacobian_equals_central_differences(r1, reading_b, reading):
    v = {"R1": r1, "B": reading_b,
         "full": dataclasses.replace(r1, model=dataclasses.replace(r1.model, am_coriolis="full",
                                                                   force_frame="wind"))}[reading]
    f = model.dynamics(v)
    xs, us = ca.SX.sym("x", 12), ca.SX.sym("u", 6)
    xdot = f(xs, us)[0]
    jac = ca.Function("J", [xs, us], [ca.jacobian(xdot, xs), ca.jacobian(xdot, us)])
    fx = lambda x, u: np.array(f(x, u)[0]).ravel()  # noqa: E731
    for _ in range(5):
        x, u = _random_state(), _random_controls()
        A, B = (np.array(m) for m in jac(x, u))
        h = 1e-6
        A_fd = np.column_stack([(fx(x + h * e, u) - fx(x - h * e, u)) / (2 * h) for e in np.eye(12)])
        B_fd = np.column_stack([(fx(x, u + h * e) - fx(x, u - h * e)) / (2 * h) for e in np.eye(6)])
        np.testing.assert_allclose(A, A_fd, rtol=1e-6, atol=1e-7 * max(1.0, np.abs(A).max()))
        np.testing.assert_allclose(B, B_fd, rtol=1e-6, atol=1e-7 * max(1.0, np.abs(B).max()))


def _free_vehicle(v: params.Vehicle, am: str) -> params.Vehicle:
    """No viscous loads, no gravity (thrust is off with n = 0).

    X0 = -1e-12: a parameter set must have drag (X0 < 0); 1e-12 of it dissipates ~1e-14 J
    over these runs, far below the 1e-5 tolerance on the energy drift."""
    zero = {f.name: 0.0 for f in dataclasses.fields(params.Viscous)} | {"X0": -1e-12}
    return dataclasses.replace(
        v,
        viscous=params.Viscous(**zero),
        environment=dataclasses.replace(v.environment, g=0.0),
        model=dataclasses.replace(v.model, am_coriolis=am),
    )


def _energy_drift(v: params.Vehicle) -> float:
    x0 = np.zeros(12)
    x0[:6] = [0.6, -0.3, 0.4, 0.5, 0.08, -0.4]  # tumbling: every velocity non-zero
    u = {"m0": 0.3, "lp": 0.1, "gamma_r": 0.6}   # internal masses fixed, off-centre
    res = simulate(v, [Segment(duration=60.0, controls=u)], x0, dt=0.5, pitch_limit_deg=89.9)
    T = model.kinetic_energy(v)
    uu = np.array([0.3, 0.1, 0.6, 0, 0, 0])
    E = np.array([float(T(x, uu)) for x in res.x])
    assert np.ptp(res["phi"]) > 3.0  # it really tumbles (several roll revolutions)
    return float(np.max(np.abs(E - E[0])) / E[0])


def _power(v: params.Vehicle, x: np.ndarray, u: np.ndarray) -> tuple[float, float]:
    """dT/dt = nu6' M nu6_dot along the model (exact, no integration), and T."""
    xs = ca.SX.sym("x", 12)
    T = model.kinetic_energy(v)(xs, u)
    dT = ca.Function("dT", [xs], [ca.mtimes(ca.jacobian(T, xs), model.dynamics(v)(xs, u)[0]), T])
    p, e = dT(x)
    return float(p), float(e)


@pytest.mark.parametrize("am", ["none", "full"])
def test_kinetic_energy_is_conserved_without_loads(r1, am):
    v = _free_vehicle(r1, am)
    for _ in range(5):
        x, u = _random_state(), _random_controls()
        u[3] = 0.0  # no thrust
        p, e = _power(v, x, u)
        assert abs(p) < 1e-12 * e
    # and along a tumbling trajectory (limited by the integrator tolerance, 1e-8 relative)
    assert _energy_drift(v) < 1e-5


def test_no_munk_reading_does_not_conserve_energy(r1):
    # docs/model.md sec. 5: the force-side Kirchhoff terms do work the missing Munk moment would
    # cancel.  The same check must see that, or it could not see anything.
    v = _free_vehicle(r1, "no_munk")
    x, u = _random_state(), np.zeros(6)
    p, e = _power(v, x, u)
    assert abs(p) > 1e-4 * e
    assert _energy_drift(v) > 1e-3


def test_no_nan_at_zero_speed_or_vertical_pitch(r1):
    f = model.dynamics(r1)
    xs, us = ca.SX.sym("x", 12), ca.SX.sym("u", 6)
    jac = ca.Function("J", [xs, us], [ca.jacobian(f(xs, us)[0], ca.vertcat(xs, us))])
    u = np.array([0.5, 0.05, 0.3, 5.0, 0.1, -0.1])
    for x in (np.zeros(12), np.r_[np.zeros(7), np.pi / 2, np.zeros(4)],
              np.r_[0.0, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0, -np.pi / 2, np.zeros(4)]):
        outs = [np.array(o) for o in f(x, u)]
        assert all(np.all(np.isfinite(o)) for o in outs)
        assert np.all(np.isfinite(np.array(jac(x, u))))
    out = f(x=np.zeros(12), u=u)
    assert float(out["alpha"]) == 0.0 and float(out["beta"]) == 0.0


def test_simulation_stops_clearly_at_the_pitch_singularity(r1):
    x0 = np.zeros(12)
    x0[0], x0[4], x0[7] = 0.5, 0.5, np.radians(70)  # pitching up fast
    with pytest.raises(SimulationError, match=r"\|pitch\| > 85\.0 deg\) at t = .* s .*theta="):
        simulate(r1, [Segment(duration=20.0, controls={})], x0)


# --- test_current -----------------------------------------------------------------
# The current profile and the model in a current: known answers (docs/model.md sec. 16).

def test_current_profile_known_answers():
    """current_n: the surface value at and above the surface, linear to the deep value at
    depth_deep, constant below; the vertical component uniform (docs: sec. 16)."""
    c = np.array([0.3, -0.2, 0.1, 0.4, 50.0, 0.02])
    for z, s in ((-5.0, 0.0), (0.0, 0.0), (12.5, 0.25), (25.0, 0.5), (50.0, 1.0), (80.0, 1.0)):
        got = np.array(model.current_n(z, c)).ravel()
        np.testing.assert_allclose(got, [0.3 + (0.1 - 0.3) * s, -0.2 + (0.4 + 0.2) * s, 0.02], rtol=1e-12, atol=1e-15)
    # a step profile (depth_deep = 0): the deep value anywhere below the surface
    step = np.array([0.3, -0.2, 0.1, 0.4, 0.0, -0.01])
    np.testing.assert_allclose(np.array(model.current_n(0.5, step)).ravel(), [0.1, 0.4, -0.01], rtol=1e-12)
    np.testing.assert_allclose(np.array(model.current_n(-0.5, step)).ravel(), [0.3, -0.2, -0.01], rtol=1e-12)


@pytest.mark.parametrize("actuators", [False, True])
def test_a_current_adds_its_velocity_to_the_position_rates_only(r1, actuators):
    f_c = model.dynamics_in_current(r1, actuators)
    f = model.dynamics_with_actuators(r1) if actuators else model.dynamics(r1)
    x = np.r_[0.9, 0.05, 0.1, 0.02, -0.03, 0.04, 0.2, -0.3, 1.0, 5.0, -3.0, 30.0, np.zeros(6 if actuators else 0)]
    u = np.array([0.3, 0.05, 0.4, 9.0, 0.1, -0.2])
    c = np.array([0.3, -0.2, 0.1, 0.4, 60.0, 0.02])
    diff = np.array(f_c(x, u, c)).ravel() - np.array(f(x, u)[0]).ravel()
    expected = np.zeros_like(x)
    expected[9:12] = [0.3 + (0.1 - 0.3) * 0.5, -0.2 + 0.6 * 0.5, 0.02]
    np.testing.assert_allclose(diff, expected, atol=1e-12)


# --- test_model_readings ----------------------------------------------------------
# Every model reading (docs/model.md sec. 10) against the independent evaluation of the
# equations in tests/spec_model.py, on a vehicle in which no coefficient is zero or repeated
# (the bundled sets have K_beta = K_dv = Y_p = K_r = 0, so a term multiplied by one of them
# could be dropped unseen).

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
