"""A vehicle parameter file's refusals, each message read whole: the table it names, the
ranges and bounds it states, file errors, near-neutral and displacement conditions,
inertia, geometry, readings and actuator limits."""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest

from petrel_ctrl import params, trim
from petrel_ctrl.errors import ParameterError
from petrel_ctrl.params.fields import check_number


# --- test_params_messages_name_their_table ----------------------------------------
# Each section of a vehicle names a value out of range by the TOML table it is read from
# and its key ("environment.rho = ..."), for every scalar value of every section: the
# table names are those of the bundled parameter files (petrel_ctrl/data/petrel.toml), written
# out here.

# the Vehicle's sections whose scalars are read from a table of the same name
TABLES = ("added_mass", "energy", "environment", "geometry", "mass", "propeller", "viscous")


@pytest.mark.parametrize("section", TABLES)
def test_a_value_out_of_range_is_named_by_its_table_and_key(r1, section):
    obj = getattr(r1, section)
    scalars = [f.name for f in dataclasses.fields(obj) if isinstance(getattr(obj, f.name), float)]
    refused = 0
    for name in scalars:
        for bad in (-1e12, 1e12):
            try:
                dataclasses.replace(obj, **{name: bad})
            except ParameterError as exc:
                assert re.match(rf"{section}\.{name} = ", str(exc)), str(exc)
                refused += 1
    # every scalar has a finite bound on at least one side
    assert refused >= len(scalars) > 0


# --- test_added_mass_bounds -------------------------------------------------------
# The added-mass plausibility bounds, with the bound the message states computed here from
# the set's displaced mass and hull length.

@pytest.mark.parametrize("key, rotational", [("l11", False), ("l33", False), ("l44", True), ("l55", True),
                                             ("l66", True)])
def test_an_added_mass_past_ten_times_the_body_is_refused(r1, key, rotational):
    m, l = r1.mass.m_displaced, r1.geometry.l
    bound = 10 * m * l**2 if rotational else 10 * m
    ok = dataclasses.replace(r1, added_mass=dataclasses.replace(r1.added_mass, **{key: 0.999 * bound}))
    assert getattr(ok.added_mass, key) == 0.999 * bound
    with pytest.raises(ParameterError) as err:
        dataclasses.replace(r1, added_mass=dataclasses.replace(r1.added_mass, **{key: 1.001 * bound}))
    msg = str(err.value)
    assert msg.startswith(f"added_mass.{key} = ")
    stated = float(re.search(r"= ([0-9.e+]+) kg( m\^2)?$", msg).group(1))
    assert stated == pytest.approx(bound, rel=1e-3)


# --- test_displacement_message_whole ----------------------------------------------
# The displacement-against-hull refusal, read whole on both sides of its band: the ratio it
# quotes and the band it states are the ones a user needs to mend the file.

@pytest.mark.parametrize("A", [0.00406, 10.0])
def test_a_displacement_that_does_not_fit_the_hull_says_by_how_much(r1, A):
    m, rho, l = r1.mass.m_displaced, r1.environment.rho, r1.geometry.l
    with pytest.raises(ParameterError) as err:
        dataclasses.replace(r1, geometry=dataclasses.replace(r1.geometry, A=A))
    assert str(err.value) == (
        f"mass.m_displaced = {m:g} kg: {m / (rho * l * A):.3g} times rho l A = {rho * l * A:.4g} kg; "
        "expected 0.01 to 10 times (a displacement that fits the hull's length and area)")


# --- test_inertia_entries ---------------------------------------------------------
# A principal moment that is not a number is refused naming the parameter's value key.

GOOD = "J_h = { value = [0.9782, 72.770, 72.212]"


@pytest.mark.parametrize("entry, shown", [("[0.9782, \"x\", 72.212]", "'x'"), ("[0.9782, true, 72.212]", "True"),
                                          ("[0.9782, inf, 72.212]", "inf")])
def test_a_bad_moment_names_its_key(entry, shown):
    text = params.bundled_text()
    assert GOOD in text
    bad = text.replace(GOOD, f"J_h = {{ value = {entry}")
    with pytest.raises(ParameterError, match=rf"^<string>: inertia\.J_h\.value = {shown}: expected a (finite )?number$"):
        params.loads(bad)


# --- test_interval_messages -------------------------------------------------------
# A range error names the range the way it is checked: open or closed, one- or two-sided.

