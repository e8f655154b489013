"""The MPC's model and bounds (control.mpc.model): the measurement layout and scaling, trim
values by name, input bounds in physical units, soft output bounds about the trim and their
shift, the weights' lengths, and an MPC without output bounds."""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest

from petrel_ctrl import autopilots, trim
from petrel_ctrl.control import mpc
from petrel_ctrl.control.interface import Measurement
from petrel_ctrl.control.mpc.model import trim_value
from petrel_ctrl.errors import InputError
from petrel_ctrl.signals import CONTROL_NAMES


# --- test_mpc_model_layout --------------------------------------------------------
# The MPC model's measurement layout and variable scaling: it reads every sensor the
# vehicle has (depth, roll, pitch, heading, surge speed, pitch and yaw gyros) and the encoder
# of each actuator it keeps a state for; its states are scaled by their typical excursion,
# its actuator states and inputs by half their range (the contract the QP's conditioning and
# its regularisation weight q_reg, per scaled unit, rest on).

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


# --- test_mpc_trim_value_names ----------------------------------------------------
# The MPC model's physical trim values by name, each against the trim point read directly:
# a state from its place in x, an actuator position from u, the depth rate from the NED
# kinematics of the body velocity (z_dot = -u sin theta + v cos theta sin phi + w cos theta
# cos phi), a named output from the model's outputs.

@pytest.fixture(scope="module")
def dive(r1):
    return trim.trim_glide(r1, math.radians(-30), speed=0.4, depth=50.0)


def test_the_depth_rate_is_the_kinematic_sink_rate(dive):
    u, v, w, _p, _q, _r, phi, theta = dive.x[:8]
    z_dot = -u * math.sin(theta) + v * math.cos(theta) * math.sin(phi) + w * math.cos(theta) * math.cos(phi)
    assert z_dot > 0.1  # a 30 deg dive at 0.4 m/s sinks at about 0.2 m/s
    assert trim_value(dive, "depth_rate") == pytest.approx(z_dot, rel=1e-9)


def test_states_actuators_and_outputs_by_name(dive):
    assert trim_value(dive, "theta") == dive.x[7]
    assert trim_value(dive, "z") == dive.x[11]
    assert trim_value(dive, "lp_actual") == dive.u[1]
    assert trim_value(dive, "m0_actual") == dive.u[0]
    assert trim_value(dive, "speed") == pytest.approx(math.hypot(*dive.x[:3]), rel=1e-9)


# --- test_mpc_input_bounds --------------------------------------------------------
# The MPC's input bounds in physical units: Table 3's range, except the propeller, which
# runs forward only (reverse thrust leaves the model's domain).

@pytest.mark.parametrize("speed", [0.8, 1.5, 2.0])
def test_the_propeller_is_bounded_below_by_zero_and_the_rudders_by_table_3(r1, speed):
    tp = trim.trim_cruise(r1, speed)
    m = mpc.mpc_model(tp, 0.1, ("delta_h", "delta_v", "n"), ("z", "psi", "u"), {"theta": (-0.5, 0.5)})
    u_trim = np.array([tp.u_named[n] for n in ("delta_h", "delta_v", "n")])
    lo, hi = u_trim + m.s_u * m.u_lo, u_trim + m.s_u * m.u_hi
    lower, upper = dict(zip(CONTROL_NAMES, r1.limits.lower)), dict(zip(CONTROL_NAMES, r1.limits.upper))
    np.testing.assert_allclose(lo, [lower["delta_h"], lower["delta_v"], 0.0], atol=1e-12)
    np.testing.assert_allclose(hi, [upper["delta_h"], upper["delta_v"], upper["n"]], atol=1e-12)
    assert lower["n"] < 0 and math.isclose(lo[2], 0.0, abs_tol=1e-12)


# --- test_mpc_output_bounds_about_trim --------------------------------------------
# The MPC's soft output bounds are absolute values, turned into deviations about each
# output's own trim value: a bank-angle bound in a steady turn, a speed bound about the trim
# speed (not only depth and pitch).

INPUTS, TRACKED = ("delta_h", "delta_v", "n"), ("z", "psi", "u")


