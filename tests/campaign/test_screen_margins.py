"""The MPC screen's input margins against the input sensitivity of the loop wired by hand.

With the other loops closed, command j's broken loop l_j has 1 / (1 + l_j) = S_jj, the j-th
diagonal entry of the input sensitivity (a disturbance added to the applied command -> the
applied command), here of the perturbed plant's sampled linearisation (x_P+ = A_P x_P +
B_P u, y = C_P x_P) closed by the MPC's LTI form with its Kalman estimator (x_K+ = A_K x_K +
B_K y, u = C_K x_K + D_K y, references at zero)."""

from __future__ import annotations

import numpy as np
import pytest

from petrel_ctrl import autopilots
from petrel_ctrl import campaign as cp
from petrel_ctrl.campaign import screen
from petrel_ctrl.loops import mpc_controller, sampled_plant
from petrel_ctrl.trim import trim_cruise
from test_campaign import small


def test_the_mpc_screen_margins_are_the_input_sensitivitys():
    c = small(1)
    case = next(x for x in cp.campaign_cases(c) if x.controller == "mpc")
    design_v, plant, sc = cp.case_setup(c, case)
    got = screen.screen_case(c, case)
    ap = autopilots.mpc_autopilot(design_v, sc)
    ((phase, mpc),) = ap.mpcs.items()
    K = mpc_controller(mpc, ap.noise_meas, phase)
    P = sampled_plant(trim_cruise(plant, sc.initial_speed, depth=sc.initial_depth), K.h, list(K.commands),
                      list(K.measured))
    ny = len(K.measured)
    A_P, B_P, C_P = (np.asarray(x) for x in (P.A, P.B, P.C))
    A_K, B_K, C_K, D_K = (np.asarray(x) for x in (K.sys.A, K.sys.B[:, :ny], K.sys.C, K.sys.D[:, :ny]))
    A = np.block([[A_P + B_P @ D_K @ C_P, B_P @ C_K], [B_K @ C_P, A_K]])
    assert np.max(np.abs(np.linalg.eigvals(A))) < 1.0  # margins are only defined for a stable loop
    nu = B_P.shape[1]
    B_d, C_u = np.vstack([B_P, np.zeros((A_K.shape[0], nu))]), np.hstack([D_K @ C_P, C_K])

    def S_jj(w):
        zs = np.exp(1j * np.atleast_1d(w) * K.h)
        S = np.array([C_u @ np.linalg.solve(z * np.eye(A.shape[0]) - A, B_d) for z in zs]) + np.eye(nu)
        return np.diagonal(S, axis1=1, axis2=2)

    w = np.geomspace(1e-5, 0.999 * np.pi / K.h, 800)  # the screen's grid
    assert got["screen.disk_margin"] == pytest.approx(float(np.min(1 / np.abs(S_jj(w) - 0.5))), rel=1e-7)
    # phase margin: the crossing |l_j| = 1 of smallest |margin| on a dense grid
    wd = np.geomspace(1e-4, 0.999 * np.pi / K.h, 40_000)
    ll = 1 / S_jj(wd) - 1
    pms = [float(np.degrees(np.angle(ll[i, j]))) % 360 - 180
           for j in range(nu) for i in np.nonzero(np.diff(np.sign(np.log(np.abs(ll[:, j])))))[0]]
    assert pms and got["screen.phase_margin_deg"] == pytest.approx(min(pms, key=abs), abs=0.05)
