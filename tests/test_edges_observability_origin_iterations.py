"""Edges a mutation sample found untested: a discrete model's observability uses
the discrete Gramian (the sum written out, as its controllability does); a scenario read
from a string names "<string>" in its errors; a trim reports the Newton iterations CasADi's
rootfinder took (a warm start from the answer needs fewer than a cold one, and a cold one
needs some)."""

from __future__ import annotations

import numpy as np
import pytest

from petrel_ctrl import analysis as an
from petrel_ctrl import trim
from petrel_ctrl.errors import ScenarioError
from petrel_ctrl.linearization import linearize
from petrel_ctrl.scenario import loads_scenario

# 1 m/s, 0.1 rad/s, 0.1 rad, 10 m (the analysis's state scales, written out)
_SCALE = {"u": 1, "v": 1, "w": 1, "p": 0.1, "q": 0.1, "r": 0.1, "phi": 0.1, "theta": 0.1, "psi": 0.1, "z": 10.0}


def test_a_discrete_models_observability_is_the_discrete_sum(r1):
    tp = trim.trim_glide(r1, np.radians(-30), speed=0.4)
    dt = 0.5
    d = linearize(tp, drop=("x", "y"), inputs=("m0", "lp"), dt=dt)
    outs = ["z", "theta"]
    o = an.observability(d, tp, outs, horizon=10.0)
    sx = np.array([_SCALE[n] for n in d.state_labels], dtype=float)
    A = np.asarray(d.A) / sx[:, None] * sx[None, :]
    C = (np.asarray(d.C) * sx[None, :])[[list(d.output_labels).index(n) for n in outs]]
    ref = np.zeros_like(A)
    Ak = np.eye(A.shape[0])
    for _ in range(20):  # 10 s / 0.5 s: sum_k A'^k C' C A^k
        ref += Ak.T @ C.T @ C @ Ak
        Ak = Ak @ A
    ev = np.linalg.eigvalsh(ref / dt)
    assert o.gramian_max == pytest.approx(ev[-1], rel=1e-9)
    assert o.gramian_min == pytest.approx(max(ev[0], 0.0), rel=1e-6, abs=1e-12 * ev[-1])


def test_a_scenario_string_names_its_origin_as_string():
    with pytest.raises(ScenarioError) as err:
        loads_scenario("x = 1")
    assert str(err.value) == "<string>: name is missing or not a string"


def test_a_trim_counts_its_newton_iterations(r1):
    cold = trim.trim_glide(r1, -0.5, speed=0.4)
    warm = trim.trim_glide(r1, -0.5, speed=0.4, guess=cold)
    assert cold.iterations >= 2 and warm.iterations < cold.iterations
    np.testing.assert_allclose(warm.x, cold.x, atol=1e-9)
