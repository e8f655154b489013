"""The LQI kind's own promises, beyond the contract every kind keeps (tests/kinds/test_kinds.py):
its gain is the LQR of the integrator-augmented model (against python-control's dlqr, an
independent Riccati solver), the integrators neither wind up under the governor nor when
clipped, the depth governor holds the pitch inside the scenario's bound on the design model
and off it, and a glide inflection is rate-continuous."""

from __future__ import annotations

import dataclasses
import math

import control
import numpy as np
import pytest
import scipy.linalg

from petrel_ctrl import autopilots, closed_loop, kinds
from petrel_ctrl.errors import InputError
from petrel_ctrl.kinds.lqi import PITCH_MARGIN_DEG, LQIWeights, design_phase
from petrel_ctrl.scenario import load_scenario
from petrel_ctrl.signals import CONTROL_NAMES, STATE_INDEX

LQI = kinds.get("lqi")


def test_the_gain_is_python_controls_dlqr_of_the_augmented_model(r1):
    sc = load_scenario("cruise_depth_heading")
    m = autopilots.mpc_models(r1, sc)["cruise"]
    w = LQIWeights.cruise()
    ph = design_phase(m, "cruise", w, np.full(len(m.measured), 0.01))
    nx, nu = m.B.shape
    C_i = m.C_y  # cruise integrates every tracked output (z, psi, u), in the model's order
    A = np.block([[m.A, np.zeros((nx, 3))], [m.h * C_i, np.eye(3)]])
    B = np.vstack([m.B, np.zeros((3, nu))])
    Q = scipy.linalg.block_diag(m.C_y.T @ np.diag(w.q_y) @ m.C_y + w.q_reg * np.eye(nx),
                                np.diag(np.array(w.q_y) / np.array(w.t_i) ** 2))
    K, _, poles = control.dlqr(A, B, 0.5 * (Q + Q.T), np.diag(np.array(w.r_u) * m.s_u**2))
    assert np.allclose(np.hstack([ph.K_x, ph.K_q]), K, rtol=1e-6, atol=1e-9 * np.max(np.abs(K)))
    assert np.max(np.abs(poles)) < 1.0
    # Pi puts each reference into its own state: a depth reference of 1 m is the depth state
    assert ph.Pi[m.states.index("z"), 0] * m.s_x[m.states.index("z")] == pytest.approx(1.0)


def test_weights_are_checked():
    with pytest.raises(InputError, match=r"^LQIWeights.t_i = \(0.0,\): expected a 1-D array of values > 0 s"):
        LQIWeights(q_y=(1.0,), t_i=(0.0,), r_u=(1.0,))
    with pytest.raises(InputError, match=r"^LQIWeights.q_y = \(-1.0,\)"):
        LQIWeights(q_y=(-1.0,), t_i=(1.0,), r_u=(1.0,))


def test_weights_of_the_wrong_length_are_named(r1):
    m = autopilots.mpc_models(r1, load_scenario("cruise_depth_step"))["cruise"]
    w = dataclasses.replace(LQIWeights.cruise(), t_i=(10.0,))
    with pytest.raises(InputError, match=r"^LQIWeights.t_i = \(10.0,\): expected 3 values for the cruise model"):
        design_phase(m, "cruise", w, np.full(len(m.measured), 0.01))


def test_it_takes_no_gains_file_or_schedule(r1):
    sc = load_scenario("cruise_depth_step")
    with pytest.raises(InputError, match="^gains: a gains file holds PID gains"):
        LQI.build(r1, sc, gains=object())
    with pytest.raises(InputError, match="^schedule = True: the LQI"):
        LQI.build(r1, sc, schedule=True)
    assert LQI.scheduled(dataclasses.replace(sc, mpc=dataclasses.replace(sc.mpc, schedule=True))) is False


