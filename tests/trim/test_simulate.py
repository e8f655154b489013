"""Open-loop simulator: independent integrators, bookkeeping and errors (issue 2)."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from petrel_ctrl import model
from petrel_ctrl import simulate as sim
from petrel_ctrl.errors import ControlLimitError, InputError, SimulationError
from petrel_ctrl.simulate import Segment, array_call, simulate, zoh_step


def test_matches_scipy_on_the_first_dive(r1):
    """CVODES through CasADi against scipy's DOP853 on the same right-hand side."""
    u = np.array([0.5, 0.05, 0.0, 0.0, 0.0, 0.0])
    res = simulate(r1, [Segment(duration=100.0, controls=u)], dt=1.0)
    f = model.dynamics(r1)
    ref = solve_ivp(lambda t, x: np.array(f(x, u)[0]).ravel(), (0, 100), sim.DEFAULT_X0,
                    method="DOP853", rtol=1e-11, atol=1e-12, t_eval=res.t)
    scale = np.maximum(np.abs(ref.y.T).max(axis=0), 1e-3)
    assert np.max(np.abs(res.x - ref.y.T) / scale) < 1e-5


def test_zoh_step_agrees_with_the_adaptive_integrator(r1):
    u = np.array([0.0, 0.0, 0.0, 13.3, -0.1, 0.3])
    res = simulate(r1, [Segment(duration=20.0, controls=u)], dt=0.1)
    step = sim.zoh_step(r1, 0.1)
    x = sim.DEFAULT_X0.copy()
    for _ in range(200):
        x = np.array(step(x, u)).ravel()
    scale = np.maximum(np.abs(res.x).max(axis=0), 1e-3)
    assert np.max(np.abs(x - res.x[-1]) / scale) < 1e-4


def test_result_channels_and_segments(r1):
    sched = [Segment(duration=10.0, controls={"n": 10.0}, label="a"),
             Segment(duration=5.0, controls={"n": 10.0, "delta_v": 0.3}, label="b")]
    res = simulate(r1, sched, dt=0.5)
    assert res.t[0] == 0.0 and res.t[-1] == pytest.approx(15.0)
    assert np.all(np.diff(res.t) > 0)
    assert [s[0] for s in res.segments] == ["a", "b"]
    b = res.segment("b")
    assert np.all(b["delta_v"][1:] == 0.3)
    assert res["n"][0] == 10.0 and res["delta_v"][0] == 0.0
    # speed carries the documented V_EPS = 1e-6 m/s regularisation: 5e-9 relative at 0.01 m/s
    np.testing.assert_allclose(res["speed"], np.linalg.norm(res.x[:, :3], axis=1), rtol=1e-8)
    with pytest.raises(KeyError, match="unknown channel"):
        res["nope"]


def test_heading_stop(r1):
    seg = Segment(duration=300.0, controls={"n": 13.3, "delta_v": 0.78},
                  until_heading_change_rad=np.pi, label="half")
    res = simulate(r1, [Segment(duration=20, controls={"n": 13.3}), seg], dt=0.05)
    turn = res.segment("half")
    assert abs(turn["psi"][-1] - turn["psi"][0]) >= np.pi
    assert abs(turn["psi"][-2] - turn["psi"][0]) < np.pi


def test_out_of_range_control_is_an_error_not_a_clip(r1):
    with pytest.raises(ControlLimitError, match=r"n = 18 rev/s is outside its Table 3 range \[-17, 17\]"):
        simulate(r1, [Segment(duration=1.0, controls={"n": 18.0})])
    with pytest.raises(ControlLimitError, match=r"unknown control\(s\) \['rudder'\]"):
        simulate(r1, [Segment(duration=1.0, controls={"rudder": 0.1})])


@pytest.mark.parametrize("kw, match", [
    ({"dt": 0.0}, r"dt = 0\.0 s: expected a value > 0 s"),
    ({"x0": np.full(12, np.nan)}, "expected 12 finite numbers"),
    ({"pitch_limit_deg": 95.0}, r"pitch_limit_deg = 95\.0"),
])
def test_bad_simulation_arguments(r1, kw, match):
    with pytest.raises(SimulationError, match=match):
        simulate(r1, [Segment(duration=1.0, controls={})], **kw)


def test_bad_segment():
    with pytest.raises(SimulationError, match=r"duration = -1\.0 s"):
        Segment(duration=-1.0, controls={})


def test_integrator_failure_reports_time_state_and_input(r1):
    # a real CVODES failure: a step budget far below what a 100 s sample needs
    with pytest.raises(SimulationError, match=r"segment 'x' starting at t = 0\.000 s \(state: u=0\.01.*"
                                              r"input: m0=0\.2.*\): CVODES returned CV_TOO_MUCH_WORK: the step budget ran out "
                                              r"\(max_steps = 3 per sample\)$"):
        simulate(r1, [Segment(duration=100.0, controls={"m0": 0.2}, label="x")], dt=100.0, max_steps=3)