INF = math.inf


@pytest.mark.parametrize("rng, value, expected", [
    ((0.0, INF, False, False), -1.0, "expected a value >= 0 kg"),
    ((0.0, INF, True, False), 0.0, "expected a value > 0 kg"),
    ((-INF, 5.0, False, False), 6.0, "expected a value <= 5 kg"),
    ((-INF, 5.0, False, True), 5.0, "expected a value < 5 kg"),
    ((0.0, 2.0, True, False), 0.0, "expected a value in (0, 2] kg"),
    ((0.0, 2.0, False, True), 2.0, "expected a value in [0, 2) kg"),
])
def test_the_message_states_the_checked_range(rng, value, expected):
    with pytest.raises(ParameterError) as err:
        check_number("mass.m", value, "kg", rng)
    assert str(err.value) == f"mass.m = {value!r} kg: {expected}"


@pytest.mark.parametrize("rng, value", [((0.0, INF, False, False), 0.0), ((-INF, 5.0, False, False), 5.0),
                                        ((0.0, 2.0, False, False), 2.0)])
def test_a_closed_end_is_accepted(rng, value):
    check_number("mass.m", value, "kg", rng)


# --- test_parameter_tables_named --------------------------------------------------
# A key out of place in any table of a parameter file is refused naming the file, the table
# (or the entry) and what it expected: the tables the loader reads by name (limits,
# actuators, model, energy, reading_targets) as well as the value sections.

TEXT = params.bundled_text("petrel")


def _edit(old, new):
    assert old in TEXT, old
    return TEXT.replace(old, new, 1)


CASES = [
    (_edit("[limits]\n", "[limits]\nrudder = { min = 0.0, max = 1.0, unit = \"rad\", source = \"x\" }\n"),
     r"f\.toml: limits: unknown key\(s\) \['rudder'\]; expected \['delta_h', 'delta_v', 'gamma_r', 'lp', 'm0', 'n'\]$"),
    (_edit("[actuators]\n", "[actuators]\nrudder = { tau = 1.0, rate = 1.0, unit = \"rad\", source = \"x\" }\n"),
     r"f\.toml: actuators: unknown key\(s\) \['rudder'\]; expected \['delta_h', 'delta_v', 'gamma_r', 'lp', 'm0', 'n'\]$"),
    (_edit('n = { min = -17.0, max = 17.0, unit = "rev/s",', 'n = { min = -17.0, max = 17.0, step = 1, unit = "rev/s",'),
     r"f\.toml: limits\.n: unknown key\(s\) \['step'\]; expected \['max', 'min', 'source', 'unit'\]$"),
    (_edit('n = { tau = 0.5, rate = 10.0, unit = "rev/s",', 'n = { tau = 0.5, unit = "rev/s",'),
     r"f\.toml: actuators\.n: missing key\(s\) \['rate'\]$"),
    (_edit('am_axes = "standard"', 'am_axes = "standard"\nstall = "none"'),
     r"f\.toml: model: unknown key\(s\) \['stall'\]; expected \[.*'am_axes'.*\]$"),
    (_edit("hotel_load = {", "radio_load = { value = 1.0, unit = \"W\", source = \"x\" }\nhotel_load = {"),
     r"f\.toml: energy: unknown key\(s\) \['radio_load'\]; expected \[.*'hotel_load'.*\]$"),
    (_edit('hotel_load = { value = 2.0, unit = "W",', 'hotel_load = { value = 2.0, unit = "W", min = 1.0,'),
     r"f\.toml: energy\.hotel_load: unknown key\(s\) \['min'\]; expected \['source', 'unit', 'value'\]$"),
    (_edit('hotel_load = { value = 2.0,', 'hotel_load = { value = "two",'),
     r"f\.toml: energy\.hotel_load\.value = 'two': expected a number$"),
    (_edit('n = { min = -17.0,', 'n = { min = "low",'),
     r"f\.toml: limits\.n\.min = 'low': expected a number$"),
    (_edit('n = { tau = 0.5,', 'n = { tau = "fast",'),
     r"f\.toml: actuators\.n\.tau = 'fast': expected a number$"),
]


@pytest.mark.parametrize("text, message", CASES)
def test_a_key_out_of_place_is_named_with_its_table(text, message):
    with pytest.raises(ParameterError) as err:
        params.loads(text, origin="f.toml")
    assert re.match(message, str(err.value)), str(err.value)


