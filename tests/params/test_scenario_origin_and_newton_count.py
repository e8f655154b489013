"""Edges a mutation sample found untested: a scenario read from a string names
"<string>" in its errors; a trim reports the Newton iterations CasADi's
rootfinder took (a warm start from the answer needs fewer than a cold one, and a cold one
needs some)."""

from __future__ import annotations

import numpy as np
import pytest

from petrel_ctrl import trim
from petrel_ctrl.errors import ScenarioError
from petrel_ctrl.scenario import loads_scenario

def test_a_scenario_string_names_its_origin_as_string():
    with pytest.raises(ScenarioError) as err:
        loads_scenario("x = 1")
    assert str(err.value) == "<string>: name is missing or not a string"


def test_a_trim_counts_its_newton_iterations(r1):
    cold = trim.trim_glide(r1, -0.5, speed=0.4)
    warm = trim.trim_glide(r1, -0.5, speed=0.4, guess=cold)
    assert cold.iterations >= 2 and warm.iterations < cold.iterations
    np.testing.assert_allclose(warm.x, cold.x, atol=1e-9)
