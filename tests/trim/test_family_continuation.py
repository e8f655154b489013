"""A trim family is solved by continuation: each point from its neighbour's solution."""

from __future__ import annotations

import numpy as np
import pytest

from petrel_ctrl import trim
from petrel_ctrl.trim import families


def test_each_point_starts_from_the_previous_one(r1, monkeypatch):
    fn, sweeps = families._FAMILY_KINDS["cruise"]
    guesses = []

    def spy(vehicle, *args, guess=None, **kwargs):
        guesses.append(guess)
        return fn(vehicle, *args, guess=guess, **kwargs)

    monkeypatch.setitem(families._FAMILY_KINDS, "cruise", (spy, sweeps))
    fam = trim.family(r1, "cruise", "speed", np.linspace(0.8, 1.4, 4))
    assert len(fam.points) == 4
    # the first cold, every later one from the point before it (the same object)
    assert guesses[0] is None
    assert all(g is p for g, p in zip(guesses[1:], fam.points[:-1]))
    # and the family is what each point alone gives
    for p, speed in zip(fam.points, fam.values):
        alone = trim.trim_cruise(r1, float(speed))
        np.testing.assert_allclose(p.x, alone.x, atol=1e-9)
        assert p.u_named["n"] == pytest.approx(alone.u_named["n"], abs=1e-9)
