"""Survivors of the mutation sample, each a behaviour no test had pinned: a heading step
across north judged as a heading (not a number line), a scheduled MPC starting on the
model nearest the measured speed, the glide MPC's depth bounds staying at the vehicle's
absolute range as its deviation origin moves, and the glide PID loops named for the
report's gains table."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from petrel_ctrl import autopilots
from petrel_ctrl import closed_loop as cl
from petrel_ctrl.control.interface import Measurement
from petrel_ctrl.control.mpc.supervisor import MPCAutopilot
from petrel_ctrl.scenario import bundled_scenario_text, load_scenario, loads_scenario
from petrel_ctrl.signals import STATE_INDEX


def test_a_heading_step_across_north_is_judged_as_a_20_deg_turn(r1):
    """350 -> 10 deg at t = 20 s, flown as a first-order turn (tau 5 s) to 370 deg as
    integrated: rise (10-90 %) 5 ln 9 = 11.0 s and 2 % settling 5 ln 50 = 19.6 s on the
    0.1 s samples, no overshoot, no steady error."""
    text = bundled_scenario_text("cruise_heading_step").replace(
        "heading_deg = [[0.0, 0.0], [20.0, 90.0]]", "heading_deg = [[0.0, 350.0], [20.0, 10.0]]")
    sc = loads_scenario(text.replace("heading_deg = 0.0", "heading_deg = 350.0", 1))
    t = np.arange(0.0, 200.0 + sc.dt / 2, sc.dt)
    n = len(t)
    psi_deg = np.where(t < 20.0, 350.0, 370.0 - 20.0 * np.exp(-(t - 20.0) / 5.0))
    x = np.zeros((n, 18))
    x[:, 0], x[:, STATE_INDEX["z"]], x[:, STATE_INDEX["psi"]] = 1.5, 20.0, np.radians(psi_deg)
    heading_ref = np.radians(np.where(t < 20.0, 350.0, 10.0))
    res = cl.ClosedLoopResult(t=t, x=x, u=np.zeros((n, 6)), scenario=sc.name, controller="synthetic",
                              refs={"depth": np.full(n, 20.0), "heading": heading_ref, "speed": np.full(n, 1.5)},
                              metrics={}, events={})
    m = cl._metrics(r1, sc, res)["heading_step"]
    assert m["rise_time_s"] == pytest.approx(11.0, abs=1e-6)
    assert m["settling_time_s"] == pytest.approx(19.6, abs=1e-6)
    assert m["overshoot_pct"] == 0.0
    assert m["steady_state_error_deg"] < 1e-9


SCHEDULE = ((1.0, "cruise@1"), (1.5, "cruise@1.5"), (2.0, "cruise@2"), (2.5, "cruise@2.5"))


@pytest.mark.parametrize("speed, expected", [(0.9, "cruise@1"), (1.7, "cruise@1.5"), (1.8, "cruise@2"),
                                             (2.4, "cruise@2.5"), (3.0, "cruise@2.5")])
def test_a_scheduled_mpc_starts_on_the_model_nearest_the_measured_speed(speed, expected):
    started = []
    ap = SimpleNamespace(mode="cruise", schedule=SCHEDULE, phase="cruise@1.5",
                         _init_estimate=lambda meas: started.append(ap.phase))
    MPCAutopilot.start(ap, SimpleNamespace(u=speed, z=20.0), None, None)
    assert ap.phase == expected and started == [expected]  # the estimate starts on that model


def test_the_glide_depth_bounds_stay_at_the_vehicles_absolute_range(r1):
    """The glide MPC measures depth from where it engaged (z_ref), its bounds from its trim
    depth: engaged at 80 m (inside the 10-100 m band: diving), the QP's depth bounds must
    still be the scenario's 0.5..300 m."""
    sc = load_scenario("glide_sawtooth")
    a = autopilots.mpc_autopilot(r1, sc)
    m = a.mpcs["dive"].model
    tp = m.trim
    i = STATE_INDEX
    meas = Measurement(z=80.0, phi=0.0, theta=float(tp.x[i["theta"]]), psi=0.0, u=float(tp.x[i["u"]]),
                       q=0.0, r=0.0, act=np.array(tp.u))
    a.start(meas, None, np.array(tp.u))
    assert a.phase == "dive" and a.z_ref == 80.0
    shift = a._y_shift(m)
    iz, ith = m.constrained.index("z"), m.constrained.index("theta")
    assert shift is not None and shift[ith] == 0.0
    depth = a.z_ref + np.array([m.y_lo[iz], m.y_hi[iz]]) - shift[iz]
    np.testing.assert_allclose(depth, [sc.mpc.depth_min, sc.mpc.depth_max], atol=1e-9)
    # at the trim's own depth nothing moves
    a.z_ref = float(tp.x[i["z"]])
    assert a._y_shift(m) is None


def test_the_glide_pid_loops_are_named_by_their_input_and_output(glide_design_r1):
    d = glide_design_r1
    names = {k: loop.name for k, loop in d.loops.items()}
    assert names == {"pitch dive": "pitch, dive (lp <- theta)", "heading dive": "heading, dive (gamma_r <- psi)",
                     "pitch climb": "pitch, climb (lp <- theta)", "heading climb": "heading, climb (gamma_r <- psi)"}
    assert all(row["loop"] == names[k] for k, row in zip(d.loops, (loop.summary() for loop in d.loops.values())))
