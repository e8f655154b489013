"""controllability and observability check their tolerance and horizon, name an input that
is not a PETREL control (its Table 3 range is what scales the Gramian), and observability,
which scales no input, reads a model whatever its inputs are called."""

from __future__ import annotations

import math
import re

import control
import numpy as np
import pytest

from petrel_ctrl import trim
from petrel_ctrl.analysis import controllability, observability
from petrel_ctrl.errors import InputError
from petrel_ctrl.linearization import linearize


@pytest.fixture(scope="module")
def cruise(r1):
    tp = trim.trim_cruise(r1, speed=1.5)
    return tp, linearize(tp, drop=("x", "y"))


@pytest.mark.parametrize("fn", ["controllability", "observability"])
@pytest.mark.parametrize("kwargs, message", [
    (dict(tol=0.0), "tol = 0.0; expected a number in (0, 1)"),
    (dict(tol=-1e-9), "tol = -1e-09; expected a number in (0, 1)"),
    (dict(tol=1.0), "tol = 1.0; expected a number in (0, 1)"),
    (dict(tol=math.nan), "tol = nan; expected a number in (0, 1)"),
    (dict(horizon=0.0), "horizon = 0.0 s; expected a finite number > 0"),
    (dict(horizon=-60.0), "horizon = -60.0 s; expected a finite number > 0"),
    (dict(horizon=math.inf), "horizon = inf s; expected a finite number > 0"),
])
def test_tolerance_and_horizon_are_checked(cruise, fn, kwargs, message):
    tp, sys = cruise
    call = {"controllability": lambda: controllability(sys, tp, **kwargs),
            "observability": lambda: observability(sys, tp, ["theta", "z"], **kwargs)}[fn]
    with pytest.raises(InputError, match="^" + re.escape(f"{fn}: {message}")):
        call()


def _renamed_inputs(sys):
    return control.ss(sys.A, sys.B, sys.C, sys.D, states=list(sys.state_labels),
                      inputs=[f"cmd{k}" for k in range(sys.ninputs)], outputs=list(sys.output_labels))


def test_an_input_that_is_not_a_petrel_control_is_named(cruise):
    tp, sys = cruise
    with pytest.raises(InputError, match=re.escape("controllability: the model's inputs ['cmd0', 'cmd1'")):
        controllability(_renamed_inputs(sys), tp)


def test_observability_does_not_read_the_inputs(cruise):
    tp, sys = cruise
    a = observability(sys, tp, ["theta", "z"])
    b = observability(_renamed_inputs(sys), tp, ["theta", "z"])
    assert (a.rank, a.n) == (b.rank, b.n)
    assert a.gramian_min == b.gramian_min and a.gramian_max == b.gramian_max
    assert a.weakest == b.weakest
    # and the boundary values inside the ranges are accepted
    c = observability(sys, tp, ["theta", "z"], tol=1e-15, horizon=1e-3)
    assert np.isfinite(c.gramian_max) and c.gramian_max > 0
