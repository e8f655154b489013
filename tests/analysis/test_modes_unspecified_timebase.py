"""A model with python-control's unspecified timebase (dt = None) is analysed as a
continuous one; dt = True (discrete, no period) is refused."""

from __future__ import annotations

import control
import numpy as np
import pytest

from petrel_ctrl.analysis.modal import modes
from petrel_ctrl.errors import InputError

A = np.array([[-0.5, 1.0], [-1.0, -0.5]])


def _sys(dt):
    return control.ss(A, np.zeros((2, 1)), np.eye(2), np.zeros((2, 1)), dt, states=["q", "theta"])


def test_dt_none_is_continuous():
    a, b = modes(_sys(None)), modes(_sys(0))
    assert [m.eigenvalue for m in a] == [m.eigenvalue for m in b]
    assert a[0].eigenvalue == pytest.approx(-0.5 + 1j) and a[0].dt == 0.0 and a[0].z is None


def test_dt_true_is_refused():
    with pytest.raises(InputError, match=r"unspecified sample time \(dt=True\)"):
        modes(_sys(True))