def test_a_governed_channel_is_not_integrated_and_the_depth_target_moves_at_its_rate(r1, at_trim):
    sc, tp, refs, meas = at_trim("cruise_depth_heading")
    ap = LQI.build(r1, sc)
    ap.start(meas, refs, tp.u)
    big = dataclasses.replace(refs, depth=refs.depth + 50.0, heading=refs.heading + math.radians(90.0))
    iz, ipsi = ap.phases["cruise"].integrated.index("z"), ap.phases["cruise"].integrated.index("psi")
    targets, unclipped = [], 0
    for k in range(60):
        q0, clipped0 = ap.q.copy(), ap.events["clipped"]
        ap.step(k * sc.dt, meas, big)
        targets.append(ap.z_target)
        if ap.events["clipped"] == clipped0:  # no back-calculation this sample
            unclipped += 1
            assert ap.q[iz] == q0[iz] and ap.q[ipsi] == q0[ipsi]  # both governed: not integrated
    assert unclipped >= 10
    steps = np.diff(targets)
    assert np.allclose(steps, ap.depth_rate_max * sc.dt)  # the target walks at the rate, no faster
    bound = sc.pitch_bound_deg
    speed = float(tp.x[STATE_INDEX["u"]])
    assert ap.depth_rate_max == pytest.approx(speed * math.sin(math.radians(bound - PITCH_MARGIN_DEG)), rel=1e-3)
    assert ap.events["reference_governed"] >= 60 and ap.events["heading_governed"] == 60


def test_clipped_commands_bleed_the_integrators(r1, at_trim):
    """Held at a measurement the commands cannot correct (a vehicle 3 m too deep), the
    commands sit on a rate or range limit and the back-calculation keeps the integrators
    bounded; without it they grow at h x 3 m per sample."""
    sc, tp, refs, meas = at_trim("cruise_depth_step")
    ap = LQI.build(r1, sc)
    ap.start(meas, refs, tp.u)
    deep = dataclasses.replace(meas, z=meas.z + 3.0)  # within the 8 m leash: not governed
    iz = ap.phases["cruise"].integrated.index("z")
    for k in range(600):
        ap.step(k * sc.dt, deep, refs)
    assert ap.events["clipped"] > 0
    assert abs(ap.q[iz]) < 0.5 * 600 * sc.dt * 3.0


@pytest.mark.parametrize("plant", ["r1", "reading_b"])
def test_a_large_depth_step_stays_inside_the_pitch_bound(request, r1, plant):
    """Designed on R1, a 60 m dive (the governor's rate, not the leash, sets the pitch) on
    R1 and on reading B: |pitch| inside the scenario's bound, the depth reached."""
    pv = request.getfixturevalue(plant)
    sc = load_scenario("cruise_depth_step")
    d0 = sc.depth_ref[0][1]
    sc = dataclasses.replace(sc, depth_ref=((0.0, d0), (5.0, d0 + 60.0)))
    res = closed_loop.run(pv, sc, LQI.build(r1, sc), duration=250.0)
    theta = np.degrees(np.abs(res.x[:, STATE_INDEX["theta"]]))
    assert np.max(theta) < sc.pitch_bound_deg
    assert abs(res.x[-1, STATE_INDEX["z"]] - (d0 + 60.0)) < 1.0


@pytest.mark.slow
def test_a_glide_inflection_is_rate_continuous_and_the_heading_held(r1, reading_b):
    """Through the sawtooth's inflections (designed on R1, flown on reading B): every
    command within its rate per sample of the last, the heading within the spec."""
    sc = load_scenario("glide_sawtooth")
    res = closed_loop.run(reading_b, sc, LQI.build(r1, sc))
    U = np.asarray(res.u)
    rate = np.asarray(r1.actuators.rate) * sc.dt
    assert len(res.events["switches"]) >= 2
    assert np.all(np.abs(np.diff(U, axis=0)) <= rate * (1 + 1e-9) + 1e-12)
    assert res.metrics["heading_final_error_deg"] <= sc.spec.heading_tol_deg
    assert np.max(U[:, CONTROL_NAMES.index("m0")]) <= r1.limits.upper[CONTROL_NAMES.index("m0")]
