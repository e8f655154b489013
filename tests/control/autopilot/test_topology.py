"""The PID loop topology is data, and everything wired from it agrees with it: the table's
signals exist, every cascade has its inner loop, the tuner's loops, the autopilots' PIDs and
their limits, and the LTI form's inputs and outputs are the table's."""

from __future__ import annotations

import math

import pytest

from petrel_ctrl import autopilots, kinds
from petrel_ctrl.control.autopilot import topology
from petrel_ctrl.errors import InputError
from petrel_ctrl.loops import pid_controller
from petrel_ctrl.scenario import load_scenario
from petrel_ctrl.signals import CONTROL_NAMES, STATE_NAMES

PHASES = {"cruise": ("cruise",), "glide": ("dive", "climb")}
SCENARIO = {"cruise": "cruise_depth_step", "glide": "glide_sawtooth"}


@pytest.mark.parametrize("mode", ["cruise", "glide"])
def test_the_table_names_real_signals_and_every_cascade_closes(mode):
    commands = {lp.command for lp in topology.LOOPS[mode]}
    for lp in topology.LOOPS[mode]:
        assert lp.sensor in STATE_NAMES and (lp.rate is None or lp.rate in STATE_NAMES)
        assert lp.drives_actuator == (lp.command in CONTROL_NAMES)
        if lp.reference.startswith("ref:"):
            assert lp.reference[4:] in STATE_NAMES
        else:  # an inner loop: its set-point is an outer loop's command
            assert lp.reference in commands and topology.outer_loop(mode, lp).command == lp.reference
        if not lp.drives_actuator:
            assert topology.inner_loop(mode, lp).reference == lp.command
    # every actuator is commanded by at most one loop
    actuators = [lp.command for lp in topology.actuator_loops(mode)]
    assert len(actuators) == len(set(actuators))


@pytest.mark.parametrize("mode", ["cruise", "glide"])
def test_design_autopilot_and_lti_form_are_wired_from_the_table(r1, mode):
    sc = load_scenario(SCENARIO[mode])
    design = autopilots.pid_design(r1, sc)
    ap = kinds.get("pid").build(r1, sc)
    keys = {topology.gains_key(lp, ph) for lp in topology.LOOPS[mode] for ph in PHASES[mode]}
    assert set(design.loops) == keys == set(ap.pids)
    for ph in PHASES[mode]:
        for lp in topology.actuator_loops(mode):
            pid = ap.pids[topology.gains_key(lp, ph)]
            lo, hi = r1.limits.bounds(lp.command)
            # Table 3's limits (the propeller forward only; the roll mass within the settings' angle)
            if lp.command == "n":
                lo = 0.0
            if lp.command == "gamma_r":
                g = math.radians(ap.gains.settings.gamma_r_max_deg)
                lo, hi = max(lo, -g), min(hi, g)
            assert (pid.limits.u_min, pid.limits.u_max) == (lo, hi)
            assert pid.limits.rate_max == r1.actuators.rate[CONTROL_NAMES.index(lp.command)]
        K = pid_controller(design, ph if mode == "glide" else "dive")
        table = topology.LOOPS[mode]
        assert set(K.commands) == {lp.command for lp in topology.actuator_loops(mode)}
        assert set(K.measured) == {s for lp in table for s in (lp.sensor, lp.rate) if s}
        assert set(K.references) == {lp.reference for lp in table if lp.reference.startswith("ref:")}


def test_a_loop_the_table_does_not_have_is_named():
    with pytest.raises(InputError, match=r"loop = 'roll': the cruise autopilot's loops are "
                                         r"\['depth', 'pitch', 'heading', 'speed'\]"):
        topology.loop_named("cruise", "roll")
    with pytest.raises(InputError, match=r"mode = 'hover': expected one of \['cruise', 'glide'\]"):
        topology.actuator_loops("hover")
    with pytest.raises(InputError, match="loop 'speed' commands 'n', an actuator: it has no inner loop"):
        topology.inner_loop("cruise", topology.loop_named("cruise", "speed"))
