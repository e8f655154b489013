"""The zero-speed regularisation (hydrodynamics.V_EPS = 1e-6 m/s) by known answers, through
functions that build no cached model (hydrodynamics.flow_angles, model.symbolic_rhs)."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from petrel_ctrl import hydrodynamics, model

EPS = 1e-6  # m/s, as documented in hydrodynamics.V_EPS


def test_the_documented_regularisation():
    assert hydrodynamics.V_EPS == EPS


@pytest.mark.parametrize("nu, V, alpha, beta", [
    ((0.0, 0.0, 0.0), EPS, 0.0, 0.0),                                   # at rest: finite, 0
    ((0.0, 1e-7, 0.0), math.sqrt(1e-14 + EPS**2), 0.0, math.atan(0.1)),  # beta against the offset
    ((0.0, 0.0, EPS), math.sqrt(2) * EPS, 2 * math.atan(1.0 / math.sqrt(2)), 0.0),
    ((1.2, -0.3, 0.4), math.sqrt(1.69 + EPS**2), math.atan2(0.4, 1.2), math.atan(-0.3 / math.hypot(1.2, 0.4))),
])
def test_flow_angles_known_answers(nu, V, alpha, beta):
    got = [float(v) for v in hydrodynamics.flow_angles(ca.DM(nu))]
    assert got[0] == pytest.approx(V, rel=1e-12)
    assert got[1] == pytest.approx(alpha, rel=1e-9, abs=1e-15)
    assert got[2] == pytest.approx(beta, rel=1e-9, abs=1e-15)


@pytest.mark.parametrize("nu, path", [
    ((0.3, 0.4, -0.5), math.atan2(0.5, math.sqrt(0.25 + EPS**2))),   # climbing at 45 deg
    ((0.0, 0.0, EPS), -math.pi / 4),                                  # sinking at the offset speed
    ((0.0, 0.0, 0.0), 0.0),
])
def test_path_angle_known_answers(r1, nu, path):
    x = np.zeros(12)
    x[:3] = nu                      # level attitude, heading north: v_n = nu_b
    x[11] = 7.0
    _, outs = model.symbolic_rhs(r1, ca.DM(x), ca.DM(np.zeros(6)))
    speed, _, _, path_angle, depth = (float(o) for o in outs)
    assert path_angle == pytest.approx(path, rel=1e-9, abs=1e-15)
    assert speed == pytest.approx(math.sqrt(sum(v * v for v in nu) + EPS**2), rel=1e-12)
    assert depth == 7.0
