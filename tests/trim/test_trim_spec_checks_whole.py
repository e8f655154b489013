"""Every trim kind's spec checks, read whole: the kind, the argument, its value and unit, and
the range it must lie in (Table 3's control limits for R1, or the kind's own range)."""

from __future__ import annotations

import pytest

from petrel_ctrl import trim
from petrel_ctrl.errors import TrimError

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
