"""The buoyancy pump's work is g z dm against the ambient pressure: it scales with the depth
from the surface down (0.5 m deep costs half of 1 m), and pumping at or above the surface
(z <= 0, NED) costs nothing."""

from __future__ import annotations

import math

import numpy as np
import pytest

from petrel_ctrl import closed_loop as cl
from petrel_ctrl.scenario import load_scenario
from petrel_ctrl.signals import STATE_INDEX


def _run(sc, z_of_t, m0_of_t):
    t = np.arange(0.0, 20.0 + sc.dt / 2, sc.dt)
    x = np.zeros((len(t), 18))
    x[:, 0] = 0.5
    x[:, STATE_INDEX["z"]] = z_of_t(t)
    x[:, 12] = m0_of_t(t)
    return cl.ClosedLoopResult(t=t, x=x, u=np.zeros((len(t), 6)), scenario=sc.name, controller="synthetic",
                               refs={"depth": np.full(len(t), np.nan),
                                     "heading": np.full(len(t), math.radians(sc.glide.heading_deg)),
                                     "speed": np.full(len(t), np.nan)}, metrics={})


@pytest.mark.parametrize("depth, expected_per_kg", [(0.5, 0.5), (0.25, 0.25), (0.0, 0.0), (-0.3, 0.0)])
def test_pumping_a_kilogram_out_near_the_surface(r1, depth, expected_per_kg):
    sc = load_scenario("glide_sawtooth")
    res = _run(sc, lambda t: np.full(len(t), depth), lambda t: np.linspace(0.5, -0.5, len(t)))
    e = cl._metrics(r1, sc, res)["energy_buoyancy_J"]
    assert e == pytest.approx(r1.environment.g * expected_per_kg, rel=1e-9, abs=1e-12)


def test_the_work_follows_the_depth_where_each_step_is_pumped(r1):
    # 1 kg out while rising from 0.8 m to 0.2 m at a constant rate: g * mean depth of the steps
    sc = load_scenario("glide_sawtooth")
    res = _run(sc, lambda t: 0.8 - 0.6 * t / 20.0, lambda t: 0.5 - t / 20.0)
    z = res.x[:-1, STATE_INDEX["z"]]
    dm = -np.diff(res.x[:, 12])
    e = cl._metrics(r1, sc, res)["energy_buoyancy_J"]
    assert e == pytest.approx(r1.environment.g * float(np.sum(z * dm)), rel=1e-12)
    assert e == pytest.approx(r1.environment.g * 0.5, rel=0.02)
