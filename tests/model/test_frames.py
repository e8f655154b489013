"""Rotations and Euler kinematics (paper eq. 2-8)."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st

from petrel_ctrl import frames

angle = st.floats(-np.pi, np.pi)
pitch = st.floats(-1.45, 1.45)  # away from the Euler singularity


@given(angle, pitch, angle)
def test_R_nb_is_a_rotation(phi, theta, psi):
    R = frames.R_nb(phi, theta, psi)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert abs(np.linalg.det(R) - 1) < 1e-12
    # Rz Ry Rx order (eq. 2): the third row is the body components of NED down.
    np.testing.assert_allclose(R.T @ [0, 0, 1], frames.gravity_dir_b(phi, theta), atol=1e-12)


@settings(max_examples=50)
@given(angle, pitch, angle, st.lists(st.floats(-1, 1), min_size=3, max_size=3))
def test_euler_rates_match_finite_differences_of_R(phi, theta, psi, omega):
    """Theta_dot = T(Theta) Omega  <=>  dR/dt = R S(Omega) (Fossen eq. 2.28)."""
    omega = np.array(omega)
    theta_dot = frames.T_euler(phi, theta) @ omega
    h = 1e-6
    Rp = frames.R_nb(*(np.array([phi, theta, psi]) + h * theta_dot))
    Rm = frames.R_nb(*(np.array([phi, theta, psi]) - h * theta_dot))
    dR = (Rp - Rm) / (2 * h)
    np.testing.assert_allclose(dR, frames.R_nb(phi, theta, psi) @ frames.Smtrx(omega), atol=1e-7)
    np.testing.assert_allclose(frames.T_euler_inv(phi, theta) @ theta_dot, omega, atol=1e-9)


def test_skew_matrix_is_the_cross_product():
    a, b = np.array([1.0, -2.0, 0.5]), np.array([0.3, 0.7, -1.1])
    np.testing.assert_allclose(frames.Smtrx(a) @ b, np.cross(a, b))
    np.testing.assert_allclose(frames.Smtrx(a), -frames.Smtrx(a).T)


@given(st.floats(-0.5, 0.5), st.floats(-0.5, 0.5))
def test_wind_frame_velocity(alpha, beta):
    """nu = R_bw [V, 0, 0] has attack angle alpha and sideslip beta (eq. 15-16)."""
    nu = frames.R_bw(alpha, beta) @ [0.8, 0.0, 0.0]
    assert np.isclose(np.arctan2(nu[2], nu[0]), alpha, atol=1e-12)
    assert np.isclose(np.arcsin(nu[1] / 0.8), beta, atol=1e-12)


def test_euler_rate_matrix_is_finite_at_90_deg_pitch():
    T = frames.T_euler(0.3, np.pi / 2)
    assert np.all(np.isfinite(T))


def _skew(e):
    """The matrix of b -> e x b, column by column from numpy's cross product."""
    return np.column_stack([np.cross(e, b) for b in np.eye(3)])


@given(angle)
def test_elementary_rotations_are_matrix_exponentials(a):
    """Rx, Ry, Rz = exp(a e_i^) (paper eq. 3), against scipy's matrix exponential."""
    for R, e in ((frames.Rx, [1, 0, 0]), (frames.Ry, [0, 1, 0]), (frames.Rz, [0, 0, 1])):
        np.testing.assert_allclose(R(a), scipy.linalg.expm(a * _skew(np.array(e, float))), atol=1e-12)


@given(angle, pitch, angle)
def test_R_nb_is_the_z_y_x_product(phi, theta, psi):
    np.testing.assert_allclose(frames.R_nb(phi, theta, psi), frames.Rz(psi) @ frames.Ry(theta) @ frames.Rx(phi),
                               atol=1e-12)


