"""A second QP backend for the MPC's constrained steps: the QP condensed once onto the null
space of its dynamics and solved by DAQP (a dual active-set method: exact at its
tolerances, allocation-free after its setup, and a few tenths of a millisecond where
OSQP's ADMM takes hundreds of iterations; ``analyses/bench_mpc.py``).

Variables as the QP's, z = [x_0..x_N, u_0..u_{N-1}, slacks] (scaled deviations).  The
equality rows (initial state and dynamics) are A_eq z = b, with only b changing from step
to step: z = A_eq^+ b + N w with N an orthonormal basis of A_eq's null space, so the step
is the dense QP  min 1/2 w' (N' P N) w + (N' (P z_p + q))' w  s.t.  l - G z_p <= G N w <=
u - G z_p, whose matrices are built once.
"""

from __future__ import annotations

import copy
from ctypes import c_int

import numpy as np
import scipy.linalg
import scipy.sparse as sp

from ...errors import InputError

__all__ = ["CondensedQP", "DAQP_PRIMAL_TOL"]

#: DAQP's primal feasibility tolerance in the scaled variables (its default is 1e-6; the
#: active-set shortcut holds 1e-9)
DAQP_PRIMAL_TOL = 1e-9
_BIG = 1e30  # DAQP's infinity


class CondensedQP:
    """The MPC's QP on the null space of its equalities, in a DAQP workspace (module docstring).

    Parameters
    ----------
    H : sparse matrix
        The cost, upper triangle (as OSQP takes it), (nz, nz).
    A : sparse matrix
        The constraints: the ``n_eq`` equality rows first, then the inequality rows.
    n_eq : int
        How many rows of ``A`` are equalities.
    """

    def __init__(self, H: sp.spmatrix, A: sp.spmatrix, n_eq: int) -> None:
        try:
            import daqp
        except ImportError:
            raise InputError("the MPC's 'daqp' QP backend needs the daqp package (pip install daqp); "
                             "the default backend, 'osqp', needs nothing more") from None
        P = sp.triu(H).toarray()
        P = P + np.triu(P, 1).T
        A = sp.csr_matrix(A)
        A_eq, self.G = A[:n_eq].toarray(), A[n_eq:].toarray()
        self.n_eq = n_eq
        self.N = scipy.linalg.null_space(A_eq)
        self.A_eq_pinv = np.linalg.pinv(A_eq)
        self.PN = P @ self.N
        H_w = self.N.T @ self.PN
        self.H_w = 0.5 * (H_w + H_w.T)
        self.GN = self.G @ self.N
        self._daqp = daqp
        self._setup()

    def _setup(self) -> None:
        m = self.G.shape[0]
        self.model = self._daqp.Model()
        flag, _ = self.model.setup(self.H_w, np.zeros(self.H_w.shape[0]), self.GN, np.full(m, _BIG),
                                   np.full(m, -_BIG), np.zeros(m, dtype=c_int))
        if flag < 0:
            raise InputError(f"DAQP could not set up the MPC's condensed QP (exit flag {flag})")
        self.model.settings = {**self.model.settings, "primal_tol": DAQP_PRIMAL_TOL}

    def fresh(self) -> CondensedQP:
        """The same condensed matrices (shared, never written to) in a new DAQP workspace:
        it solves as a new one does, whatever this one solved before."""
        new = copy.copy(self)
        new._setup()
        return new

    def solve(self, q: np.ndarray, l: np.ndarray, u: np.ndarray) -> tuple[np.ndarray | None, np.ndarray]:
        """The step's optimum for cost vector ``q`` and bounds ``l``, ``u`` (the OSQP form's
        vectors): (z, the inequality rows' multipliers, > 0 at an upper bound, < 0 at a
        lower), or (None, zeros) when DAQP finds none (its exit flag below 1)."""
        z_p = self.A_eq_pinv @ l[: self.n_eq]
        Gz = self.G @ z_p
        f = self.PN.T @ z_p + self.N.T @ q
        bu = np.minimum(u[self.n_eq:] - Gz, _BIG)
        bl = np.maximum(l[self.n_eq:] - Gz, -_BIG)
        self.model.update(f=f, bupper=bu, blower=bl)
        w, _, flag, info = self.model.solve()
        if flag < 1:
            return None, np.zeros(len(bu))
        return z_p + self.N @ np.asarray(w), np.asarray(info["lam"], dtype=float)
