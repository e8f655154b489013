"""The trim residual is the documented one: max |u_dot, v_dot, w_dot| / 9.81 and
|p_dot, q_dot, r_dot| l / 9.81 over the momentum equations, at the state of a steady turn,
checked away from any root (where every scaling gives ~0) against the model's own
derivatives evaluated on a state built here."""

from __future__ import annotations

import math

import numpy as np
import pytest

from petrel_ctrl.model import dynamics
from petrel_ctrl.signals import STATE_NAMES
from petrel_ctrl.trim.point import TRIM_VARIABLES
from petrel_ctrl.trim.solver import _SCALE, _solvers


def _state(z, depth):
    u, v, w, phi, theta, psi_dot = z[:6]
    x = dict.fromkeys(STATE_NAMES, 0.0)
    x.update(u=u, v=v, w=w, phi=phi, theta=theta, z=depth,
             p=-psi_dot * math.sin(theta),
             q=psi_dot * math.sin(phi) * math.cos(theta),
             r=psi_dot * math.cos(phi) * math.cos(theta))
    return np.array([x[n] for n in STATE_NAMES])


@pytest.mark.parametrize("seed", range(4))
def test_the_residual_is_the_scaled_momentum_and_condition_error(r1, seed):
    rng = np.random.default_rng(seed)
    # a turn problem: m0, lp, gamma_r, n fixed; conditions path angle and radius
    fixed = ("m0", "lp", "gamma_r", "n")
    free = tuple(n for n in TRIM_VARIABLES if n not in fixed)
    conditions = ("path_angle", "radius")
    # built afresh (not from the solver cache another test filled), so that this test
    # evaluates the residual's construction itself
    _, _, resid = _solvers.__wrapped__(r1, free, conditions)
    z = np.array([1.2, 0.05, 0.08, 0.1, -0.05, 0.06, 0.2, 0.01, 0.3, 12.0, -0.1, 0.2])
    z = z * (1 + 0.2 * rng.standard_normal(z.size))
    targets = np.array([math.radians(-3.0), 30.0])
    depth = 40.0
    zf = np.array([z[TRIM_VARIABLES.index(n)] for n in free]) / _SCALE[[TRIM_VARIABLES.index(n) for n in free]]
    zall = z.copy()
    r_mom, r_all = (float(v) for v in resid(zf, np.r_[zall, targets, depth]))

    out = dynamics(r1)(_state(z, depth), z[6:])
    xdot = np.asarray(out[0]).ravel()
    speed, path = float(out[1]), float(out[4])
    l = r1.geometry.l
    mom = max(np.max(np.abs(xdot[0:3])) / 9.81, np.max(np.abs(xdot[3:6])) * l / 9.81)
    v_h = speed * math.cos(path)
    cond = [abs(path - targets[0]), abs((v_h - targets[1] * z[5]) / max(abs(targets[1]), 1.0))]
    assert r_mom == pytest.approx(mom, rel=1e-9)
    assert r_all == pytest.approx(max([mom] + cond), rel=1e-9)
    # the angular part is weighted by l / 9.81, not some other scale: it matters here
    assert np.max(np.abs(xdot[3:6])) * l / 9.81 > 1e-4