@pytest.mark.parametrize("bad", [0, -5, 2.5, True])
def test_bad_step_budget(r1, bad):
    with pytest.raises(SimulationError, match=r"max_steps = .*: expected an integer in \[1, 1000000000\]"):
        simulate(r1, [Segment(duration=1.0, controls={})], max_steps=bad)


def test_actuators_respect_rate_and_range(r1):
    res = simulate(r1, [Segment(duration=3.0, controls={"n": 5.0}),
                        Segment(duration=10.0, controls={"n": 5.0, "delta_h": 0.7, "delta_v": -0.7})],
                   actuators=True, dt=0.05)
    dh = res["delta_h_actual"]
    rate = np.abs(np.diff(dh)) / np.diff(res.t)
    assert rate.max() <= r1.actuators.rate[4] * (1 + 1e-6)
    assert rate.max() > 0.9 * r1.actuators.rate[4]  # it does saturate
    assert np.all(dh <= 0.7 + 1e-9) and dh[-1] == pytest.approx(0.7, abs=1e-3)
    assert res["n_actual"][-1] == pytest.approx(5.0, rel=1e-6)


def test_open_and_closed_loop_results_are_one_time_series_type(r1, tmp_path):
    """SimResult and ClosedLoopResult are both TimeSeries: the same named channels with
    units, the same python-control view, the same files, and .plot()."""
    from petrel_ctrl import closed_loop as cl
    from petrel_ctrl.autopilots import pid_autopilot
    from petrel_ctrl.scenario import load_scenario
    from petrel_ctrl.timeseries import TimeSeries

    op = simulate(r1, [Segment(duration=50.0, controls={"m0": 0.5, "lp": 0.05})])
    sc = load_scenario("cruise_heading_step")
    cl_res = cl.run(r1, sc, pid_autopilot(r1, sc), duration=10.0)
    for res, extra in ((op, "path_angle"), (cl_res, "heading_ref")):
        assert isinstance(res, TimeSeries)
        ch = res.channels
        assert ch["theta"] == "rad" and ch["n"] == "rev/s" and extra in ch
        resp = res.to_response()
        k = list(resp.output_labels).index(extra)
        np.testing.assert_array_equal(resp.outputs[k], res[extra])
        npz = np.load(res.save(tmp_path / f"{type(res).__name__}.npz"))
        np.testing.assert_array_equal(npz["theta"], res["theta"])
        assert res.plot(("z", "theta")) is not None
    assert op.channels["path_angle"] == "rad" and "m0_actual" not in op.channels  # no actuators simulated
    with pytest.raises(KeyError, match="unknown channel 'nope'"):
        op["nope"]


# --- test_array_call --------------------------------------------------------------
# simulate.array_call: CasADi's function buffer gives F's own numbers, bit for bit, in
# new arrays; a wrong call is refused by name.

def test_the_closed_loop_step_is_f_itself_bit_for_bit(r1):
    F = zoh_step(r1, 0.1, actuators=True, substeps=4, current=True)
    f = array_call(F)
    rng = np.random.default_rng(4)
    outs = []
    for _ in range(20):
        x = np.r_[rng.uniform(0.5, 2.0), rng.normal(0, 0.1, 17)]
        u = rng.normal(0, 0.2, 6)
        c = rng.uniform(0, 0.3, F.size1_in(2))
        got = f(x, u, c)
        assert np.array_equal(got, np.array(F(x, u, c)).ravel())
        outs.append(got)
    # each call's result is its own array (the buffer is not handed out)
    assert not any(np.shares_memory(outs[0], o) for o in outs[1:])
    assert not np.array_equal(outs[0], outs[1])


def test_a_wrong_call_is_refused_by_name():
    x = ca.SX.sym("x", 3)
    f = array_call(ca.Function("G", [x, ca.SX.sym("p")], [2 * x]))
    np.testing.assert_array_equal(f([1.0, 2.0, 3.0], 0.0), [2.0, 4.0, 6.0])
    with pytest.raises(InputError, match=r"G: 1 argument\(s\) given, expected 2"):
        f([1.0, 2.0, 3.0])
    with pytest.raises(InputError, match=r"G: argument 0 \(i0\) has 2 values, expected 3"):
        f([1.0, 2.0], 0.0)
    s = ca.SX.sym("s", ca.Sparsity.diag(3))
    with pytest.raises(InputError, match="H has a sparse input or output"):
        array_call(ca.Function("H", [s], [s]))
