"""What one MPC step's QP came to: OSQP's statuses mapped to the controller's own
(:class:`SolveStatus`: only ``SOLVED`` gives a plan to apply) and the step's result
(:class:`SolveResult`: plan, path, iterations, solve time, planned slack), as cvxpy's
``osqp_qpif.STATUS_MAP`` maps a solver's words to its own.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

__all__ = ["SolveStatus", "SolveResult", "status_of"]


class SolveStatus(enum.Enum):
    """OSQP outcomes, mapped to what the controller does with them."""

    SOLVED = "solved"
    INACCURATE = "solved inaccurate"
    MAX_ITER = "maximum iterations"
    PRIMAL_INFEASIBLE = "primal infeasible"
    DUAL_INFEASIBLE = "dual infeasible"
    NON_FINITE_DATA = "non-finite data"
    OTHER = "other"


def status_of(osqp_status: str) -> SolveStatus:
    """The controller's status for one of OSQP's status strings (anything unknown: OTHER)."""
    return _STATUS_MAP.get(osqp_status, SolveStatus.OTHER)


_STATUS_MAP = {
    "solved": SolveStatus.SOLVED,
    "solved inaccurate": SolveStatus.INACCURATE,
    "maximum iterations reached": SolveStatus.MAX_ITER,
    "primal infeasible": SolveStatus.PRIMAL_INFEASIBLE,
    "primal infeasible inaccurate": SolveStatus.PRIMAL_INFEASIBLE,
    "dual infeasible": SolveStatus.DUAL_INFEASIBLE,
    "dual infeasible inaccurate": SolveStatus.DUAL_INFEASIBLE,
}

@dataclass(frozen=True)
class SolveResult:
    """One step's QP outcome.

    Attributes
    ----------
    status : SolveStatus
    plan : ndarray, shape (N, nu), or None
        The planned inputs (scaled deviations), None unless solved.
    iterations : int
        OSQP's ADMM iterations (0 on the unconstrained-optimum path).
    solve_time_s : float
        Wall time of the step's solve [s].
    path : {'unconstrained', 'active set', 'daqp', 'osqp', 'none'}
        How it was solved ('none': non-finite data, no solve; 'unconstrained' and 'active
        set' are the exact optima of :meth:`LinearMPC._unconstrained` and
        :meth:`LinearMPC._active_set`).
    osqp_status : str
        OSQP's own status string ('' when OSQP did not run).
    max_slack : float
        Largest planned soft-bound violation [rad of pitch, m of depth]; 0 when they hold.
    """

    status: SolveStatus
    plan: np.ndarray | None
    iterations: int
    solve_time_s: float
    path: str
    osqp_status: str = ""
    max_slack: float = 0.0

    @property
    def solved(self) -> bool:
        return self.status is SolveStatus.SOLVED and self.plan is not None
