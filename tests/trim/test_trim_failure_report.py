"""A trim that is not found says so in full: what was asked, the best residual against the
tolerance, what was tried, the limits active at the best point (which the best point shows at
their bounds), the unknowns and the fixed values, and the best point itself."""

from __future__ import annotations

import ast
import math
import re

import pytest

from petrel_ctrl import trim
from petrel_ctrl.errors import TrimError

_PATTERN = re.compile(
    r"^no equilibrium found for (?P<what>\w+ trim \(.*\)): best scaled residual (?P<res>[0-9.e+-]+) "
    r"\(tolerance 1e-09\) after Newton from the guess, then IPOPT \((?P<status>\w+)\) and Newton; "
    r"limits active at the best point: (?P<limits>[^;]+); solved for (?P<free>\[.*?\]) "
    r"with (?P<fixed>\{.*?\}) fixed; best point: (?P<best>.*)$")


@pytest.mark.parametrize("call, what, limit, free", [
    (lambda v: trim.trim_cruise(v, 2.6), "cruise trim (speed=2.6, m0=0)", "n=max",
     ["u", "v", "w", "phi", "theta", "n", "delta_h", "delta_v"]),
    (lambda v: trim.trim_glide(v, math.radians(45), m0=0.05), "glide trim (path_angle=45 deg, m0=-0.05)",
     "lp=min", ["u", "v", "w", "phi", "theta", "lp", "gamma_r"]),
    (lambda v: trim.trim_turn(v, n=13.3, radius=3.0), "turn trim (n=13.3, radius=3)", "delta_v=max",
     ["u", "v", "w", "phi", "theta", "psi_dot", "delta_h", "delta_v"]),
])
def test_the_failure_report_is_complete_and_consistent(r1, call, what, limit, free):
    with pytest.raises(TrimError) as err:
        call(r1)
    m = _PATTERN.match(str(err.value))
    assert m, str(err.value)
    assert m["what"] == what
    assert float(m["res"]) > trim.RESIDUAL_TOL
    assert m["limits"] == limit
    assert ast.literal_eval(m["free"]) == free
    fixed = ast.literal_eval(m["fixed"])
    assert set(fixed) | set(free) == set(trim.TRIM_VARIABLES) and not set(fixed) & set(free)
    best = dict(kv.split("=") for kv in m["best"].split(", "))
    assert list(best) == list(trim.TRIM_VARIABLES)
    for k, v in fixed.items():
        assert float(best[k]) == pytest.approx(v, abs=1e-12)
    name, side = limit.split("=")
    lo, hi = r1.limits.bounds(name)
    assert float(best[name]) == pytest.approx(hi if side == "max" else lo, rel=1e-4)