def test_reading_targets_must_be_strings():
    text = re.sub(r"(?m)^reading_targets = .*$", "reading_targets = [1, 2]", TEXT, count=1)
    assert text != TEXT
    with pytest.raises(ParameterError) as err:
        params.loads(text, origin="f.toml")
    assert str(err.value) == "f.toml: reading_targets = [1, 2]: expected a list of strings"


# --- test_file_errors_say_what_file -----------------------------------------------
# A parameter file that cannot be read is named as a parameter file, with its path: the
# user sees which of the files given (parameters, scenario, gains) is wrong.

def test_a_missing_parameter_file_is_named_as_one(tmp_path):
    p = tmp_path / "nope.toml"
    with pytest.raises(ParameterError, match="^" + re.escape(f"parameter file {str(p)!r} cannot be read")):
        params.load(p)


def test_a_folder_given_as_the_parameter_file_is_named_as_one(tmp_path):
    with pytest.raises(ParameterError,
                       match="^" + re.escape(f"parameter file {str(tmp_path)!r} is a folder, not a file")):
        params.load(tmp_path)


# --- test_params_near_neutral_boundary --------------------------------------------
# The near-neutral condition |m_fixed - m_displaced| <= 0.1 m_displaced at its boundary
# exactly (a vehicle 10 % heavy or light is accepted; one hull-mass ulp past it is refused),
# and an inertia of the wrong length named by its field.

@pytest.mark.parametrize("m_displaced, m_fixed", [(100.0, 110.0), (200.0, 180.0), (200.0, 220.0)])
def test_exactly_ten_percent_off_neutral_is_accepted(r1, m_displaced, m_fixed):
    m = r1.mass
    rest = m.m_w + m.m_p + m.m_r
    edge = dataclasses.replace(m, m_h=m_fixed - rest, m_displaced=m_displaced)
    assert edge.m_fixed == m_fixed and abs(edge.m_fixed - m_displaced) == 0.1 * m_displaced
    assert dataclasses.replace(r1, mass=edge).mass.m_fixed == m_fixed
    away = np.inf if m_fixed > m_displaced else -np.inf
    past = dataclasses.replace(edge, m_h=float(np.nextafter(edge.m_h, away)))
    with pytest.raises(ParameterError, match=re.escape("expected within 10 %")):
        dataclasses.replace(r1, mass=past)


@pytest.mark.parametrize("name", ["J_h", "J_w", "J_p", "J_r"])
def test_an_inertia_without_three_moments_is_named(r1, name):
    with pytest.raises(ParameterError, match=re.escape(f"inertia.{name} = (1.0, 1.0): expected 3 principal moments")):
        dataclasses.replace(r1.mass, **{name: (1.0, 1.0)})


# --- test_params_boundaries_more --------------------------------------------------
# Parameter checks at their edges, and the table names in the loader's messages: an added
# mass of exactly 10 m_displaced is allowed (the bound is inclusive, as its message says),
# just above it is not; an unknown control in [actuators] is named with its table; and a
# cruise trim with no depth given is at the surface (z = 0).

@pytest.mark.parametrize("key", ["l11", "l22", "l33"])
def test_added_mass_may_be_ten_displaced_masses_but_not_more(r1, key):
    cap = 10 * r1.mass.m_displaced
    ok = dataclasses.replace(r1, added_mass=dataclasses.replace(r1.added_mass, **{key: cap}))
    assert getattr(ok.added_mass, key) == cap
    with pytest.raises(ParameterError, match=re.escape(f"added_mass.{key} = ")):
        dataclasses.replace(r1, added_mass=dataclasses.replace(r1.added_mass, **{key: cap * (1 + 1e-9)}))


def test_an_unknown_actuator_is_named_with_its_table():
    text = params.bundled_text("petrel").replace("[actuators]", "[actuators]\nwinch = { tau = 1.0 }", 1)
    with pytest.raises(ParameterError, match=re.escape("<string>: actuators: unknown key(s) ['winch']")):
        params.loads(text)


def test_a_cruise_trim_without_a_depth_is_at_the_surface(r1):
    assert trim.trim_cruise(r1, 1.5).x_named["z"] == 0.0


