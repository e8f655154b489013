"""A trim's description gives its angles in degrees and everything else as it is; and a
failed trim with two limits active at its best point lists both."""

from __future__ import annotations

import math
import re

import pytest

from petrel_ctrl import trim
from petrel_ctrl.errors import TrimError
from petrel_ctrl.trim.solver import _fmt_spec


def test_the_specs_angles_are_in_degrees():
    spec = {"path_angle": math.radians(-30.0), "gamma_r": math.radians(10.0), "delta_h": math.radians(-5.0),
            "delta_v": math.radians(20.0), "m0": 0.5, "lp": 0.02, "n": 8.0, "radius": -40.0, "speed": 1.5}
    assert _fmt_spec("equilibrium", spec) == (
        "equilibrium trim (path_angle=-30 deg, gamma_r=10 deg, delta_h=-5 deg, delta_v=20 deg, m0=0.5, "
        "lp=0.02, n=8, radius=-40, speed=1.5)")


def test_two_active_limits_are_both_listed(r1):
    # 0.3 m/s with 0.7 kg of ballast, its limit: too heavy to hold level, the elevator ends at its limit
    with pytest.raises(TrimError) as err:
        trim.trim_cruise(r1, 0.3, m0=0.7)
    m = re.search(r"limits active at the best point: ([^;]+); .*best point: (.*)$", str(err.value))
    assert m and m[1] == "m0=max, delta_h=min", str(err.value)
    best = dict(kv.split("=") for kv in m[2].split(", "))
    assert float(best["m0"]) == pytest.approx(r1.limits.bounds("m0")[1], rel=1e-4)
    assert float(best["delta_h"]) == pytest.approx(r1.limits.bounds("delta_h")[0], rel=1e-4)