def test_bounds_on_bank_surge_and_speed_in_a_turn_are_taken_about_the_trim(r1):
    tp = trim.trim_turn(r1, n=13.3, radius=60.0)
    x = tp.x_named
    # the bounds' trim values read independently: the trim's state and the speed |v_b|
    speed = math.sqrt(x["u"] ** 2 + x["v"] ** 2 + x["w"] ** 2)
    assert abs(x["phi"]) > 1e-3  # a turn banks: a bound read as a deviation would be off
    bounds = {"phi": (-0.3, 0.25), "u": (1.0, 2.0), "speed": (1.2, 1.9), "theta": (-0.5, 0.5)}
    m = mpc.mpc_model(tp, 0.1, INPUTS, TRACKED, bounds)
    trim_of = {"phi": x["phi"], "u": x["u"], "speed": speed, "theta": x["theta"]}
    np.testing.assert_allclose(m.y_lo, [bounds[n][0] - trim_of[n] for n in m.constrained], atol=1e-9)
    np.testing.assert_allclose(m.y_hi, [bounds[n][1] - trim_of[n] for n in m.constrained], atol=1e-9)
    assert m.constrained == tuple(bounds)


def test_an_output_the_model_does_not_have_is_named_in_the_error(r1):
    tp = trim.trim_cruise(r1, 1.5)
    with pytest.raises(InputError, match=r"constrained: \['roll'\] not among"):
        mpc.mpc_model(tp, 0.1, INPUTS, TRACKED, {"roll": (-0.3, 0.3)})
    with pytest.raises(InputError, match=r"tracked: \['depth'\] not among"):
        mpc.mpc_model(tp, 0.1, INPUTS, ("depth", "psi", "u"), {})


# --- test_mpc_output_bound_shift --------------------------------------------------
# The QP's output bounds move with the deviation origin (a glide's trim depth moves with
# the dive: ``y_shift``): a vehicle at the model's trim is inside a 40-60 m depth band about
# a 50 m trim, and past it once the origin has moved 15 m either way; and the weights' length
# check names the counts the model needs.

@pytest.fixture(scope="module")
def qp(r1):
    tp = trim.trim_cruise(r1, 1.5, depth=50.0)
    m = mpc.mpc_model(tp, 0.1, ("delta_h", "delta_v", "n"), ("z", "psi", "u"), {"z": (40.0, 60.0)})
    return mpc.LinearMPC(m, mpc.MPCWeights(horizon=20))


@pytest.mark.parametrize("dz, inside", [(None, True), (0.0, True), (5.0, True), (-5.0, True),
                                        (15.0, False), (-15.0, False)])
def test_the_depth_band_moves_with_the_origin(qp, dz, inside):
    x0, u_prev, d = np.zeros(qp.nx), np.zeros(qp.nu), np.zeros(qp.nd)
    r = np.zeros(3)
    res = qp.solve(x0, u_prev, d, r, None if dz is None else np.array([dz]))
    assert res.solved
    if inside:
        assert res.path == "unconstrained" and res.max_slack == 0.0
    else:
        # 15 m past a band 10 m away: the plan gives up the bound by about 5 m at first
        # (the active set's exact optimum, its rows on their slacks)
        assert res.path == "active set" and 4.0 < res.max_slack <= 5.0 + 1e-3


def test_weights_of_the_wrong_length_are_named_with_the_counts_needed(qp):
    with pytest.raises(InputError, match=re.escape("MPC weights: q_y needs 3 values, r_du and r_u 3")):
        mpc.LinearMPC(qp.model, mpc.MPCWeights(horizon=20, q_y=(1.0, 1.0)))


# --- test_mpc_weight_lengths ------------------------------------------------------
# The MPC's weight-length check refuses each of r_du and r_u alone when it has the wrong
# number of entries (one per input), with the counts the model needs.

@pytest.fixture(scope="module")
def model(r1):
    tp = trim.trim_cruise(r1, 1.5, depth=50.0)
    return mpc.mpc_model(tp, 0.1, ("delta_h", "delta_v", "n"), ("z", "psi", "u"), {"z": (40.0, 60.0)})


@pytest.mark.parametrize("field", ["r_du", "r_u"])
def test_one_wrong_input_weight_is_refused(model, field):
    w = mpc.MPCWeights(horizon=20, **{field: (1.0, 1.0)})
    with pytest.raises(InputError, match=re.escape("MPC weights: q_y needs 3 values, r_du and r_u 3")):
        mpc.LinearMPC(model, w)
    assert mpc.LinearMPC(model, mpc.MPCWeights(horizon=20, **{field: (1.0, 1.0, 1.0)})).nu == 3