# --- test_geometry_bounds_and_huge_numbers ----------------------------------------
# The hull's cross-section fits its length: A <= l^2 and D <= l, both inclusive (an area
# between 2 l and l^2 is a hull, and is accepted); and an integer too large for a float is
# refused as not finite, in a parameter file as well as by the field check itself.

@pytest.fixture(scope="module")
def heavy(r1):
    """R1 with 400 kg displaced (and as heavy), so that a large section still displaces
    within the 0.01-10 times rho l A the mass check allows."""
    m = r1.mass
    return dataclasses.replace(m, m_displaced=400.0, m_h=m.m_h + (400.0 - m.m_fixed))


@pytest.mark.parametrize("A", [8.0, 3.19**2])  # 8 m^2 lies between 2 l = 6.38 and l^2 = 10.18
def test_an_area_up_to_l_squared_is_accepted(r1, heavy, A):
    g = dataclasses.replace(r1.geometry, A=A)
    assert dataclasses.replace(r1, geometry=g, mass=heavy).geometry.A == A


def test_an_area_past_l_squared_or_a_diameter_past_l_is_refused(r1, heavy):
    g = r1.geometry
    past = float(np.nextafter(g.l**2, np.inf))
    with pytest.raises(ParameterError, match=re.escape(f"geometry: A = {past:g} m^2 and D = {g.D:g} m against "
                                                       f"l = {g.l:g} m; expected A <= l^2 and D <= l")):
        dataclasses.replace(r1, geometry=dataclasses.replace(g, A=past), mass=heavy)
    assert dataclasses.replace(r1, geometry=dataclasses.replace(g, D=g.l)).geometry.D == g.l
    with pytest.raises(ParameterError, match=re.escape("expected A <= l^2 and D <= l")):
        dataclasses.replace(r1, geometry=dataclasses.replace(g, D=float(np.nextafter(g.l, np.inf))))


def test_an_integer_too_large_for_a_float_is_not_finite(tmp_path):
    huge = 10**400
    with pytest.raises(ParameterError, match=f"^geometry.l = {huge}: expected a finite number$"):
        check_number("geometry.l", huge, "m", (0.0, 100.0, True, False))
    text = re.sub(r"^l = \{ value = 3.19,", f"l = {{ value = {huge},", params.bundled_text("petrel"), count=1,
                  flags=re.M)
    assert f"value = {huge}," in text
    path = tmp_path / "p.toml"
    path.write_text(text)
    # the file's message shortens the value to 20 digits
    with pytest.raises(ParameterError, match=re.escape(f"p.toml: geometry.l.value = {str(huge)[:20]}...: "
                                                       "expected a finite number")):
        params.load(path)


# --- test_readings_and_actuator_messages ------------------------------------------
# Model readings and actuator rates at their edges: a whole number for a fractional
# reading (rate_nd = 1) is that reading, the rudder factor's range ends at 2, and a bad
# actuator rate is named with its unit.

def test_an_integer_rate_nd_is_the_float_reading(r1):
    m = dataclasses.replace(r1.model, rate_nd=1)
    assert m.rate_nd == 1.0
    with pytest.raises(ParameterError, match="rate_nd"):
        dataclasses.replace(r1.model, rate_nd=2)


@pytest.mark.parametrize("rf", [2.0000001, 2.5, 3.0])
def test_the_rudder_factor_ends_at_2(r1, rf):
    assert dataclasses.replace(r1.model, rudder_factor=2.0).rudder_factor == 2.0
    with pytest.raises(ParameterError, match=re.escape(f"model.rudder_factor = {rf!r}: expected a number in [0, 2]")):
        dataclasses.replace(r1.model, rudder_factor=rf)


def test_a_bad_rate_is_named_with_its_unit(r1):
    a = r1.actuators
    rate = list(a.rate)
    rate[4] = -1.0  # delta_h [rad/s]
    with pytest.raises(ParameterError, match=re.escape("actuators.delta_h.rate = -1.0 rad/s: expected")):
        dataclasses.replace(a, rate=tuple(rate))


# --- test_vehicle_limits_and_inertia_edges ----------------------------------------
# Parameter checks at their edges: a non-finite control limit is refused naming the
# control and both limits; a body's principal moments on the triangle inequality's boundary
# (a thin plate, J2 = J1 + J3) are accepted to within the tolerance of the inequality itself
# (1e-9 of the largest moment) and refused past it with the moments and the axis named.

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
