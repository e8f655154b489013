"""Rotations and Euler kinematics (paper eq. 2-8)."""

from __future__ import annotations

import numpy as np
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
