"""Parameter checks at their edges: a non-finite control limit is refused naming the
control and both limits; a body's principal moments on the triangle inequality's boundary
(a thin plate, J2 = J1 + J3) are accepted to within the tolerance of the inequality itself
(1e-9 of the largest moment) and refused past it with the moments and the axis named."""

from __future__ import annotations

import dataclasses
import math

import pytest

from petrel_ctrl import params
from petrel_ctrl.errors import ParameterError

V = params.load()


@pytest.mark.parametrize("side", ["lower", "upper"])
def test_a_non_finite_limit_is_refused_naming_the_control(side):
    limits = {"lower": list(V.limits.lower), "upper": list(V.limits.upper)}
    i = 4  # delta_h
    limits[side][i] = -math.inf if side == "lower" else math.nan
    lo, hi = limits["lower"][i], limits["upper"][i]
    with pytest.raises(ParameterError) as err:
        dataclasses.replace(V.limits, lower=tuple(limits["lower"]), upper=tuple(limits["upper"]))
    assert str(err.value) == f"limits.delta_h = [{lo}, {hi}]: expected finite limits"


# the hull's own moments about x and z; J2 set on the boundary J1 + J3 (73.19 kg m^2)
J1, J3 = 0.9782, 72.212


def _with_J_h(J2):
    return dataclasses.replace(V, mass=dataclasses.replace(V.mass, J_h=(J1, J2, J3)))


def test_a_plate_on_the_triangle_boundary_passes_within_round_off():
    # 5e-10 of the sum over it: half the tolerance, scaled by the largest moment
    assert _with_J_h((J1 + J3) * (1 + 5e-10)).mass.J_h[1] > J1 + J3


def test_a_body_past_the_triangle_boundary_is_refused():
    J2 = (J1 + J3) * (1 + 1e-6)
    with pytest.raises(ParameterError) as err:
        _with_J_h(J2)
    assert str(err.value) == (f"inertia.J_h = {[J1, J2, J3]} kg m^2: principal moments must satisfy the "
                              f"triangle inequality (J2 = {J2:g} > the sum of the other two)")
