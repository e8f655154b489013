"""A trim's reported iterations are every solver step it took: Newton from the guess, and
when that fails IPOPT and the Newton polish after it (each call's count read from CasADi's
own stats by a wrapper around the solvers)."""

from __future__ import annotations

import math

import pytest

from petrel_ctrl import trim
from petrel_ctrl.trim import solver


@pytest.fixture
def solver_log(monkeypatch) -> list:
    make, log = solver._solvers, []

    class Spy:
        def __init__(self, f, name):
            self.f, self.name = f, name

        def __call__(self, *a, **k):
            out = self.f(*a, **k)
            log.append((self.name, int(self.f.stats()["iter_count"])))
            return out

        def stats(self):
            return self.f.stats()

    def spying(*args):
        ipopt, newton, resid = make(*args)
        return Spy(ipopt, "ipopt"), Spy(newton, "newton"), resid

    monkeypatch.setattr(solver, "_solvers", spying)
    return log


def test_a_trim_through_ipopt_counts_newton_ipopt_and_the_polish(r1, solver_log):
    fast = trim.trim_cruise(r1, 2.0)
    solver_log.clear()
    # a 2 m/s cruise is far from a 0.4 m/s glide: Newton from it fails, IPOPT finds the glide
    tp = trim.trim_glide(r1, math.radians(-30), speed=0.4, guess=fast)
    assert [name for name, _ in solver_log] == ["newton", "ipopt", "newton"]
    assert tp.residual < trim.RESIDUAL_TOL
    assert tp.iterations == sum(n for _, n in solver_log) and solver_log[-1][1] >= 1
