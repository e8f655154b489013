"""The first guesses of every trim kind put Newton within reach of the root across the
envelope: a cold trim never needs the IPOPT fallback, and converges in a few Newton steps.
(The guesses are physical estimates: a glide's attack angle and buoyancy from the drag, a
cruise's propeller speed from thrust = drag, a turn's rudder from its radius.)"""

from __future__ import annotations

import math

import pytest

from petrel_ctrl import trim

_D = math.radians
CASES = [
    ("glide", dict(path_angle=_D(-25), speed=0.3)), ("glide", dict(path_angle=_D(-35), speed=0.5)),
    ("glide", dict(path_angle=_D(-45), speed=0.5)), ("glide", dict(path_angle=_D(25), speed=0.3)),
    ("glide", dict(path_angle=_D(35), speed=0.5)), ("glide", dict(path_angle=_D(45), speed=0.5)),
    ("glide", dict(path_angle=_D(-25), m0=0.5)), ("glide", dict(path_angle=_D(-35), m0=0.2)),
    ("glide", dict(path_angle=_D(25), m0=0.2)), ("glide", dict(path_angle=_D(45), m0=0.5)),
    ("cruise", dict(speed=0.5)), ("cruise", dict(speed=2.0)), ("cruise", dict(n=5.0)), ("cruise", dict(n=15.0)),
    ("cruise", dict(speed=1.0, m0=0.3)),
    ("equilibrium", dict(m0=0.3, lp=0.03)), ("equilibrium", dict(m0=-0.3, lp=0.0)),
    ("equilibrium", dict(m0=0.6, lp=0.0)), ("equilibrium", dict(n=13.3, delta_h=-0.1)),
    ("turn", dict(n=13.3, delta_v=0.3)), ("turn", dict(n=13.3, radius=20.0)), ("turn", dict(n=10.0, radius=-25.0)),
    ("spiral", dict(m0=0.5, lp=0.01, gamma_r=0.35)),
]


@pytest.mark.parametrize("kind, spec", CASES)
def test_a_cold_trim_is_found_by_newton_from_its_first_guess(r1, kind, spec, ipopt_calls):
    tp = trim.solve(r1, kind, **dict(spec))
    assert ipopt_calls == [], f"IPOPT was needed for {kind} {spec}"
    assert tp.residual < trim.RESIDUAL_TOL
    # Newton converges quadratically from a good start: a handful of iterations (of the
    # last solve, for the kinds that continue from a simpler motion)
    assert tp.iterations <= 9, tp.iterations
