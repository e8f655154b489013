"""Which design channels a trim point gets: cruise ones when the propeller turns, glide ones
otherwise (or as asked), an integrating channel without a DC gain, a bad mode refused."""

from __future__ import annotations

import math

import numpy as np
import pytest

from petrel_ctrl import analysis as an
from petrel_ctrl import trim
from petrel_ctrl.errors import InputError

CRUISE = ["delta_h -> theta", "delta_h -> z", "delta_v -> r", "delta_v -> psi", "n -> u"]
GLIDE = ["lp -> theta", "m0 -> path_angle", "m0 -> depth_rate", "gamma_r -> r", "gamma_r -> psi"]


@pytest.fixture(scope="module")
def points(r1):
    return trim.trim_cruise(r1, speed=1.2), trim.trim_glide(r1, math.radians(-30), speed=0.4)


def test_the_propeller_decides_the_default_set(points):
    cruise, glide = points
    assert [c.name for c in an.channels(cruise)] == CRUISE
    assert [c.name for c in an.channels(glide)] == GLIDE
    assert [c.name for c in an.channels(glide, "glide")] == GLIDE
    # a glide set asked for at a cruise point (n has a channel only in cruise)
    assert [c.name for c in an.channels(cruise, "glide")] == GLIDE


def test_heading_and_depth_channels_integrate(points):
    cruise, _ = points
    for c in an.channels(cruise):
        integrates = c.output in ("psi", "z")
        assert (c.dc_gain is None) == integrates, c.name
        assert np.any(np.abs(c.poles) < 1e-7) == integrates, c.name
        if not integrates:
            assert c.dc_gain == pytest.approx(float(np.real(c.tf(0))), rel=1e-12)


def test_a_mode_that_is_not_a_channel_set_is_refused(points):
    with pytest.raises(InputError) as err:
        an.channels(points[0], "hover")
    assert str(err.value) == "mode = 'hover'; expected one of ['cruise', 'glide']"
