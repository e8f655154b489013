"""The MPC's second QP backend, DAQP on the QP condensed onto its dynamics' null space
(issue 37, item 4): on the constrained steps of real closed loops its optimum is Clarabel's
(an interior-point solver, tests/qp_reference.py) and meets every bound; flown on a plant
that is not the design model through a large step it keeps the limits and solves every
step; it is reproducible from a fresh copy; a backend that does not exist is refused."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.sparse as sp

from petrel_ctrl import autopilots
from petrel_ctrl import closed_loop as cl
from petrel_ctrl.campaign.spec import perturbed_plant
from petrel_ctrl.errors import InputError, ScenarioError
from petrel_ctrl.scenario import MPCOptions, load_scenario
from qp_reference import clarabel_qp


def _daqp(sc):
    return dataclasses.replace(sc, mpc=dataclasses.replace(sc.mpc, qp_backend="daqp"))


def _recorded(vehicle, sc, duration):
    a = autopilots.mpc_autopilot(vehicle, sc)
    M = a.mpcs[next(iter(a.mpcs))]
    steps, solve = [], M.solve

    def record(*args, **kw):
        res = solve(*args, **kw)
        steps.append((args, res, None if M.last_z is None else M.last_z.copy()))
        return res

    M.solve = record
    run = cl.run(vehicle, sc, a, duration=duration)
    return M, steps, run


@pytest.mark.parametrize("name", ["cruise_depth_heading", "glide_sawtooth"])
def test_the_daqp_optimum_is_clarabels_on_the_constrained_steps(name, r1):
    sc = _daqp(load_scenario(name))
    M, steps, _ = _recorded(r1, sc, 150.0 if sc.mode == "cruise" else 900.0)
    dense = [(a, z) for a, r, z in steps if r.path == "daqp"]
    assert len(dense) >= 5, [r.path for _, r, _ in steps][:50]
    for args, z in dense[:: max(1, len(dense) // 8)]:
        P, q, A, l, u = M.qp_matrices(*args)  # the glide's output bounds move with its depth (y_shift)
        ref = clarabel_qp(P, q, A, l, u)
        Az = A @ z
        assert np.all(Az <= u + 1e-8) and np.all(Az >= l - 1e-8)
        Pf = sp.triu(P).toarray()
        Pf = Pf + np.triu(Pf, 1).T
        obj = lambda x: 0.5 * x @ Pf @ x + q @ x  # noqa: E731
        assert obj(z) <= obj(ref) + 1e-7 * max(1.0, abs(obj(ref)))
        np.testing.assert_allclose(z[M._u_all], ref[M._u_all], atol=1e-5)


def test_a_large_step_on_a_perturbed_reading_b_plant_keeps_the_limits(r1, reading_b, tmp_path):
    sc = load_scenario("cruise_depth_heading")
    sc = _daqp(dataclasses.replace(sc, depth_ref=((0.0, 10.0), (5.0, 70.0)),
                                   heading_ref_deg=((0.0, 0.0), (5.0, 170.0)), duration=200.0))
    rng = np.random.default_rng(371)  # a plant no design saw
    keys = ("viscous.Z_alpha", "viscous.M_alpha", "viscous.M_q", "viscous.N_dv")
    plant = perturbed_plant(reading_b, tuple((k, getattr(reading_b.viscous, k.split(".")[1]) * f)
                                             for k, f in zip(keys, rng.uniform(0.7, 1.3, len(keys)))))
    res = cl.run(plant, sc, autopilots.mpc_autopilot(r1, sc))
    ev = res.events
    assert ev["not_solved"] == 0 and ev["solved_daqp"] > 20, ev
    assert np.all(np.isfinite(res.x)) and np.all(np.isfinite(res.u))
    assert res.metrics["max_limit_violation"] == 0.0
    rate = np.array(plant.actuators.rate) * sc.dt
    assert np.all(np.abs(np.diff(res.u, axis=0)) <= rate * (1 + 1e-6) + 1e-9)
    assert np.degrees(np.max(np.abs(res["theta"]))) <= sc.pitch_bound_deg + 1.0


def test_a_fresh_copy_flies_as_a_new_controller(r1):
    sc = _daqp(load_scenario("cruise_depth_step"))
    runs = [cl.run(r1, sc, autopilots.mpc_autopilot(r1, sc), duration=80.0) for _ in range(2)]
    np.testing.assert_array_equal(runs[0].u, runs[1].u)
    assert runs[0].events["solved_daqp"] > 0


def test_a_backend_that_does_not_exist_is_refused(r1):
    with pytest.raises(ScenarioError, match=r"mpc.qp_backend = 'fast': expected 'osqp' or 'daqp'"):
        MPCOptions(qp_backend="fast")
    M = autopilots.mpc_autopilot(r1, load_scenario("cruise_depth_step")).mpcs["cruise"]
    with pytest.raises(InputError, match="expected 'osqp' or 'daqp'"):
        M.use_backend("gurobi")
