"""The MPC's state and disturbance estimator: a steady-state Kalman filter of the
prediction model augmented with constant disturbances (actuator-effect biases and a depth
rate), for offset-free tracking.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from .model import MPCModel

__all__ = ["kalman"]


def kalman(m: MPCModel, noise_meas: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Steady-state Kalman gain of the disturbance-augmented model (A_a, C_a, L)."""
    nx, nd = m.E.shape
    A_a = np.block([[m.A, m.E], [np.zeros((nd, nx)), np.eye(nd)]])
    C_a = np.hstack([m.C_m, np.zeros((m.C_m.shape[0], nd))])
    Qw = scipy.linalg.block_diag(1e-6 * np.eye(nx), 1e-4 * np.eye(nd))
    Rv = np.diag(np.maximum(noise_meas, 1e-6) ** 2)
    Pf = scipy.linalg.solve_discrete_are(A_a.T, C_a.T, Qw, Rv)
    L = Pf @ C_a.T @ np.linalg.inv(C_a @ Pf @ C_a.T + Rv)
    return A_a, C_a, L