@given(st.floats(-1.5, 1.5), st.floats(-1.5, 1.5))
def test_R_bw_is_a_pitch_down_by_alpha_after_a_yaw_by_beta(alpha, beta):
    """R_bw = Ry(-alpha) Rz(beta), all nine entries (the velocity test sees the first column only)."""
    expected = scipy.linalg.expm(-alpha * _skew(np.array([0.0, 1, 0]))) @ scipy.linalg.expm(
        beta * _skew(np.array([0.0, 0, 1])))
    np.testing.assert_allclose(frames.R_bw(alpha, beta), expected, atol=1e-12)


@pytest.mark.parametrize("fn, args", [
    (frames.Rx, (0.3,)), (frames.Ry, (0.3,)), (frames.Rz, (0.3,)), (frames.R_nb, (0.2, -0.4, 1.1)),
    (frames.T_euler, (0.2, -0.4)), (frames.T_euler_inv, (0.2, -0.4)), (frames.R_bw, (0.1, -0.05)),
    (frames.gravity_dir_b, (0.2, -0.4)), (frames.Smtrx, ([0.3, -0.2, 0.5],)),
])
def test_a_symbol_in_any_argument_gives_the_numeric_function(fn, args):
    """The model is written once for numbers and CasADi symbols: a symbol in any one argument
    gives an expression, and that expression at the point is the numeric result."""
    ref = np.asarray(fn(*args), dtype=float)
    for k, a in enumerate(args):
        x = ca.SX.sym("x", 3) if isinstance(a, list) else ca.SX.sym("x")
        sym_args = list(args)
        sym_args[k] = x
        expr = fn(*sym_args)
        assert isinstance(expr, ca.SX), (fn.__name__, k)
        val = np.array(ca.Function("f", [x], [expr])(ca.DM(a)), dtype=float)
        np.testing.assert_allclose(val.reshape(ref.shape), ref, atol=1e-14)


@pytest.mark.parametrize("theta", [np.pi / 2 - 1e-12, np.pi / 2 + 1e-12, -np.pi / 2 - 1e-12, -np.pi / 2 + 1e-12])
def test_the_pitch_guard_bounds_cos_theta_on_both_sides_of_90_deg(theta):
    """Either side of the singularity |cos theta| is held at 1e-9 with its own sign, so the
    Euler rates are large (<= 1e9 per rad/s) but finite, and keep the sign of 1 / cos theta."""
    T = frames.T_euler(0.0, theta)
    assert np.all(np.isfinite(T))
    assert np.max(np.abs(T)) <= 1.0000001e9
    assert np.sign(T[2, 2]) == np.sign(np.cos(theta)) and abs(T[2, 2]) == pytest.approx(1e9, rel=1e-6)


@given(st.floats(-1e4, 1e4))
def test_wrap_angle_is_the_equivalent_in_the_half_open_interval(a):
    w = frames.wrap_angle(a)
    assert -np.pi <= w < np.pi
    k = (a - w) / (2 * np.pi)
    assert abs(k - round(k)) < 1e-9


def test_wrap_angle_known_answers():
    assert frames.wrap_angle(190.0, 360.0) == -170.0
    assert frames.wrap_angle(180.0, 360.0) == -180.0 and frames.wrap_angle(-180.0, 360.0) == -180.0
    assert frames.wrap_angle(-190.0, 360.0) == 170.0 and frames.wrap_angle(720.0 + 45.0, 360.0) == 45.0
    np.testing.assert_allclose(frames.wrap_angle(np.array([3 * np.pi / 2, -3 * np.pi / 2])), [-np.pi / 2, np.pi / 2])


def test_heading_setpoint_turns_the_short_way_from_an_unwrapped_heading():
    # several turns done (psi is never wrapped): the reference's equivalent nearest psi
    assert frames.heading_setpoint(7 * np.pi, 0.1) == pytest.approx(6 * np.pi + 0.1, abs=1e-12)
    # 350 deg -> 10 deg is a 20 deg turn to starboard, not 340 to port
    assert np.degrees(frames.heading_setpoint(np.radians(350.0), np.radians(10.0))) == pytest.approx(370.0)
    assert np.degrees(frames.heading_setpoint(np.radians(10.0), np.radians(350.0))) == pytest.approx(-10.0)
