"""When no glide pitch design meets the asked target, the one taken says how far the target
was relaxed, what was asked, and why (reading B's climb: its pitch pendulum is damped by
the slow battery only with a smaller phase margin)."""

from __future__ import annotations

import math

from petrel_ctrl import trim
from petrel_ctrl.analysis import siso
from petrel_ctrl.control.autopilot import GlideTargets
from petrel_ctrl.control.autopilot.glide import _tune_with_floor
from petrel_ctrl.linearization import linearize


def test_the_relaxed_climb_pitch_loop_says_what_was_asked_and_taken(reading_b):
    tp = trim.trim_glide(reading_b, math.radians(30.0), m0=0.5)
    G = siso(linearize(tp, drop=("x", "y"), actuators=True), "lp", "theta")
    asked = GlideTargets().pitch
    loop = _tune_with_floor(G, asked, 0.5, "pitch, climb (lp <- theta)")
    # the design taken misses the asked margin (so the target was relaxed) by at most a step
    pm = loop.margins.phase_margin
    assert asked.phase_margin_deg - 5.0 - 1e-6 <= pm < asked.phase_margin_deg
    suffix = (f"; target relaxed to PM >= {asked.phase_margin_deg - 5.0:g} deg and damping >= {asked.min_damping:g} "
              f"(asked: {asked.phase_margin_deg:g} deg, {asked.min_damping:g}): no design of this structure met it "
              "on this plant")
    assert loop.explanation.endswith(suffix)
