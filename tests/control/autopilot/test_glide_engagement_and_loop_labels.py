"""The glide PID engages bumpless (its first pitch command is the battery position it
finds, not the trim's), and an inner loop closed by close_loop_on keeps the plant's state
names (python-control prefixes them with the subsystem's name; an outer design and the
modal labels read them)."""

from __future__ import annotations

import numpy as np

from petrel_ctrl import autopilots, trim
from petrel_ctrl.control.interface import Measurement, References
from petrel_ctrl.control.tuning import close_loop_on, pid_tf
from petrel_ctrl.control.pid import PIDGains
from petrel_ctrl.linearization import linearize
from petrel_ctrl.scenario import load_scenario
from petrel_ctrl.signals import CONTROL_NAMES


def _at_trim(tp, psi):
    """A noise-free measurement of the glide trim ``tp`` at 50 m, heading ``psi`` [rad]."""
    x = tp.x_named
    return Measurement(z=50.0, phi=x["phi"], theta=x["theta"], psi=psi, u=x["u"], q=0.0, r=0.0,
                       act=np.array(tp.u))


def test_the_glide_pid_engages_bumpless_off_its_trim_battery_position(r1):
    sc = load_scenario("glide_sawtooth")
    a = autopilots.pid_autopilot(r1, sc)
    tp = a._trim()
    x = tp.x_named
    meas = _at_trim(tp, x["psi"])
    u0 = np.array(tp.u)
    ilp = CONTROL_NAMES.index("lp")
    u0[ilp] += 0.03  # the battery 3 cm forward of the trim's position
    a.start(meas, References(depth=float("nan"), heading=x["psi"], speed=float("nan")), u0)
    u = a.step(0.0, meas, References(depth=float("nan"), heading=x["psi"], speed=float("nan")))
    assert u[ilp] == u0[ilp]  # on its trim pitch, the loop holds the position it engaged at


def test_an_inner_loop_keeps_the_plants_state_names(r1):
    tp = trim.trim_cruise(r1, 1.5)
    sys = linearize(tp, drop=("x", "y"), actuators=True)
    closed = close_loop_on(sys, "delta_h", "theta", pid_tf(PIDGains(kp=-1.0, ki=-0.1)), "theta_cmd")
    labels = list(closed.state_labels)
    # python-control prefixes each subsystem's states with its name
    assert labels[: sys.nstates] == [f"plant_{s}" for s in sys.state_labels]
    assert labels[sys.nstates:] == ["controller_delta_h_pid0"]  # the PI's one state


def test_the_glide_heading_loop_flies_the_same_from_any_heading(r1):
    """A 0.3 rad heading step engaged at psi = 0 and at psi = 1.2 rad: the roll-mass
    commands are the same (the loop sees only the heading error; its measurement low-pass
    starts at the heading it engages at, not at 0)."""
    sc = load_scenario("glide_sawtooth")
    ig = CONTROL_NAMES.index("gamma_r")
    runs = []
    for psi0 in (0.0, 1.2):
        a = autopilots.pid_autopilot(r1, sc)
        tp = a._trim()
        refs = References(depth=float("nan"), heading=psi0 + 0.3, speed=float("nan"))
        meas = _at_trim(tp, psi0)
        a.start(meas, refs, np.array(tp.u))
        runs.append([a.step(0.5 * k, meas, refs)[ig] for k in range(5)])
    assert runs[0][0] != tp.u[ig]  # the step is being flown
    np.testing.assert_allclose(runs[1], runs[0], rtol=0, atol=1e-12)
