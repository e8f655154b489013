"""Trim families (trim.families): their records, continuation, and values."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from petrel_ctrl import trim
from petrel_ctrl.errors import TrimError
from petrel_ctrl.trim import families


# --- test_family_records ----------------------------------------------------------
# A trim family's bookkeeping: each point belongs to its value, the skipped values come
# first, the stop reason names the value it stopped at (in degrees for an angle sweep), and
# every kind's sweep reaches its trim function with the swept argument.

def test_a_glide_family_skips_then_solves_then_stops_in_degrees(r1):
    vals = np.radians(np.arange(-10, -62, -2))
    fam = trim.family(r1, "glide", "path_angle", vals, speed=0.4)
    k, n = len(fam.skipped), len(fam.points)
    assert k > 0 and n > 0
    np.testing.assert_array_equal([v for v, _ in fam.skipped], vals[:k])
    assert all("no equilibrium found for glide trim" in why for _, why in fam.skipped)
    np.testing.assert_array_equal(fam.values, vals[k:k + n])
    for v, tp in zip(fam.values, fam.points):
        assert tp.spec == {"path_angle": v, "speed": 0.4}
        assert tp.outputs["path_angle"] == pytest.approx(v, abs=1e-9)
    stop = math.degrees(vals[k + n])
    assert fam.stop_reason.startswith(f"stopped at path_angle = {stop:.4g} deg: no equilibrium found "
                                      f"for glide trim (path_angle={stop:.4g} deg, speed=0.4)")


def test_a_speed_family_stops_at_the_value_in_its_own_unit(r1):
    vals = np.linspace(0.5, 2.6, 22)
    fam = trim.family(r1, "cruise", "speed", vals)
    n = len(fam.points)
    assert fam.skipped == ()
    assert fam.stop_reason.startswith(f"stopped at speed = {vals[n]:.6g}: no equilibrium found for cruise trim")


def test_a_sweep_that_runs_through_has_no_stop_reason(r1):
    vals = np.linspace(0.1, 1.5, 8)
    fam = trim.family(r1, "spiral", "gamma_r", vals, m0=0.5, lp=0.01)
    assert fam.stop_reason is None and fam.skipped == ()
    np.testing.assert_array_equal(fam.values, vals)
    assert [tp.u_named["gamma_r"] for tp in fam.points] == list(vals)
    assert all(tp.kind == "spiral" for tp in fam.points)


def test_a_rudder_sweep_stops_at_the_rudder_limit_in_degrees(r1):
    vals = np.linspace(0.1, 0.9, 9)
    fam = trim.family(r1, "turn", "delta_v", vals, n=13.3)
    n = len(fam.points)
    assert [tp.u_named["delta_v"] for tp in fam.points] == list(vals[:n])
    lo, hi = r1.limits.bounds("delta_v")
    assert vals[n - 1] <= hi < vals[n]
    assert fam.stop_reason == (f"stopped at delta_v = {math.degrees(vals[n]):.4g} deg: turn trim: "
                               f"delta_v = {vals[n]:.6g} rad is outside [{lo:.6g}, {hi:.6g}] rad "
                               f"({math.degrees(vals[n]):.4g} deg, outside [{math.degrees(lo):.4g}, "
                               f"{math.degrees(hi):.4g}] deg)")


@pytest.mark.parametrize("kind, sweep, vals, fixed", [
    ("turn", "radius", [100.0, 50.0, 20.0], dict(n=13.3)),
    ("spiral", "radius", [1000.0, 600.0, 400.0], dict(m0=0.5, lp=0.01)),
    ("cruise", "n", [8.0, 10.0, 12.0], {}),
])
def test_each_sweep_sets_its_argument(r1, kind, sweep, vals, fixed):
    fam = trim.family(r1, kind, sweep, vals, **fixed)
    assert fam.stop_reason is None and len(fam.points) == len(vals)
    for v, tp in zip(vals, fam.points):
        assert tp.spec[sweep] == v
        if sweep == "radius":
            assert tp.outputs["radius"] == pytest.approx(abs(v), rel=1e-8)
        else:
            assert tp.u_named[sweep] == v


@pytest.mark.parametrize("args, message", [
    (("hover", "speed", [1.0]), "family: kind = 'hover'; expected one of ['cruise', 'glide', 'spiral', 'turn']"),
    (("glide", "speed", [1.0]), "family: a glide family sweeps one of ['path_angle'], not 'speed'"),
    (("cruise", "speed", []), "family: values = []: expected a non-empty list of finite numbers"),
    (("cruise", "speed", [1.0, math.nan]), "family: values = [1.0, nan]: expected a non-empty list of finite numbers"),
    (("cruise", "speed", [[1.0, 2.0]]), "family: values = [[1.0, 2.0]]: expected a non-empty list of finite numbers"),
])
def test_a_bad_family_request_is_refused_whole(r1, args, message):
    with pytest.raises(TrimError) as err:
        trim.family(r1, *args)
    assert str(err.value) == message


def test_a_control_fixed_at_its_limit_does_not_stop_the_family(r1):
    # m0 = 0.7 kg is Table 3's maximum: every point has m0=max, as asked; lp is what is solved
    vals = np.radians([-30.0, -35.0, -40.0])
    fam = trim.family(r1, "glide", "path_angle", vals, m0=0.7)
    assert fam.stop_reason is None and len(fam.points) == 3
    assert all(tp.active_limits == ("m0=max",) for tp in fam.points)


def _marking_lp_at_max(monkeypatch, from_deg):
    """The glide trim, but a point at or beyond ``from_deg`` reports lp at its maximum (as a
    trim found on the bound would)."""
    import dataclasses

    from petrel_ctrl.trim import families

    real = families._FAMILY_KINDS["glide"]

    def marked(vehicle, path_angle, *args, **kwargs):
        tp = real[0](vehicle, path_angle, *args, **kwargs)
        if math.degrees(path_angle) <= from_deg:
            tp = dataclasses.replace(tp, active_limits=("lp=max",))
        return tp

    monkeypatch.setitem(families._FAMILY_KINDS, "glide", (marked, real[1]))


def test_a_solved_control_reaching_its_limit_stops_the_family_there(r1, monkeypatch):
    _marking_lp_at_max(monkeypatch, -39.9)
    vals = np.radians([-30.0, -35.0, -40.0, -45.0])
    fam = trim.family(r1, "glide", "path_angle", vals, speed=0.4)
    assert len(fam.points) == 2
    np.testing.assert_array_equal(fam.values, vals[:2])
    assert fam.stop_reason == "stopped at path_angle = -40 deg: control limit reached (lp=max)"


def test_a_family_on_its_limit_from_the_first_value_is_an_error_saying_so(r1, monkeypatch):
    _marking_lp_at_max(monkeypatch, -29.9)
    with pytest.raises(TrimError) as err:
        trim.family(r1, "glide", "path_angle", np.radians([-30.0, -35.0]), speed=0.4)
    assert str(err.value).endswith("first failure: stopped at path_angle = -30 deg: control limit reached (lp=max)")
    assert str(err.value).startswith("family: no glide equilibrium for any path_angle in [")


def test_a_neighbour_guess_that_fails_is_retried_cold(r1, monkeypatch):
    from petrel_ctrl.trim import families

    real, sweeps = families._FAMILY_KINDS["cruise"]
    calls = []

    def misled(vehicle, *args, guess=None, **kwargs):
        calls.append(guess is not None)
        if guess is not None:
            raise TrimError("misled by the neighbour")
        return real(vehicle, *args, **kwargs)

    monkeypatch.setitem(families._FAMILY_KINDS, "cruise", (misled, sweeps))
    fam = trim.family(r1, "cruise", "speed", [0.8, 1.0, 1.2])
    assert len(fam.points) == 3 and fam.stop_reason is None
    # the first point cold; each later one warm (refused), then cold
    assert calls == [False, True, False, True, False]
    ref = trim.trim_cruise(r1, 1.2)
    np.testing.assert_allclose(fam.points[-1].x, ref.x, atol=1e-10)


# --- test_family_continuation -----------------------------------------------------
# A trim family is solved by continuation: each point from its neighbour's solution.

def test_each_point_starts_from_the_previous_one(r1, monkeypatch):
    fn, sweeps = families._FAMILY_KINDS["cruise"]
    guesses = []

    def spy(vehicle, *args, guess=None, **kwargs):
        guesses.append(guess)
        return fn(vehicle, *args, guess=guess, **kwargs)

    monkeypatch.setitem(families._FAMILY_KINDS, "cruise", (spy, sweeps))
    fam = trim.family(r1, "cruise", "speed", np.linspace(0.8, 1.4, 4))
    assert len(fam.points) == 4
    # the first cold, every later one from the point before it (the same object)
    assert guesses[0] is None
    assert all(g is p for g, p in zip(guesses[1:], fam.points[:-1]))
    # and the family is what each point alone gives
    for p, speed in zip(fam.points, fam.values):
        alone = trim.trim_cruise(r1, float(speed))
        np.testing.assert_allclose(p.x, alone.x, atol=1e-9)
        assert p.u_named["n"] == pytest.approx(alone.u_named["n"], abs=1e-9)


# --- test_family_values -----------------------------------------------------------
# A family's values are floats whatever numbers they were given as (whole speeds too),
# and values that are not numbers are a named TrimError, not NumPy's ValueError: a string
# that reads as a number, or a flag, included.

def test_whole_number_values_are_floats(r1):
    fam = trim.family(r1, "cruise", "speed", [1, 2])
    assert fam.values.dtype == np.float64 and fam.values.tolist() == [1.0, 2.0]
    assert [p.spec["speed"] for p in fam.points] == [1.0, 2.0]


@pytest.mark.parametrize("values", [["fast"], [1.0, "two"], [[1.0, 2.0], [3.0]], [], "12", ["0.3"],
                                    [True, 1.0], [1.0, np.bool_(False)], 1.0, None, np.array(1.0),
                                    [1.0, np.inf]])
def test_values_that_are_not_numbers_are_named(r1, values):
    with pytest.raises(TrimError, match="^" + re.escape(f"family: values = {values!r}: expected a non-empty "
                                                        "list of finite numbers") + "$"):
        trim.family(r1, "cruise", "speed", values)
