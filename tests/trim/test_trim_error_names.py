"""A trim error names the request that failed (what a user calls), for the checks whose
messages no other test reads: equilibrium() without gravity, and a glide's |m0| out of its
range."""

from __future__ import annotations

import dataclasses
import math
import re

import pytest

from petrel_ctrl import trim
from petrel_ctrl.errors import TrimError


def test_equilibrium_without_gravity_names_itself(r1):
    v = dataclasses.replace(r1, environment=dataclasses.replace(r1.environment, g=0.0))
    with pytest.raises(TrimError, match=r"^equilibrium trim: environment\.g = 0 m/s\^2: a buoyancy-driven glide "
                                        r"needs gravity"):
        trim.equilibrium(v, {"m0": 0.5, "lp": 0.01})


@pytest.mark.parametrize("m0", [1e-4, 50.0])
def test_a_glide_m0_out_of_range_names_the_glide_and_the_range(r1, m0):
    lo, hi = r1.limits.bounds("m0")
    with pytest.raises(TrimError, match=re.escape(f"glide trim: |m0| = {m0:.6g} kg is outside [0.001, "
                                                  f"{max(abs(lo), abs(hi)):.6g}] kg")):
        trim.trim_glide(r1, -math.radians(30.0), m0=m0)
