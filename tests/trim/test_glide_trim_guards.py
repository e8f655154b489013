"""The glide trim's guards: the 1 deg path-angle floor and the speed range, as stated."""

from __future__ import annotations

import math

import pytest

from petrel_ctrl import trim
from petrel_ctrl.errors import TrimError


@pytest.mark.parametrize("deg", [0.0, 0.9, -0.99])
def test_a_path_angle_under_1_deg_is_refused(r1, deg):
    with pytest.raises(TrimError, match=r"glide trim: path_angle = .* deg: a buoyancy glide needs \|path angle\| >= 1 deg"):
        trim.trim_glide(r1, math.radians(deg), 0.4)


@pytest.mark.parametrize("deg", [-1.5, 1.5, -1.0001])
def test_a_path_angle_of_1_deg_or_more_passes_the_floor(r1, deg):
    # the floor does not refuse it: the trim is solved (or fails on the controls' limits,
    # with another message)
    try:
        tp = trim.trim_glide(r1, math.radians(deg), 0.4)
    except TrimError as exc:
        assert "needs |path angle| >= 1 deg" not in str(exc)
    else:
        assert tp.outputs["path_angle"] == pytest.approx(math.radians(deg), abs=1e-9)


@pytest.mark.parametrize("speed", [0.01, 2.5, -0.4])
def test_a_speed_outside_its_range_names_the_glide_trim(r1, speed):
    with pytest.raises(TrimError, match=r"^glide trim: speed = .* m/s is outside \[0\.02, 2\] m/s$"):
        trim.trim_glide(r1, math.radians(-30), speed)
