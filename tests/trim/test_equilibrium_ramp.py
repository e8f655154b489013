"""The forward trim's fallback: when the controls cannot be solved for at once, the turning
controls are ramped in from the straight motion, and the same equilibrium comes out."""

from __future__ import annotations

import numpy as np
import pytest

from petrel_ctrl import trim
from petrel_ctrl.errors import TrimError
from petrel_ctrl.trim import kinds


@pytest.mark.parametrize("controls", [{"n": 13.3, "delta_v": 0.4, "delta_h": -0.05},
                                      {"m0": 0.5, "lp": 0.01, "gamma_r": 0.35}])
def test_a_failed_direct_solve_falls_back_to_the_ramp(r1, monkeypatch, controls):
    direct = trim.equilibrium(r1, controls)
    solve, seen = kinds._solve, []

    def first_fails(vehicle, kind, spec, fixed, conditions, guess, depth):
        seen.append(dict(fixed))
        if len(seen) == 1:
            raise TrimError("refused for the test")
        return solve(vehicle, kind, spec, fixed, conditions, guess, depth)

    monkeypatch.setattr(kinds, "_solve", first_fails)
    ramped = trim.equilibrium(r1, controls)
    # tried at once, then the straight motion and 4 steps of gamma_r and delta_v
    assert len(seen) == 1 + 1 + 4
    assert seen[1]["gamma_r"] == 0.0 and seen[1]["delta_v"] == 0.0
    for k, fixed in enumerate(seen[2:], start=1):
        for name in ("gamma_r", "delta_v"):
            assert fixed[name] == pytest.approx(controls.get(name, 0.0) * k / 4, abs=1e-15)
        # the other controls are held at their values all along
        for name in ("n", "m0", "lp", "delta_h"):
            assert fixed[name] == controls.get(name, 0.0)
    np.testing.assert_allclose(ramped.x, direct.x, atol=1e-9)
    assert ramped.psi_dot == pytest.approx(direct.psi_dot, abs=1e-10)


def test_every_attempt_failing_raises_the_last_error(r1, monkeypatch):
    calls = []

    def always_fails(*args):
        calls.append(args[3])
        raise TrimError(f"attempt {len(calls)}")

    monkeypatch.setattr(kinds, "_solve", always_fails)
    with pytest.raises(TrimError, match=r"attempt 3$"):
        trim.equilibrium(r1, {"n": 13.3, "delta_v": 0.4})
    # at once, then the straight motion of the 4-step and of the 12-step ramps
    assert len(calls) == 3
