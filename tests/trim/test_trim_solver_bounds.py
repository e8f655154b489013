"""The trim solver takes Newton's root only inside the controls' bounds, and calls IPOPT
only when Newton from the guess fails."""

from __future__ import annotations

import math

import pytest

from petrel_ctrl import trim
from petrel_ctrl.errors import TrimError
from petrel_ctrl.trim import solver


@pytest.mark.parametrize("gamma_deg, kw, limit", [
    # Newton's roots here lie past a control's lower bound: lp = -0.234 m (45 deg climb at
    # 0.05 kg) and m0 = -1.44 kg (15 deg climb at 0.6 m/s), both outside Table 3's range
    (45.0, {"m0": 0.05}, "lp=min"),
    (15.0, {"speed": 0.6}, "m0=min"),
])
def test_a_root_past_a_lower_bound_is_no_trim(r1, gamma_deg, kw, limit):
    with pytest.raises(TrimError, match=rf"limits active at the best point: [^;]*{limit}"):
        trim.trim_glide(r1, math.radians(gamma_deg), **kw)


def test_a_good_guess_needs_newton_only(r1, ipopt_calls):
    tp = trim.trim_cruise(r1, 1.2)
    ipopt_calls.clear()
    again = trim.trim_cruise(r1, 1.2, guess=tp)
    assert ipopt_calls == [] and again.residual < solver.RESIDUAL_TOL
