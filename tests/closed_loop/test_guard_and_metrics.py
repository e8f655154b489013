"""The closed loop's guard and its glide, energy and actuator metrics on synthetic
histories whose answers are known (closed_loop.Guard, closed_loop._metrics,
closed_loop.limit_violation)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from petrel_ctrl import closed_loop as cl
from petrel_ctrl.errors import InputError
from petrel_ctrl.scenario import load_scenario
from petrel_ctrl.signals import STATE_INDEX


@pytest.mark.parametrize("kwargs, match", [
    ({"pitch_max_deg": 0.0}, r"Guard\.pitch_max_deg = 0\.0 deg: expected a value in \(0, 85\] deg"),
    ({"pitch_max_deg": 85.5}, r"Guard\.pitch_max_deg = 85\.5"),
    ({"depth_min": 10.0, "depth_max": 10.0}, r"Guard\.depth_min = 10\.0 m must be < depth_max = 10\.0 m"),
    ({"speed_max": 0.0}, r"Guard\.speed_max = 0\.0 m/s: expected a value > 0"),
])
def test_a_bad_guard_is_refused_by_name(kwargs, match):
    with pytest.raises(InputError, match=match):
        cl.Guard(**kwargs)


def test_the_guard_says_which_bound_a_state_leaves_by():
    g = cl.Guard(pitch_max_deg=80.0, depth_min=-1.0, depth_max=300.0, speed_max=3.0)
    assert cl.Guard(pitch_max_deg=85.0) == cl.Guard()  # the model's own domain by default
    x = np.zeros(18)
    x[0], x[STATE_INDEX["z"]] = 1.5, 50.0
    assert g.violation(x) is None
    for key, value, why in (("theta", math.radians(80.5), "|pitch| = 80.5 deg > 80 deg"),
                            ("theta", -math.radians(80.5), "|pitch| = 80.5 deg > 80 deg"),
                            ("z", 300.5, "depth 300.5 m outside [-1, 300] m"),
                            ("z", -1.5, "depth -1.5 m outside [-1, 300] m"),
                            ("u", math.nan, "non-finite state"),
                            ("r", math.inf, "non-finite state")):
        y = x.copy()
        y[STATE_INDEX[key]] = value
        assert g.violation(y) == why
    y = x.copy()
    y[:3] = [2.0, 2.0, 1.2]  # |v| = 3.07 m/s
    assert g.violation(y) == "speed 3.07 m/s > 3 m/s"
    # on the bounds is inside
    for key, value in (("theta", math.radians(80.0)), ("z", 300.0), ("z", -1.0)):
        y = x.copy()
        y[STATE_INDEX[key]] = value
        assert g.violation(y) is None
    y = x.copy()
    y[:3] = [3.0, 0.0, 0.0]
    assert g.violation(y) is None


def _result(sc, t, x, u, events=None):
    return cl.ClosedLoopResult(t=t, x=x, u=u, scenario=sc.name, controller="synthetic",
                               refs={"depth": np.full(len(t), np.nan),
                                     "heading": np.full(len(t), math.radians(sc.glide.heading_deg)),
                                     "speed": np.full(len(t), np.nan)},
                               metrics={}, events=events or {})


def test_glide_metrics_of_a_known_sawtooth(r1):
    """A dive at a constant -0.5 rad of pitch with no attack angle (path -28.65 deg against
    the scenario's 30) that overshoots the 100 m bottom by 4 m and the 10 m top by 2 m."""
    sc = load_scenario("glide_sawtooth")
    h = sc.dt
    t = np.arange(0.0, 600.0 + h / 2, h)
    n = len(t)
    x = np.zeros((n, 18))
    x[:, 0] = 1.0
    x[:, STATE_INDEX["theta"]] = -0.5
    x[:, STATE_INDEX["psi"]] = math.radians(sc.glide.heading_deg) + math.radians(2.0)  # 2 deg off
    z = np.full(n, 50.0)
    z[(t >= 100) & (t < 110)] = 104.0   # 20 samples 4 m below the bottom
    z[(t >= 200) & (t < 205)] = 8.0     # 10 samples 2 m above the top
    x[:, STATE_INDEX["z"]] = z
    x[:, 12] = 0.5                      # m0 actual: constant, no pumping
    events = {"switches": [{"t": 20.0, "to": "climb"}, {"t": 40.0, "to": "dive"}, {"t": 60.0, "to": "dive"}]}
    m = cl._metrics(r1, sc, _result(sc, t, x, np.zeros((n, 6)), events))
    assert m["depth_overshoot_bottom_m"] == pytest.approx(4.0)
    assert m["depth_rmse_m"] == pytest.approx(math.sqrt((20 * 16.0 + 10 * 4.0) / n))
    assert m["yos_completed"] == 2
    # steady: t > 150 s and no switch in the 150 s before (the last switch is at 60 s)
    assert m["glide_angle_error_deg"] == pytest.approx(30.0 - math.degrees(0.5), rel=1e-9)
    assert m["heading_rmse_deg"] == pytest.approx(2.0, rel=1e-9)
    assert m["heading_final_error_deg"] == pytest.approx(2.0, rel=1e-9)
    assert m["energy_propeller_J"] == 0.0 and m["energy_buoyancy_J"] == 0.0
    assert m["max_limit_violation"] == 0.0


def test_energy_and_travel_of_known_actuator_histories(r1):
    sc = load_scenario("glide_sawtooth")
    h = sc.dt
    t = np.arange(0.0, 100.0 + h / 2, h)
    n = len(t)
    x = np.zeros((n, 18))
    x[:, 0] = 1.0
    x[:, STATE_INDEX["z"]] = 40.0
    x[:, 12] = np.linspace(0.5, -0.5, n)  # pumping 1 kg of ballast out at 40 m
    x[:, 13] = 0.1 * np.sin(t / 10)       # lp
    x[:, 15] = 10.0                       # n: 10 rev/s throughout
    m = cl._metrics(r1, sc, _result(sc, t, x, np.zeros((n, 6))))
    v = r1
    P = 2 * math.pi * v.propeller.C_T * v.environment.rho * 10.0**3 * v.geometry.D**5
    assert m["energy_propeller_J"] == pytest.approx(P * (n - 1) * h, rel=1e-12)
    assert m["energy_buoyancy_J"] == pytest.approx(v.environment.g * 40.0 * 1.0, rel=1e-9)
    assert m["actuator_travel"]["m0_kg"] == pytest.approx(1.0, rel=1e-9)
    assert m["actuator_travel"]["lp_m"] == pytest.approx(np.sum(np.abs(np.diff(x[:, 13]))), rel=1e-12)
    assert m["actuator_travel"]["n_revps"] == 0.0
    # taking ballast in (m0 rising) costs nothing here: the pump works only to push water out
    x[:, 12] = x[::-1, 12]
    assert cl._metrics(r1, sc, _result(sc, t, x, np.zeros((n, 6))))["energy_buoyancy_J"] == 0.0


def test_limit_violation_known_answers(r1):
    lo, hi = np.array(r1.limits.lower), np.array(r1.limits.upper)
    rate = np.array(r1.actuators.rate)
    A = np.zeros((3, 6))
    assert cl.limit_violation(r1, A, 0.1) == 0.0
    B = A.copy()
    B[1, 4] = hi[4] + 0.1 * (hi[4] - lo[4])          # rudder 10 % of its range past the top
    B[2, 4] = B[1, 4]
    assert cl.limit_violation(r1, B, 1e3) == pytest.approx(0.1, rel=1e-9)
    C = A.copy()
    C[1, 3] = 1.5 * rate[3] * 0.1                    # thrust changed at 1.5 times its rate
    assert cl.limit_violation(r1, C, 0.1) == pytest.approx(0.5, rel=1e-9)
    D = A.copy()
    D[2, 0] = lo[0] - 1e-12                          # round-off past a limit is none
    assert cl.limit_violation(r1, D, 1e3) == 0.0
    assert cl.limit_violation(r1, A[:1], 0.1) == 0.0  # one sample: no rate to judge
    E = A[:1].copy()
    E[0, 1] = hi[1] + 0.25 * (hi[1] - lo[1])
    assert cl.limit_violation(r1, E, 0.1) == pytest.approx(0.25, rel=1e-9)
