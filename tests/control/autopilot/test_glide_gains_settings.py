"""A glide design's targets reach the gains it hands an autopilot: the roll-mass command
limit and the anti-windup of its targets (not the defaults) are in the gains' settings,
and the autopilot built from them limits its heading PIDs to that angle."""

from __future__ import annotations

import dataclasses
import math

import pytest

from petrel_ctrl.control import autopilot as ap


def test_the_targets_roll_limit_and_anti_windup_reach_the_autopilot(glide_design_r1):
    targets = dataclasses.replace(glide_design_r1.targets, gamma_r_max_deg=35.0, anti_windup="conditional")
    design = dataclasses.replace(glide_design_r1, targets=targets)
    s = design.autopilot_gains().settings
    assert (s.gamma_r_max_deg, s.anti_windup) == (35.0, "conditional")
    pilot = ap.GlideAutopilot.from_design(design, 20.0, 80.0)
    for phase in ("dive", "climb"):
        lim = pilot.pids[f"heading {phase}"].limits
        # the vehicle allows +-90 deg: the setting is the tighter bound
        assert (lim.u_min, lim.u_max) == pytest.approx((-math.radians(35.0), math.radians(35.0)), rel=1e-12)
        assert lim.anti_windup == "conditional"
        assert pilot.pids[f"pitch {phase}"].limits.anti_windup == "conditional"
