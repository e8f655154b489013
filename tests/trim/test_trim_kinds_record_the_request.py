"""Each trim kind records what it was asked (kind and spec) on every path, including the
paths that start from a given guess; the dispatcher names a missing glide angle; a radius-given
spiral's first guess puts Newton within reach of the root."""

from __future__ import annotations

import math

import numpy as np
import pytest

from petrel_ctrl import trim
from petrel_ctrl.errors import TrimError


def test_an_equilibrium_from_a_guess_is_still_an_equilibrium(r1):
    controls = {"m0": 0.5, "lp": 0.05}
    cold = trim.equilibrium(r1, controls)
    warm = trim.equilibrium(r1, {"m0": 0.5, "lp": 0.04}, guess=cold)
    assert warm.kind == "equilibrium"
    # every control is in the spec, the unnamed ones at 0
    assert warm.spec == {"m0": 0.5, "lp": 0.04, "n": 0.0, "delta_h": 0.0, "delta_v": 0.0,
                         "gamma_r": 0.0}
    assert warm.u_named["lp"] == 0.04 and warm.residual < trim.RESIDUAL_TOL


def test_a_turn_records_its_rudder_and_from_a_guess_solves_the_same_turn(r1):
    cold = trim.trim_turn(r1, n=13.3, delta_v=0.35)
    assert cold.kind == "turn" and cold.spec == {"n": 13.3, "delta_v": 0.35}
    near = trim.trim_turn(r1, n=13.3, delta_v=0.3)
    warm = trim.trim_turn(r1, n=13.3, delta_v=0.35, guess=near)
    assert warm.kind == "turn" and warm.spec == {"n": 13.3, "delta_v": 0.35}
    assert warm.u_named["delta_v"] == 0.35
    # the same equilibrium, whichever start
    np.testing.assert_allclose(warm.x, cold.x, atol=1e-9)
    np.testing.assert_allclose(warm.u, cold.u, atol=1e-9)
    assert warm.psi_dot == pytest.approx(cold.psi_dot, abs=1e-10)


def test_a_helix_from_a_guess_records_its_elevator(r1):
    near = trim.trim_turn(r1, n=13.3, delta_v=0.35, level=False, delta_h=-0.08)
    tp = trim.trim_turn(r1, n=13.3, delta_v=0.35, level=False, delta_h=-0.09, guess=near)
    assert tp.spec == {"n": 13.3, "delta_h": -0.09, "delta_v": 0.35}
    assert tp.u_named["delta_h"] == -0.09


def test_the_dispatcher_names_a_missing_glide_angle(r1):
    with pytest.raises(TrimError, match=r"^glide trim: path_angle \[rad\] is required$"):
        trim.solve(r1, "glide", speed=0.4)


@pytest.mark.parametrize("m0, lp, radius", [(0.5, 0.01, 240.0), (0.5, 0.01, -250.0),
                                            (-0.4, -0.03, 200.0), (0.3, 0.03, 160.0)])
def test_a_radius_given_spiral_converges_by_newton_from_its_guess(r1, m0, lp, radius):
    # the roll-mass guess (from the radius) puts the start inside Newton's basin: a handful of
    # iterations from the guess. Without it (gamma_r = 0 at the start) Newton leaves the bounds
    # and IPOPT is needed, 17 to 38 iterations, to reach the same root.
    tp = trim.trim_spiral(r1, m0=m0, lp=lp, radius=radius)
    assert tp.outputs["radius"] * math.copysign(1.0, tp.psi_dot) == pytest.approx(radius, rel=1e-8)
    assert tp.iterations <= 12, tp.iterations


# (kind, arguments, the spec recorded, the variables solved for): from each kind's docstring
_D = math.radians
RECORDS = [
    ("cruise", dict(speed=1.5), {"speed": 1.5, "m0": 0.0},
     {"u", "v", "w", "phi", "theta", "n", "delta_h", "delta_v"}),
    ("cruise", dict(n=13.3), {"n": 13.3, "m0": 0.0},
     {"u", "v", "w", "phi", "theta", "delta_h", "delta_v"}),
    ("cruise", dict(speed=1.0, m0=0.3), {"speed": 1.0, "m0": 0.3},
     {"u", "v", "w", "phi", "theta", "n", "delta_h", "delta_v"}),
    ("glide", dict(path_angle=_D(-30), speed=0.4), {"path_angle": _D(-30), "speed": 0.4},
     {"u", "v", "w", "phi", "theta", "m0", "lp", "gamma_r"}),
    # m0 is given as a magnitude; a climb is light: recorded with its sign
    ("glide", dict(path_angle=_D(35), m0=0.5), {"path_angle": _D(35), "m0": -0.5},
     {"u", "v", "w", "phi", "theta", "lp", "gamma_r"}),
    ("turn", dict(n=10.0, radius=-25.0), {"n": 10.0, "radius": -25.0},
     {"u", "v", "w", "phi", "theta", "psi_dot", "delta_h", "delta_v"}),
    ("turn", dict(n=13.3, delta_v=0.35, level=False, delta_h=-0.09),
     {"n": 13.3, "delta_h": -0.09, "delta_v": 0.35}, {"u", "v", "w", "phi", "theta", "psi_dot"}),
    ("spiral", dict(m0=0.5, lp=0.01, gamma_r=0.35), {"m0": 0.5, "lp": 0.01, "gamma_r": 0.35},
     {"u", "v", "w", "phi", "theta", "psi_dot"}),
    ("spiral", dict(m0=-0.4, lp=-0.03, radius=300.0), {"m0": -0.4, "lp": -0.03, "radius": 300.0},
     {"u", "v", "w", "phi", "theta", "psi_dot", "gamma_r"}),
]


@pytest.mark.parametrize("kind, kw, spec, free", RECORDS)
def test_each_kind_records_its_spec_and_unknowns_cold_and_from_a_guess(r1, kind, kw, spec, free):
    cold = trim.solve(r1, kind, **dict(kw))
    warm = trim.solve(r1, kind, **dict(kw), guess=cold)
    for tp in (cold, warm):
        assert tp.kind == kind
        assert tp.spec == pytest.approx(spec, abs=0) and set(tp.spec) == set(spec)
        assert set(tp.free) == free
        assert set(tp.fixed) == set(trim.TRIM_VARIABLES) - free
        assert tp.residual < trim.RESIDUAL_TOL
    # from the answer itself Newton stays on it
    np.testing.assert_allclose(warm.x, cold.x, atol=1e-10)
    np.testing.assert_allclose(warm.u, cold.u, atol=1e-10)
    assert warm.iterations <= 3
