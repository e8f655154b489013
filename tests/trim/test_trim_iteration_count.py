"""A trim's reported iterations are every solver step it took: Newton from the guess, and
when that fails IPOPT and the Newton polish after it (each call's count read from CasADi's
own stats by the solver_calls fixture's wrapper)."""

from __future__ import annotations

import math

from petrel_ctrl import trim


def test_a_trim_through_ipopt_counts_newton_ipopt_and_the_polish(r1, solver_calls):
    fast = trim.trim_cruise(r1, 2.0)
    solver_calls.clear()
    # a 2 m/s cruise is far from a 0.4 m/s glide: Newton from it fails, IPOPT finds the glide
    tp = trim.trim_glide(r1, math.radians(-30), speed=0.4, guess=fast)
    assert [name for name, _ in solver_calls] == ["newton", "ipopt", "newton"]
    assert tp.residual < trim.RESIDUAL_TOL
    assert tp.iterations == sum(n for _, n in solver_calls) and solver_calls[-1][1] >= 1
