"""frequency_response, margins and disk_margin_curve take SISO loops and finite frequencies
>= 0; anything else is a named error (a MIMO model's responses were returned flattened, a
NaN frequency passed on as a NaN response, a pole on the grid was a LinAlgError)."""

from __future__ import annotations

import math
import re

import control
import numpy as np
import pytest

from petrel_ctrl.analysis.channels import disk_margin_curve, frequency_response, margins
from petrel_ctrl.errors import InputError

MIMO = control.ss(-np.eye(2), np.eye(2), np.eye(2), np.zeros((2, 2)))
L = control.tf([1.0], [1.0, 1.0, 0.0])  # an integrator and a lag


@pytest.mark.parametrize("call, what", [
    (lambda: frequency_response(MIMO, [1.0]), "frequency_response"),
    (lambda: margins(MIMO), "margins"),
    (lambda: disk_margin_curve(MIMO, np.array([1.0])), "disk_margin_curve"),
    (lambda: margins(control.ss(-np.eye(2), np.ones((2, 1)), np.eye(2), np.zeros((2, 1)))), "margins"),
])
def test_a_system_that_is_not_siso_is_named(call, what):
    with pytest.raises(InputError, match=f"^{what}: the system has [12] inputs and 2 outputs; expected a "
                                         "single-input single-output loop$"):
        call()


@pytest.mark.parametrize("omega, shown", [
    ([-1.0, 1.0], "[-1.  1.]"),
    ([math.nan], "[nan]"),
    ([1.0, math.inf], "[ 1. inf]"),
    (np.ones((2, 2)), "[[1. 1.]\n [1. 1.]]"),
    ("fast", "['fast']"),
    ("1.5", "['1.5']"),  # not read as a number
    ([True, False], "[ True False]"),
    ([1j], "[0.+1.j]"),
    ([None], "[None]"),
    ([[1.0], [1.0, 2.0]], "[[1.0], [1.0, 2.0]]"),  # ragged: shown as given
])
@pytest.mark.parametrize("fn", [frequency_response, disk_margin_curve])
def test_frequencies_must_be_finite_and_not_negative(fn, omega, shown):
    with pytest.raises(InputError, match="^" + re.escape(f"{fn.__name__}: omega = {shown}; expected a frequency "
                                                         "or a 1-D array of finite frequencies >= 0 [rad/s]")):
        fn(L, omega)


@pytest.mark.parametrize("fn", [frequency_response, disk_margin_curve])
def test_integer_frequencies_are_frequencies(fn):
    np.testing.assert_array_equal(fn(L, [1, 2]), fn(L, np.array([1.0, 2.0])))
    np.testing.assert_array_equal(fn(L, 3), fn(L, np.array([3.0])))


def test_a_pole_on_the_grid_is_named_and_the_grid_beside_it_is_not():
    with pytest.raises(InputError, match="^disk_margin_curve: the loop has a pole on the frequency grid"):
        disk_margin_curve(L, np.array([0.0, 1.0]))
    # at 1 rad/s: L = 1 / (j (1 + j)) = (-1 - j) / 2, alpha = 2 |1 + L| / |1 - L|
    Lw = 1.0 / (1j * (1j + 1.0))
    assert disk_margin_curve(L, np.array([1.0]))[0] == pytest.approx(2 * abs(1 + Lw) / abs(1 - Lw), rel=1e-12)
    # zero itself is a frequency a loop without an integrator is evaluated at
    assert frequency_response(control.tf([2.0], [1.0, 1.0]), [0.0])[0] == pytest.approx(2.0)
