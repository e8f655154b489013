"""A glide scenario starts in its first leg, the dive: nose down on the scenario's glide
angle, heavy by its m0, at its initial depth."""

from __future__ import annotations

import dataclasses
import math

import pytest

from petrel_ctrl import closed_loop as cl
from petrel_ctrl.scenario import load_scenario


@pytest.mark.parametrize("angle_deg, m0", [(22.0, 0.3), (35.0, 0.5)])
def test_a_glide_scenario_starts_in_the_dive_it_names(r1, angle_deg, m0):
    sc = load_scenario("glide_sawtooth")
    sc = dataclasses.replace(sc, glide=dataclasses.replace(sc.glide, path_angle_deg=angle_deg, m0=m0))
    tp = cl.initial_trim(r1, sc)
    assert tp.kind == "glide"
    assert tp.outputs["path_angle"] == pytest.approx(-math.radians(angle_deg), abs=1e-9)
    assert tp.u_named["m0"] == m0                      # heavy: sinks
    assert tp.x_named["z"] == sc.initial_depth
