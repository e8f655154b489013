"""Reference optima of an MPC's QP (min 1/2 z'Pz + q'z, l <= Az <= u) from the two solvers
the tests hold the controller's own step against: OSQP, cold, at 1e-9 and polished, and
Clarabel, an interior-point solver (a second method, not OSQP again)."""

from __future__ import annotations

import clarabel
import numpy as np
import osqp
import scipy.sparse as sp


def clarabel_qp(P, q, A, l, u):
    """Clarabel's optimum at 1e-10 (equality rows where l == u, the others as two inequalities)."""
    eq = np.isclose(l, u)
    fu, fl = (~eq) & np.isfinite(u), (~eq) & np.isfinite(l)
    Acl = sp.vstack([A[eq], A[fu], -A[fl]]).tocsc()
    b = np.r_[l[eq], u[fu], -l[fl]]
    cones = [clarabel.ZeroConeT(int(eq.sum())), clarabel.NonnegativeConeT(int(fu.sum() + fl.sum()))]
    s = clarabel.DefaultSettings()
    s.verbose = False
    s.tol_gap_abs = s.tol_gap_rel = s.tol_feas = 1e-10
    sol = clarabel.DefaultSolver(sp.triu(P).tocsc(), q, Acl, b, cones, s).solve()
    assert str(sol.status) == "Solved"
    return np.array(sol.x)


def tight_qp(P, q, A, l, u):
    """The QP's optimum to round-off: OSQP at 1e-9, polished (the polish solves the KKT system
    of the active set it found); where OSQP stops short of that (``solved inaccurate`` or an
    unpolished result on a badly conditioned QP), Clarabel's."""
    s = osqp.OSQP()
    s.setup(P, q, A, l, u, eps_abs=1e-9, eps_rel=1e-9, polishing=True, max_iter=400000, verbose=False)
    res = s.solve(raise_error=False)
    if res.info.status == "solved" and res.info.status_polish == 1:
        return np.array(res.x)
    return clarabel_qp(sp.csc_matrix(P), np.asarray(q), sp.csr_matrix(A), np.asarray(l), np.asarray(u))
