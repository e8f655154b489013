"""OSQP statuses the controller has no name for come back as OTHER (never applied, never
None): one a real OSQP solve returns (its run-time limit reached), and strings OSQP does not
use at all."""

from __future__ import annotations

import numpy as np
import osqp
import pytest
import scipy.sparse as sp

from petrel_ctrl.control import mpc


def test_a_run_time_limit_from_a_real_solve_is_other():
    rng = np.random.default_rng(3)
    n = 40
    s = osqp.OSQP()
    s.setup(sp.csc_matrix(np.eye(n)), np.ones(n), sp.csc_matrix(rng.random((n, n))), -np.ones(n), np.ones(n),
            verbose=False, time_limit=1e-9, eps_abs=1e-12, eps_rel=1e-12, check_termination=1)
    status = s.solve(raise_error=False).info.status
    assert status == "run time limit reached"
    assert mpc.status_of(status) is mpc.SolveStatus.OTHER


@pytest.mark.parametrize("status", ["", "Solved", "unsolved", "problem non convex", "interrupted by user"])
def test_strings_without_a_mapping_are_other(status):
    assert mpc.status_of(status) is mpc.SolveStatus.OTHER
