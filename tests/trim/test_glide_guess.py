"""The glide trim's starting guess (a force balance at 4 deg angle of attack) is close to
the glide it starts: the signs of ballast, pitch and heave, and the ballast within 25 %."""

from __future__ import annotations

import math

import numpy as np
import pytest

from petrel_ctrl import trim
from petrel_ctrl.signals import STATE_NAMES
from petrel_ctrl.trim.kinds import _glide_guess

W, THETA = STATE_NAMES.index("w"), STATE_NAMES.index("theta")


@pytest.mark.parametrize("sign", [-1.0, 1.0])  # dive, climb
@pytest.mark.parametrize("speed", [0.25, 0.4])
def test_the_guess_is_near_the_trim(r1, sign, speed):
    angles = sign * np.radians([30.0, 28.0, 26.0])
    fam = trim.family(r1, "glide", "path_angle", angles, speed=speed)
    assert len(fam.points) == 3
    for gamma, tp in zip(angles, fam.points):
        g = _glide_guess(r1, float(gamma), speed)
        m0 = tp.u_named["m0"]
        assert np.sign(g["m0"]) == np.sign(m0) == -sign  # heavy to dive
        assert g["m0"] / m0 == pytest.approx(1.0, abs=0.25)
        assert np.sign(g["theta"]) == np.sign(tp.x[THETA]) and abs(g["theta"] - tp.x[THETA]) < math.radians(2.0)
        assert np.sign(g["w"]) == np.sign(tp.x[W])
        assert math.hypot(g["u"], g["w"]) == pytest.approx(speed, rel=1e-12)
