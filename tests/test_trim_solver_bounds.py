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


class _Counting:
    def __init__(self, f, calls):
        self.f, self.calls = f, calls

    def __call__(self, *a, **k):
        self.calls.append(1)
        return self.f(*a, **k)

    def stats(self):
        return self.f.stats()


def test_a_good_guess_needs_newton_only(r1, monkeypatch):
    tp = trim.trim_cruise(r1, 1.2)
    make, calls = solver._solvers, []

    def counting(*args):
        ipopt, newton, resid = make(*args)
        return _Counting(ipopt, calls), newton, resid

    monkeypatch.setattr(solver, "_solvers", counting)
    again = trim.trim_cruise(r1, 1.2, guess=tp)
    assert calls == [] and again.residual < solver.RESIDUAL_TOL
