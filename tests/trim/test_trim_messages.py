"""What a trim says: error names, angles and limits in its description, every spec check
read whole, the turn radius range, and active limits' labels."""

from __future__ import annotations

import dataclasses
import math
import re

import pytest

from petrel_ctrl import trim
from petrel_ctrl.errors import TrimError
from petrel_ctrl.trim.solver import _fmt_spec


# --- test_trim_error_names --------------------------------------------------------
# A trim error names the request that failed (what a user calls), for the checks whose
# messages no other test reads: equilibrium() without gravity, and a glide's |m0| out of its
# range.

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


# --- test_trim_messages_angles_and_limits -----------------------------------------
# A trim's description gives its angles in degrees and everything else as it is; and a
# failed trim with two limits active at its best point lists both.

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


# --- test_trim_spec_checks_whole --------------------------------------------------
# Every trim kind's spec checks, read whole: the kind, the argument, its value and unit, and
# the range it must lie in (Table 3's control limits for R1, or the kind's own range).

CASES = [
    (lambda v: trim.trim_spiral(v, m0=0.9, lp=0.01, gamma_r=0.3), "spiral trim: m0 = 0.9 kg is outside [-0.7, 0.7] kg"),
    (lambda v: trim.trim_spiral(v, m0=0.5, lp=0.3, gamma_r=0.3), "spiral trim: lp = 0.3 m is outside [-0.2, 0.2] m"),
    (lambda v: trim.trim_spiral(v, m0=0.5, lp=0.01, gamma_r=2.0),
     "spiral trim: gamma_r = 2 rad is outside [-1.5708, 1.5708] rad (114.6 deg, outside [-90, 90] deg)"),
    (lambda v: trim.trim_spiral(v, m0=0.5, lp=0.01, radius=3.0), "spiral trim: radius = 3 m is outside [5, 100000] m"),
    (lambda v: trim.trim_turn(v, n=20.0, delta_v=0.3), "turn trim: n = 20 rev/s is outside [-17, 17] rev/s"),
    (lambda v: trim.trim_turn(v, n=13.3, delta_v=0.9),
     "turn trim: delta_v = 0.9 rad is outside [-0.785398, 0.785398] rad (51.57 deg, outside [-45, 45] deg)"),
    (lambda v: trim.trim_turn(v, n=13.3, delta_v=0.3, level=False, delta_h=0.9),
     "turn trim: delta_h = 0.9 rad is outside [-0.785398, 0.785398] rad (51.57 deg, outside [-45, 45] deg)"),
    (lambda v: trim.trim_turn(v, n=-3.0, delta_v=0.3), "turn trim: n = -3 rev/s: a thrust-mode turn needs n > 0"),
    (lambda v: trim.trim_cruise(v, n=20.0), "cruise trim: n = 20 rev/s is outside [-17, 17] rev/s"),
    (lambda v: trim.trim_cruise(v, n=-2.0), "cruise trim: n = -2 rev/s: forward cruise needs n > 0"),
    (lambda v: trim.trim_cruise(v, speed=1.0, m0=0.9), "cruise trim: m0 = 0.9 kg is outside [-0.7, 0.7] kg"),
    (lambda v: trim.trim_cruise(v, speed=4.0), "cruise trim: speed = 4 m/s is outside [0.05, 3] m/s"),
    (lambda v: trim.trim_cruise(v, speed=float("nan")), "cruise trim: speed = nan: expected a finite number"),
    (lambda v: trim.trim_glide(v, -0.5, speed=3.0), "glide trim: speed = 3 m/s is outside [0.02, 2] m/s"),
    (lambda v: trim.trim_glide(v, -0.5, m0=0.9), "glide trim: |m0| = 0.9 kg is outside [0.001, 0.7] kg"),
    (lambda v: trim.trim_glide(v, -1.5, m0=0.5),
     "glide trim: path_angle = -1.5 rad is outside [-1.39626, 1.39626] rad (-85.94 deg, outside [-80, 80] deg)"),
    (lambda v: trim.equilibrium(v, {"m0": 0.3, "lp": 0.5}), "equilibrium trim: lp = 0.5 m is outside [-0.2, 0.2] m"),
    (lambda v: trim.equilibrium(v, {"m0": 0.3, "rudder": 0.5}),
     "equilibrium: unknown control(s) ['rudder']; expected ['m0', 'lp', 'gamma_r', 'n', 'delta_h', 'delta_v']"),
]


@pytest.mark.parametrize("call, message", CASES, ids=[m for _, m in CASES])
def test_a_spec_outside_its_range_is_refused_whole(r1, call, message):
    with pytest.raises(TrimError) as err:
        call(r1)
    assert str(err.value) == message


def test_reverse_thrust_is_refused_from_a_guess_too(r1):
    near = trim.equilibrium(r1, {"n": 13.3, "delta_h": -0.1})
    with pytest.raises(TrimError) as err:
        trim.equilibrium(r1, {"n": -5.0}, guess=near)
    assert str(err.value) == ("equilibrium: n = -5 rev/s: reverse thrust is outside the model's "
                              "forward-flight domain (body-axis drag, docs/model.md sec. 8)")


# --- test_trim_turn_radius --------------------------------------------------------
# The turn trim's radius range is the one its error message states.

@pytest.mark.parametrize("radius", [1.9, -1.9, 0.0, 2e5])
def test_a_radius_outside_2_m_to_100_km_is_refused_with_the_range(r1, radius):
    with pytest.raises(TrimError, match=r"turn trim: radius = .* m is outside \[2, 100000\] m"):
        trim.trim_turn(r1, n=13.3, radius=radius)


def test_a_radius_of_2_5_m_passes_the_range_check_and_fails_on_the_rudder(r1):
    # inside the range: the solver runs, and stops on the rudder's limit, not on the range
    with pytest.raises(TrimError) as err:
        trim.trim_turn(r1, n=13.3, radius=2.5)
    assert "outside [" not in str(err.value) and "turn trim" in str(err.value)


# --- test_trim_active_limits_labels -----------------------------------------------
# The trim's active limits: a control at either end of its Table 3 range is listed with
# that end, one inside it is not, and a control without a range (limits [0, 0]: a vehicle
# without a roll mass) is listed at its min on every trim, whatever round-off the solver
# leaves on it (it came back as 3e-24 rad on a glide, which is past a max of 0).

@pytest.mark.parametrize("path_deg", [-30.0, 30.0])
def test_a_control_without_range_is_at_its_min(r1, with_control_range, path_deg):
    v = with_control_range(r1, "gamma_r", 0.0, 0.0)
    tp = trim.trim_glide(v, math.radians(path_deg), 0.5)
    assert tp.active_limits == ("gamma_r=min",)
    assert trim.trim_glide(r1, math.radians(path_deg), 0.5).active_limits == ()


@pytest.mark.parametrize("end", ["min", "max"])
def test_a_glide_at_a_ballast_limit_lists_that_end(r1, end):
    lo, hi = r1.limits.bounds("m0")
    m0, path = (lo, math.radians(25.0)) if end == "min" else (hi, math.radians(-25.0))
    tp = trim.trim_glide(r1, path, m0=m0)
    assert tp.u_named["m0"] == m0 and tp.active_limits == (f"m0={end}",)
