"""The vehicle's cross-field conditions that the parameter file's reader is promised as
"<=" accept their boundary itself: a part exactly at the hull's end (|x| = l / 2), the
battery's travel reaching it (|lp0 + lp| = l / 2), offsets of l / 4, the ballast range
+-0.2 m_displaced, a propeller of the hull's diameter, an inertia of its mass times l^2
and added masses of 10 m_displaced (l^2).  Each boundary is computed here from the bundled
R1's values (l = 3.19 m, m_displaced = 130 kg) the way the condition states it."""

from __future__ import annotations

import dataclasses

import pytest

from petrel_ctrl.signals import CONTROL_NAMES


def _with(v, section, **changes):
    return dataclasses.replace(v, **{section: dataclasses.replace(getattr(v, section), **changes)})


def _limits(v, name, lo, hi):
    i = CONTROL_NAMES.index(name)
    lower, upper = list(v.limits.lower), list(v.limits.upper)
    lower[i], upper[i] = lo, hi
    return dataclasses.replace(v, limits=dataclasses.replace(v.limits, lower=tuple(lower), upper=tuple(upper)))


@pytest.mark.parametrize("key, side", [("l_b", 1), ("l_b", -1), ("l_rx", 1), ("l_rx", -1)])
def test_a_part_at_the_hulls_end_is_inside(r1, key, side):
    half = r1.geometry.l / 2
    v = _with(r1, "mass", **{key: side * half})
    assert getattr(v.mass, key) == side * half


@pytest.mark.parametrize("key", ["l_rr", "z_w"])
def test_an_offset_of_a_quarter_length_is_inside(r1, key):
    q = r1.geometry.l / 4
    assert getattr(_with(r1, "mass", **{key: q}).mass, key) == q


def test_the_batterys_travel_may_reach_the_hulls_end(r1):
    half, lp0 = r1.geometry.l / 2, r1.mass.lp0
    lo, hi = r1.limits.bounds("lp")[0], half - lp0
    assert lp0 + hi == half  # the boundary itself in floating point (0.5 + 1.095)
    assert _limits(r1, "lp", lo, hi).limits.bounds("lp") == (lo, hi)


def test_the_ballast_range_may_reach_a_fifth_of_the_displacement(r1):
    b = 0.2 * r1.mass.m_displaced
    assert _limits(r1, "m0", -b, b).limits.bounds("m0") == (-b, b)


def test_a_propeller_of_the_hulls_length_and_an_inertia_of_mass_times_l_squared(r1):
    l = r1.geometry.l
    assert _with(r1, "geometry", D=l).geometry.D == l
    J = r1.mass.m_r * l**2  # J_r = (J, J, J): the triangle inequality holds
    assert _with(r1, "mass", J_r=(J, J, J)).mass.J_r == (J, J, J)


@pytest.mark.parametrize("key", ["l11", "l22", "l33", "l44", "l55", "l66"])
def test_added_masses_may_reach_ten_displacements(r1, key):
    m, l = r1.mass.m_displaced, r1.geometry.l
    top = 10 * m if key in ("l11", "l22", "l33") else 10 * m * l**2
    assert getattr(_with(r1, "added_mass", **{key: top}).added_mass, key) == top
