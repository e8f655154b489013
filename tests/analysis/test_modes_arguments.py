"""modes() reads named states from a state-space model or a trim point: a transfer function
(no state names to label by) and a non-finite A matrix are named errors, not an
AttributeError or SciPy's ValueError."""

from __future__ import annotations

import re

import control
import numpy as np
import pytest

from petrel_ctrl.analysis.modal import modes
from petrel_ctrl.errors import InputError


def test_a_transfer_function_is_refused_with_what_it_is():
    with pytest.raises(InputError, match=re.escape("modes: expected a control.StateSpace with named states or a "
                                                   "TrimPoint, got TransferFunction")):
        modes(control.tf([1.0], [1.0, 1.0]))


def test_non_finite_entries_of_a_are_located():
    A = np.array([[-1.0, np.nan], [0.0, np.inf]])
    sys = control.ss(A, np.ones((2, 1)), np.eye(2), np.zeros((2, 1)), states=["u", "w"])
    with pytest.raises(InputError, match=re.escape("modes: the model's A matrix has non-finite entries at "
                                                   "[(0, 1), (1, 1)]")):
        modes(sys)


def test_a_static_gain_has_no_modes():
    assert modes(control.ss(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), [[2.0]])) == []
