"""The sensors' noise is the seeded standard-normal stream, seven draws a sample in the order
depth, pitch, roll, heading, speed, pitch rate, yaw rate: a run's noise is reproducible from
its seed alone."""

from __future__ import annotations

import math

import numpy as np
import pytest

from petrel_ctrl import closed_loop as cl
from petrel_ctrl.model import N_STATES
from petrel_ctrl.scenario import load_scenario
from petrel_ctrl.signals import STATE_INDEX


def test_two_samples_take_draws_1_to_7_and_8_to_14():
    noise = load_scenario("cruise_depth_step").noise
    x = np.arange(1.0, N_STATES + 7.0) * 0.01
    rng = np.random.default_rng(42)
    first, second = cl.measure(x, noise, rng), cl.measure(x, noise, rng)
    e = np.random.default_rng(42).standard_normal(14)
    d = math.radians
    i = STATE_INDEX
    for m, k in ((first, 0), (second, 7)):
        assert m.z == pytest.approx(x[i["z"]] + noise.depth * e[k], abs=1e-15)
        assert m.theta == pytest.approx(x[i["theta"]] + d(noise.pitch_deg) * e[k + 1], abs=1e-15)
        assert m.phi == pytest.approx(x[i["phi"]] + d(noise.roll_deg) * e[k + 2], abs=1e-15)
        assert m.psi == pytest.approx(x[i["psi"]] + d(noise.heading_deg) * e[k + 3], abs=1e-15)
        assert m.u == pytest.approx(x[i["u"]] + noise.speed * e[k + 4], abs=1e-15)
        assert m.q == pytest.approx(x[i["q"]] + d(noise.rate_degps) * e[k + 5], abs=1e-15)
        assert m.r == pytest.approx(x[i["r"]] + d(noise.rate_degps) * e[k + 6], abs=1e-15)
        np.testing.assert_array_equal(m.act, x[N_STATES:])  # the encoders: exact