# --- test_mpc_without_output_bounds -----------------------------------------------
# An MPC with no constrained outputs (no soft bounds, so no slack variables): it builds,
# OSQP solves it with no slack reported, and its plan is the unconstrained optimum's when
# no input or rate bound binds (before, the empty output map failed inside numpy).

def test_an_mpc_without_output_bounds_solves_as_the_unconstrained_optimum(r1):
    tp = trim.trim_cruise(r1, 1.5)
    m = mpc.mpc_model(tp, 0.1, ("delta_h", "delta_v", "n"), ("z", "psi", "u"), {})
    assert m.C_c.shape == (0, m.A.shape[0]) and m.constrained == ()
    w = mpc.MPCWeights(horizon=10)
    by_osqp, exact = mpc.LinearMPC(m, w, shortcut=False), mpc.LinearMPC(m, w)
    assert by_osqp.nc == 0 and by_osqp.nz == 11 * by_osqp.nx + 10 * by_osqp.nu
    x0, u_prev, d = np.full(by_osqp.nx, 0.1), np.zeros(3), np.zeros(by_osqp.nd)
    r = np.array([1.0, 0.0, 0.0])  # 1 m of depth: no bound binds
    a, b = by_osqp.solve(x0, u_prev, d, r), exact.solve(x0, u_prev, d, r)
    assert a.path == "osqp" and b.path == "unconstrained" and a.solved and b.solved
    assert a.max_slack == 0.0
    np.testing.assert_allclose(a.plan, b.plan, atol=1e-4)
    # a 100 m step saturates the rate bounds: not the unconstrained optimum but the active
    # set's (OSQP's to its tolerance), and still no slack
    r_big = np.array([100.0, 0.0, 0.0])
    big, big_osqp = exact.solve(x0, u_prev, d, r_big), by_osqp.solve(x0, u_prev, d, r_big)
    assert big.path == "active set" and big.solved and big.max_slack == 0.0
    assert big_osqp.path == "osqp" and big_osqp.solved
    assert np.all(np.abs(big.plan[0] - u_prev) <= m.du_max + 1e-9)
    np.testing.assert_allclose(big.plan, big_osqp.plan, atol=2e-3)


# --- test_glide_mpc_depth_bound_shift ---------------------------------------------
# A glide MPC's depth deviations are taken from a reference that moves with the dive (it
# starts where the glide engages), so the QP's depth bounds, fixed in the model's trim depth,
# must be moved by how far that reference is from the trim depth: the supervisor hands the
# QP exactly that shift at every step (a cruise, whose reference is its trim depth, none).

def _recording(mpc, calls):
    solve = mpc.solve

    def recorded(*args):
        calls.append(None if len(args) < 5 or args[4] is None else np.array(args[4]))
        return solve(*args)

    return recorded


def test_the_glide_qp_gets_the_depth_references_distance_from_the_trim(r1, at_trim, monkeypatch):
    sc, tp, refs, meas = at_trim("glide_sawtooth", 1)
    a = autopilots.mpc_autopilot(r1, sc)
    meas = dataclasses.replace(meas, z=60.0)  # engaged 50 m below the trim's depth
    a.start(meas, refs, tp.u)
    dive = a.mpcs["dive"]
    model = dive.model
    calls: list = []
    monkeypatch.setattr(dive, "solve", _recording(dive, calls))
    for k in range(1, 4):
        a.step(k * sc.dt, meas, refs)
    j = model.constrained.index("z")
    z_trim = model.trim.x_named["z"]
    assert z_trim == pytest.approx(sc.initial_depth)
    for k, shift in enumerate(calls):  # the reference moves z_rate h [m] a step
        expected = np.zeros(len(model.constrained))
        expected[j] = 60.0 - z_trim + k * model.z_rate * model.h
        assert shift == pytest.approx(expected, abs=1e-9)
    assert len(calls) == 3


def test_a_cruise_qp_gets_no_shift(r1, at_trim, monkeypatch):
    sc, tp, refs, meas = at_trim("cruise_depth_step", 1)
    a = autopilots.mpc_autopilot(r1, sc)
    a.start(meas, refs, tp.u)
    mpc = a.mpcs[a.phase]
    calls: list = []
    monkeypatch.setattr(mpc, "solve", _recording(mpc, calls))
    a.step(sc.dt, meas, refs)
    assert calls == [None]
