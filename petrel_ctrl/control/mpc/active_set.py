"""The MPC's exact-optimum shortcuts, beside OSQP: the QP's optimum with its inequalities
dropped (affine in the step's data, from one KKT factorisation made when the QP is built),
and the active-set iteration that finds the exact optimum from it when a few bounds are
active (:class:`petrel_ctrl.control.mpc.LinearMPC` tries both before OSQP).

Variables as the QP's: z = [x_0..x_N, u_0..u_{N-1}, slacks], scaled deviations.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg

__all__ = ["UnconstrainedMaps", "unconstrained_maps", "unconstrained_optimum", "active_set", "kkt_matrix",
           "solve_kkt", "ACTIVE_SET_ITERATIONS", "ACTIVE_SET_TOL"]

#: the active-set iterations before it leaves the step to OSQP, and its round-off allowance
#: in the scaled variables
ACTIVE_SET_ITERATIONS = 24
ACTIVE_SET_TOL = 1e-9


@dataclass(frozen=True, eq=False)
class UnconstrainedMaps:
    """Affine maps of the QP without its inequalities (slacks at zero), built once.

    ``z0 + Zq p_q + Zb p_b`` is its optimum over x and u (``p_q`` = (x_s, u_s, u_prev) of
    the cost, ``p_b`` = (x0, u_prev, d) of the equalities), ``c0 + Cq p_q + Cb p_b`` that
    optimum's inequality rows; imposing rows W of G (the input, rate and output rows) at
    their bounds with multipliers lam moves the optimum by -T[:, W] lam and the rows by
    -S[:, W] lam (T = K^-1 G' on z, S = G T).  ``twins``: the first stage's input and rate
    rows of each input (the same row of G against two bounds); ``soft``: the rows with a
    slack; ``slack_of``: each output row's slack variable.  Never written to after
    building (shared by copies of the QP)."""

    n0: int
    n_eq: int
    n_g: int
    z0: np.ndarray
    Zq: np.ndarray
    Zb: np.ndarray
    c0: np.ndarray
    Cq: np.ndarray
    Cb: np.ndarray
    T: np.ndarray
    S: np.ndarray
    S_diag: np.ndarray
    twins: np.ndarray
    twin_of: dict[int, int]
    soft: np.ndarray
    slack_of: np.ndarray

    def rows(self, p_q: np.ndarray, p_b: np.ndarray) -> np.ndarray:
        """The unconstrained optimum's inequality rows."""
        return self.c0 + self.Cq @ p_q + self.Cb @ p_b

    def z(self, p_q: np.ndarray, p_b: np.ndarray, nz: int) -> np.ndarray:
        """The unconstrained optimum as a full QP variable (slacks at zero), shape (nz,)."""
        out = np.zeros(nz)
        out[: self.n0] = self.z0 + self.Zq @ p_q + self.Zb @ p_b
        return out


def kkt_matrix(H: sp.spmatrix, Acon: sp.spmatrix, n0: int, n_eq: int) -> sp.csc_matrix:
    """KKT matrix [[H, A_eq'], [A_eq, 0]] of the QP with its inequalities dropped and the
    slacks at zero (sparse), over z = [x_0..x_N, u_0..u_{N-1}] and the equalities'
    multipliers."""
    return sp.csc_matrix(sp.bmat([[H[:n0, :n0], Acon[:n_eq, :n0].T], [Acon[:n_eq, :n0], None]]))


def unconstrained_maps(H: sp.spmatrix, Acon: sp.spmatrix, *, N: int, nx: int, nu: int, nc: int, n_eq: int,
                       q0: np.ndarray, Mq: np.ndarray, l0: np.ndarray, Ml: np.ndarray,
                       hard_bounds: bool) -> UnconstrainedMaps:
    """The maps of :class:`UnconstrainedMaps` for a QP (its cost and constraint matrices,
    horizon and sizes, and the affine maps of q and l), from one sparse LU of its KKT
    matrix."""
    n0 = (N + 1) * nx + N * nu
    K = kkt_matrix(H, Acon, n0, n_eq)
    # the input, rate and output rows (not the slacks' own s >= 0), over x and u
    n_g = 2 * N * nu + 2 * N * nc
    G = Acon[n_eq: n_eq + n_g, :n0]
    # right-hand sides: -q (x and u parts) and the equalities' b, both affine; and G'
    rhs_q = np.vstack([-np.column_stack([q0[:n0], Mq[:n0]]), np.zeros((n_eq, 1 + Mq.shape[1]))])
    rhs_b = np.vstack([np.zeros((n0, 1 + Ml.shape[1])), np.column_stack([l0[:n_eq], Ml[:n_eq]])])
    rhs_g = np.vstack([G.T.toarray(), np.zeros((n_eq, n_g))])
    # K is ~1 % dense (1022 x 1022 at horizon 40): a sparse LU takes ~10 ms on one core,
    # where the dense symmetric solve took 0.1-0.2 s quiet and 6-15 s when its
    # multithreaded BLAS competed for the two cores with other processes.
    sol = solve_kkt(K, np.hstack([rhs_q, rhs_b, rhs_g]))[:n0]
    kq, kb = 1 + Mq.shape[1], 1 + Ml.shape[1]
    z0 = sol[:, 0] + sol[:, kq]
    Zq, Zb = sol[:, 1:kq], sol[:, kq + 1: kq + kb]
    A_in = Acon[n_eq:, :n0]
    T = sol[:, kq + kb:]
    S = np.asarray(G @ T)
    twins = np.c_[np.arange(nu), N * nu + np.arange(nu)]
    soft = np.zeros(n_g, dtype=bool)
    soft[2 * N * nu:] = not hard_bounds
    # each output row's slack variable (the lower and the upper row of a stage share it)
    slack_of = np.zeros(n_g, dtype=int)
    slack_of[2 * N * nu:] = (N + 1) * nx + N * nu + np.tile(np.arange(N * nc), 2)
    return UnconstrainedMaps(n0, n_eq, n_g, z0, Zq, Zb, A_in @ z0, A_in @ Zq, A_in @ Zb, T, S, np.diag(S).copy(),
                             twins, {int(i): int(j) for a, b in twins for i, j in ((a, b), (b, a))}, soft, slack_of)


def unconstrained_optimum(maps: UnconstrainedMaps, p_q: np.ndarray, p_b: np.ndarray, l: np.ndarray,
                          u: np.ndarray, nz: int) -> np.ndarray | None:
    """The QP's exact optimum when no inequality is active, else None.

    With the slacks at zero the QP without its inequalities is the dynamics-constrained
    LQR problem, whose optimum is affine in the step's data.  If that point meets every
    input, rate and output bound it is the QP's optimum (KKT: the inequality multipliers
    are zero, those of s >= 0 equal rho_slack > 0) to round-off, and OSQP is not needed;
    most steps of steady cruise are such.  The check is strict (no tolerance).
    """
    c = maps.rows(p_q, p_b)
    if not ((c >= l[maps.n_eq:]).all() and (c <= u[maps.n_eq:]).all()):
        return None
    return maps.z(p_q, p_b, nz)


def active_set(maps: UnconstrainedMaps, p_q: np.ndarray, p_b: np.ndarray, l: np.ndarray, u: np.ndarray,
               guess: np.ndarray, rho: float, slack_unit: float, nz: int) -> tuple[np.ndarray, np.ndarray] | None:
    """The QP's exact optimum, found by an active-set iteration from ``guess`` (over the
    input, rate and output rows: +-1 held at the upper/lower bound, +-2 an output row
    past it on a slack, 0 free); (z, the final sides) or None when it does not converge
    in a few iterations (then OSQP).

    Each iteration imposes the rows of the working set W: with the unconstrained
    optimum's rows c_u, every row moves to c = c_u - S_:W lam (S = G K^-1 G', built
    once), and a row held at its bound b has c = b; one on its slack has
    c = b + (lam - sign rho)/2 (the slack s = (|lam| - rho)/2 of the cost s^2 + rho s),
    so (S_WW + D/2) lam = c_u,W - b_W + D sign rho/2 with D marking the slack rows.
    Rows whose multipliers are wrong change: those of the wrong sign leave W, soft rows
    held with |lam| > rho go onto their slacks, and the one on its slack furthest under
    rho comes back to its bound; when none is wrong, the row furthest past a bound
    joins W (one at a time: the output rows of consecutive stages are nearly parallel,
    and holding them together is ill-conditioned; except soft rows that would need a
    slack, which join on it together).  When neither happens the point
    meets the KKT conditions of the QP, whose strictly convex objective makes it the
    unique optimum.  The tests allow 1e-9 in the scaled variables, round-off against
    OSQP's 3e-6 tolerances.
    """
    n_eq, n_g, tol = maps.n_eq, maps.n_g, ACTIVE_SET_TOL
    c_u = maps.rows(p_q, p_b)[:n_g]
    lo, hi = l[n_eq: n_eq + n_g], u[n_eq: n_eq + n_g]
    side = _start_sides(maps, guess, lo, hi)
    for _ in range(ACTIVE_SET_ITERATIONS):
        idx = np.flatnonzero(side)
        sw = side[idx]
        sgn = np.sign(sw)
        b_w = np.where(sw > 0, hi[idx], lo[idx])
        on_slack = np.abs(sw) == 2
        if idx.size:
            S_ww = maps.S[np.ix_(idx, idx)] + np.diag(0.5 * on_slack)
            try:
                lam = np.linalg.solve(S_ww, c_u[idx] - b_w + 0.5 * rho * sgn * on_slack)
            except np.linalg.LinAlgError:
                return None
            c = c_u - maps.S[:, idx] @ lam
            if not np.isfinite(c).all():
                return None
            mu = sgn * lam  # >= 0 held; >= rho on a slack, <= rho held on a soft row
            # rows pulled the wrong way leave together, soft rows held past rho go
            # onto their slacks together (both keep the system well conditioned);
            # slack rows under rho come back to their bounds one at a time
            leave = mu < -tol
            if leave.any():
                side[idx[leave]] = 0
                continue
            onto = maps.soft[idx] & ~on_slack & (mu > rho + tol)
            if onto.any():
                side[idx[onto]] = 2 * sgn[onto]
                continue
            back = np.where(on_slack, rho - mu, -np.inf)
            k = int(np.argmax(back))
            if back[k] > tol:
                side[idx[k]] = sgn[k]
                continue
        else:
            lam, c, mu = np.zeros(0), c_u, np.zeros(0)
        if _join(maps, side, c, lo, hi, idx, rho, tol):
            continue
        if (np.abs(c[idx] - b_w - 0.5 * sgn * on_slack * (mu - rho)) > tol).any():
            return None  # an ill-conditioned S_WW: leave it to OSQP
        z = maps.z(p_q, p_b, nz)
        z[: maps.n0] -= maps.T[:, idx] @ lam
        # the slacks (true units s = (|lam| - rho)/2, carried as s / slack_unit)
        z[maps.slack_of[idx[on_slack]]] = 0.5 * (mu[on_slack] - rho) / slack_unit
        return z, side
    return None


def _start_sides(maps: UnconstrainedMaps, guess: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """The guess, kept only where its row has that bound (and a slack for +-2), and not
    for both of a twin pair (int8)."""
    side = np.where((guess > 0) & np.isfinite(hi), guess, np.where((guess < 0) & np.isfinite(lo), guess, 0))
    side = np.where(maps.soft, side, np.clip(side, -1, 1)).astype(np.int8)
    tw = maps.twins
    side[tw[(side[tw[:, 0]] != 0) & (side[tw[:, 1]] != 0), 1]] = 0
    return side


def _join(maps: UnconstrainedMaps, side: np.ndarray, c: np.ndarray, lo: np.ndarray, hi: np.ndarray,
          idx: np.ndarray, rho: float, tol: float) -> bool:
    """The row furthest past a bound joins the working set ``side`` (changed in place);
    False when none is past its bound by more than ``tol``."""
    past = np.maximum(c - hi, lo - c)
    past[idx] = 0.0
    j = int(np.argmax(past))
    if past[j] > tol:
        # a soft row that, held alone, would need a multiplier over rho goes onto
        # its slack at once, and with it every other such row: their system is
        # S_WW + I/2, well conditioned however parallel the rows (a recovery from
        # far past a bound has one a stage)
        slack_rows = maps.soft & (past > tol) & (past > rho * maps.S_diag)
        if slack_rows[j]:
            side[slack_rows] = np.where(c[slack_rows] > hi[slack_rows], 2, -2)
            return True
        twin = maps.twin_of.get(j)
        if twin is not None and side[twin] != 0:
            # u_0 past both its bound and its rate: the tighter row is the one past
            side[twin] = 0
        side[j] = 1 if c[j] > hi[j] else -1
        return True
    return False


def solve_kkt(K: sp.csc_matrix, rhs: np.ndarray) -> np.ndarray:
    """Solve K X = rhs for the sparse symmetric indefinite KKT matrix (sparse LU)."""
    return scipy.sparse.linalg.splu(sp.csc_matrix(K)).solve(rhs)
