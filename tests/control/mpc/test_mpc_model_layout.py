"""The MPC model's measurement layout and variable scaling: it reads every sensor the
vehicle has (depth, roll, pitch, heading, surge speed, pitch and yaw gyros) and the encoder
of each actuator it keeps a state for; its states are scaled by their typical excursion,
its actuator states and inputs by half their range (the contract the QP's conditioning and
its regularisation weight q_reg, per scaled unit, rest on)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from petrel_ctrl import trim
from petrel_ctrl.control import mpc
from petrel_ctrl.control.interface import Measurement
from petrel_ctrl.signals import CONTROL_NAMES

TYPICAL = {"u": 0.1, "v": 0.1, "w": 0.1, "p": 0.05, "q": 0.05, "r": 0.05, "phi": 0.1, "theta": 0.1, "psi": 0.1,
           "z": 5.0}  # m/s, rad/s, rad, m


@pytest.fixture(scope="module")
def cruise(r1):
    tp = trim.trim_cruise(r1, 1.5)
    return mpc.mpc_model(tp, 0.1, ("delta_h", "delta_v", "n"), ("z", "psi", "u"), {"theta": (-0.5, 0.5)})


def test_every_sensor_and_the_kept_actuators_encoders_are_measured(cruise):
    sensors = tuple(f.name for f in dataclasses.fields(Measurement) if f.name != "act")
    assert set(sensors) == {"z", "phi", "theta", "psi", "u", "q", "r"}
    kept = tuple(s for s in cruise.states if s.endswith("_actual"))
    assert kept == ("n_actual",)  # the rudders (tau = h) are quasi-static, the propeller is not
    assert set(cruise.measured) == set(sensors) | set(kept) and len(cruise.measured) == 8
    # each measured row picks its own state (a unit row in scaled variables times the scale)
    for i, n in enumerate(cruise.measured):
        j = cruise.states.index(n)
        row = cruise.C_m[i]
        assert row[j] == pytest.approx(cruise.s_x[j]) and np.count_nonzero(row) == 1


def test_states_are_scaled_by_their_typical_excursion_and_actuators_by_half_their_range(cruise, r1):
    half = dict(zip(CONTROL_NAMES, (np.array(r1.limits.upper) - np.array(r1.limits.lower)) / 2))
    for j, n in enumerate(cruise.states):
        expected = half[n[: -len("_actual")]] if n.endswith("_actual") else TYPICAL[n]
        assert cruise.s_x[j] == pytest.approx(expected), n
    np.testing.assert_allclose(cruise.s_u, [half[n] for n in cruise.inputs])
