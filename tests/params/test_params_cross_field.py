"""The cross-field conditions of a vehicle (params.Vehicle), each on both sides of its
boundary, and the control limits against the vehicle; and the conditions stated as "<="
accept their boundary itself: a part exactly at the hull's end (|x| = l / 2), the
battery's travel reaching it (|lp0 + lp| = l / 2), offsets of l / 4, the ballast range
+-0.2 m_displaced, a propeller of the hull's diameter, an inertia of its mass times l^2
and added masses of 10 m_displaced (l^2), each boundary computed from R1's values the way
the condition states it."""

from __future__ import annotations

import dataclasses

import pytest

from petrel_ctrl.errors import ParameterError

def _with(v, section, **changes):
    return dataclasses.replace(v, **{section: dataclasses.replace(getattr(v, section), **changes)})


# Each cross-field condition of a vehicle (params.Vehicle), on both sides of its boundary
# for the bundled R1 (l = 3.19 m, A = 0.06 m^2, m = 130 kg, rho = 1000 kg/m^3): just inside
# accepted, just outside refused with a message naming it.
_CROSS = [
    # (what, section, inside, outside, message)
    ("ballast inside the hull", "mass", {"l_b": 1.59}, {"l_b": 1.6}, r"mass\.l_b = 1\.6 m: expected inside the hull"),
    ("battery inside the hull", "mass", {"lp0": -1.39}, {"lp0": -1.6}, r"mass\.lp0 = -1\.6 m"),
    ("roll mass inside the hull", "mass", {"l_rx": -1.59}, {"l_rx": -1.6}, r"mass\.l_rx = -1\.6 m"),
    ("roll arm", "mass", {"l_rr": 0.79}, {"l_rr": 0.8}, r"mass\.l_rr = 0\.8 m: expected \|l_rr\| <= l / 4"),
    ("keel mass", "mass", {"z_w": -0.79}, {"z_w": -0.8}, r"mass\.z_w = -0\.8 m"),
    ("displacement against the hull", "geometry", {"A": 0.0041}, {"A": 0.00406},
     r"mass\.m_displaced = 130 kg: 10 times rho l A"),
    ("near-neutral", "mass", {"m_displaced": 144.4}, {"m_displaced": 144.5}, r"expected within 10 %"),
    ("own inertia fits the hull", "mass", {"J_r": (30.4, 30.4, 30.4)}, {"J_r": (30.6, 30.6, 30.6)},
     r"inertia\.J_r .* larger than its mass times l\^2 = 30\.53"),
    ("propeller fits the hull", "geometry", {"D": 3.18}, {"D": 3.2}, r"geometry: A = 0\.06 m\^2 and D = 3\.2 m"),
    ("added surge mass", "added_mass", {"l11": 1299.0}, {"l11": 1301.0}, r"added_mass\.l11 = 1301 kg: expected <= 10"),
    ("added sway mass", "added_mass", {"l22": 1299.0}, {"l22": 1301.0}, r"added_mass\.l22 = 1301 kg"),
    ("added heave mass", "added_mass", {"l33": 1299.0}, {"l33": 1301.0}, r"added_mass\.l33 = 1301 kg"),
    ("added roll inertia", "added_mass", {"l44": 13228.0}, {"l44": 13230.0}, r"added_mass\.l44 = 13230 kg m\^2"),
    ("added pitch inertia", "added_mass", {"l55": 13228.0}, {"l55": 13230.0}, r"added_mass\.l55 = 13230 kg m\^2"),
    ("added yaw inertia", "added_mass", {"l66": 13228.0}, {"l66": 13230.0}, r"added_mass\.l66 = 13230 kg m\^2"),
    ("sway-yaw coupling", "added_mass", {"l26": 145.7}, {"l26": 145.8}, r"added_mass\.l26 = 145\.8 kg m: expected l26\^2"),
    ("heave-pitch coupling", "added_mass", {"l35": -145.7}, {"l35": -145.8}, r"added_mass\.l35 = -145\.8 kg m"),
]


@pytest.mark.parametrize("what, section, inside, outside, message", _CROSS, ids=[c[0] for c in _CROSS])
def test_each_cross_field_condition_on_both_sides_of_its_boundary(r1, what, section, inside, outside, message):
    ok = _with(r1, section, **inside)
    assert all(getattr(getattr(ok, section), k) == val for k, val in inside.items())
    with pytest.raises(ParameterError, match=message):
        _with(r1, section, **outside)


@pytest.mark.parametrize("name, inside, outside, message", [
    ("lp", (-0.2, 1.09), (-0.2, 1.1), r"limits\.lp = \[-0\.2, 1\.1\] m: the battery at lp0 \+ lp leaves the hull"),
    ("lp", (-2.09, 0.2), (-2.1, 0.2), r"limits\.lp = \[-2\.1, 0\.2\] m"),
    ("m0", (-25.9, 0.7), (-26.1, 0.7), r"limits\.m0 = \[-26\.1, 0\.7\] kg: expected within \+-0\.2 m_displaced"),
    ("m0", (-0.7, 25.9), (-0.7, 26.1), r"limits\.m0 = \[-0\.7, 26\.1\] kg"),
])
def test_control_limits_against_the_vehicle(r1, with_control_range, name, inside, outside, message):
    assert with_control_range(r1, name, *inside).limits.bounds(name) == inside
    with pytest.raises(ParameterError, match=message):
        with_control_range(r1, name, *outside)


@pytest.mark.parametrize("key, side", [("l_b", 1), ("l_b", -1), ("l_rx", 1), ("l_rx", -1)])
def test_a_part_at_the_hulls_end_is_inside(r1, key, side):
    half = r1.geometry.l / 2
    v = _with(r1, "mass", **{key: side * half})
    assert getattr(v.mass, key) == side * half


@pytest.mark.parametrize("key", ["l_rr", "z_w"])
def test_an_offset_of_a_quarter_length_is_inside(r1, key):
    q = r1.geometry.l / 4
    assert getattr(_with(r1, "mass", **{key: q}).mass, key) == q


def test_the_batterys_travel_may_reach_the_hulls_end(r1, with_control_range):
    half, lp0 = r1.geometry.l / 2, r1.mass.lp0
    lo, hi = r1.limits.bounds("lp")[0], half - lp0
    assert lp0 + hi == half  # the boundary itself in floating point (0.5 + 1.095)
    assert with_control_range(r1, "lp", lo, hi).limits.bounds("lp") == (lo, hi)


def test_the_ballast_range_may_reach_a_fifth_of_the_displacement(r1, with_control_range):
    b = 0.2 * r1.mass.m_displaced
    assert with_control_range(r1, "m0", -b, b).limits.bounds("m0") == (-b, b)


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
