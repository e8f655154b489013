"""A trim point's state is placed as its documentation says: heading psi = 0, north and
east x = y = 0, and z the requested depth, for each kind of trim (the position does not
enter the equations, so only this placement fixes it)."""

from __future__ import annotations

import math

import pytest

from petrel_ctrl import trim


@pytest.mark.parametrize("kind", ["glide", "cruise", "turn", "spiral", "equilibrium"])
@pytest.mark.parametrize("depth", [0.0, 37.5])
def test_heading_and_position_are_zero_and_depth_as_asked(r1, kind, depth):
    tp = {
        "glide": lambda: trim.trim_glide(r1, math.radians(-30.0), 0.5, depth=depth),
        "cruise": lambda: trim.trim_cruise(r1, 1.5, depth=depth),
        "turn": lambda: trim.trim_turn(r1, n=13.3, radius=60.0, depth=depth),
        "spiral": lambda: trim.trim_spiral(r1, m0=0.5, lp=0.01, gamma_r=0.35, depth=depth),
        "equilibrium": lambda: trim.equilibrium(r1, {"n": 10.0, "delta_v": 0.1}, depth=depth),
    }[kind]()
    x = tp.x_named
    assert (x["psi"], x["x"], x["y"]) == (0.0, 0.0, 0.0)
    assert x["z"] == depth
