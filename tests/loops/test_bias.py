"""Sensor bias to steady offset (petrel_ctrl.loops.bias): the offsets equal the closed
loop's steady state solved from its state-space equations, the review judges them against
their floors, and a glide's depth is reported, not judged."""

from __future__ import annotations

import math

import numpy as np
import pytest

from petrel_ctrl import kinds
from petrel_ctrl.loops import bias as lb
from petrel_ctrl.scenario import load_scenario


def _steady_outputs(plant, ctrl, b):
    """The true measured outputs' steady deviation under a constant bias b on the sensors,
    from the closed loop's equations: y = C x, u = Ck xk + Dk (y + b), xk+ = Ak xk + Bk (y + b)."""
    iu = [list(plant.input_labels).index(c) for c in ctrl.commands]
    iy = [list(plant.output_labels).index(m) for m in ctrl.measured]
    Ap, Bp, Cp = np.asarray(plant.A), np.asarray(plant.B)[:, iu], np.asarray(plant.C)[iy]
    F = ctrl.feedback
    Ak, Bk, Ck, Dk = (np.asarray(x) for x in (F.A, F.B, F.C, F.D))
    n, nk = len(Ap), len(Ak)
    M = np.block([[np.eye(n) - Ap - Bp @ Dk @ Cp, -Bp @ Ck], [-Bk @ Cp, np.eye(nk) - Ak]])
    x = np.linalg.solve(M, np.concatenate([Bp @ Dk @ b, Bk @ b]))
    return Cp @ x[:n]


@pytest.mark.parametrize("kind, scenario", [("pid", "cruise_depth_heading"), ("mpc", "glide_sawtooth"),
                                            ("lqi", "cruise_depth_heading")])
def test_offsets_are_the_closed_loops_steady_state(r1, kind, scenario):
    sc = load_scenario(scenario)
    d = kinds.get(kind).design_loops(r1, sc, r1)[0]
    off = lb.bias_offsets(d.plant, d.controller, omega=1e-9)
    m = d.controller.measured
    for j, s in enumerate(m):
        b = np.zeros(len(m))
        b[j] = lb.SENSOR_BIAS[s]
        y = _steady_outputs(d.plant, d.controller, b)
        for i, out in enumerate(m):
            assert off[(out, s)] == pytest.approx(abs(y[i]), rel=1e-4, abs=1e-5 * b[j])


def test_integral_action_passes_each_sensors_own_bias_through(r1):
    # the PID integrates depth, heading and speed: each reads its own sensor's bias as an error
    d = kinds.get("pid").design_loops(r1, load_scenario("cruise_depth_heading"), r1)[0]
    off = lb.bias_offsets(d.plant, d.controller)
    for out in ("z", "psi", "u"):
        assert off[(out, out)] == pytest.approx(lb.SENSOR_BIAS[out], rel=1e-3)


def test_the_check_grades_against_the_floors_and_reports_a_glides_depth(r1, monkeypatch):
    sc = load_scenario("glide_sawtooth")
    d = kinds.get("mpc").design_loops(r1, sc, r1)[0]
    status, value, limit, detail = lb.bias_check_inputs(d.plant, d.controller, sc)
    assert status == "pass" and 0 < value <= 1 and "z 0.5 m/2 m" in limit
    assert "z is not regulated in a glide (not judged)" in detail
    # judged directly: a bias making the heading offset 3 deg warns, 6 deg fails
    off = lb.bias_offsets(d.plant, d.controller)
    psi_from = max((k for k in off if k[0] == "psi" and k[1] != "psi"), key=off.get)
    for deg, want in ((3.0, "warn"), (6.0, "fail")):
        scale = math.radians(deg) / off[psi_from]
        monkeypatch.setitem(lb.SENSOR_BIAS, psi_from[1], lb.SENSOR_BIAS[psi_from[1]] * scale)
        assert lb.bias_check_inputs(d.plant, d.controller, sc)[0] == want
        monkeypatch.undo()
