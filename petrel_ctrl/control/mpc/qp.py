"""The MPC's quadratic programme, built once with a fixed sparsity and solved by OSQP
each step (the only module importing osqp), after the exact-optimum shortcuts of
:mod:`.active_set`; what a step comes to is :mod:`.status`'s.  See
:mod:`petrel_ctrl.control.mpc` for the formulation.
"""

from __future__ import annotations

import copy
import time
from dataclasses import dataclass, field

import numpy as np
import osqp
import scipy.sparse as sp

from ...errors import InputError
from .active_set import active_set, kkt_matrix, unconstrained_maps, unconstrained_optimum
from .dense_qp import CondensedQP
from .model import MPCModel, MPCWeights, augmented_lqr
from .settings import OSQP_SETTINGS, SLACK_UNIT, OSQPSettings
from .status import SolveResult, SolveStatus, status_of

__all__ = ["LinearMPC"]


# how near its bound (relative) a row of an OSQP solution counts as held there, for the
# next step's guess: OSQP's 3e-6 tolerances, with a margin
_GUESS_TOL = 1e-5


def _stage_shift(blocks: tuple[tuple[int, int], ...]) -> np.ndarray:
    """Gather indices that move each consecutive block of (stages, size) entries one stage
    on, its last stage repeated."""
    out, o = [], 0
    for n_steps, size in blocks:
        idx = o + np.arange(n_steps * size).reshape(n_steps, size)
        out.append(np.vstack([idx[1:], idx[-1:]]).ravel())
        o += n_steps * size
    return np.concatenate(out)


@dataclass
class LinearMPC:
    """The QP of one MPC model, built once; :meth:`solve` updates vectors and solves."""

    model: MPCModel
    weights: MPCWeights = field(default_factory=MPCWeights)
    settings: OSQPSettings = OSQP_SETTINGS
    #: output bounds as hard constraints (slacks fixed at 0): a diagnostic, the QP can then
    #: be infeasible
    hard_bounds: bool = False
    #: try the QP's unconstrained optimum first (see :meth:`_unconstrained`); False: OSQP
    #: every step
    shortcut: bool = True
    #: the QP's slack variables are s / slack_unit (see SLACK_UNIT)
    slack_unit: float = SLACK_UNIT
    #: when the unconstrained optimum breaks a bound, look for the exact optimum by a few
    #: active-set iterations (see :meth:`_active_set`) before OSQP; needs ``shortcut``
    active_set: bool = True
    #: the QP solver of the steps the unconstrained optimum leaves: 'osqp' (after the
    #: active-set iteration), or 'daqp' (instead of it: the QP condensed on its dynamics'
    #: null space, :mod:`.dense_qp`; OSQP still where DAQP finds nothing)
    backend: str = "osqp"

    def __post_init__(self) -> None:
        self.settings = OSQPSettings.of(self.settings)
        m, w = self.model, self.weights
        N = w.horizon
        nx, nu = m.B.shape
        nc = m.C_c.shape[0]
        if len(w.q_y) != m.C_y.shape[0] or len(w.r_du) != nu or len(w.r_u) != nu:
            raise InputError(f"MPC weights: q_y needs {m.C_y.shape[0]} values, r_du and r_u {nu}")
        self.N, self.nx, self.nu, self.nc = N, nx, nu, nc
        self.nd = m.E.shape[1]
        self.nz = (N + 1) * nx + N * nu + N * nc
        _, _, Q_xi, Rd, P = augmented_lqr(m, w)
        self.P_term = P
        Qx, Ru = Q_xi[:nx, :nx], Q_xi[nx:, nx:]
        self.Qx, self.Ru, self.Rd = Qx, Ru, Rd
        ix = lambda k: slice(k * nx, (k + 1) * nx)  # noqa: E731
        iu = lambda k: slice((N + 1) * nx + k * nu, (N + 1) * nx + (k + 1) * nu)  # noqa: E731
        isl = lambda k: slice((N + 1) * nx + N * nu + (k - 1) * nc, (N + 1) * nx + N * nu + k * nc)  # noqa: E731
        self._ix, self._iu, self._is = ix, iu, isl
        self.H = self._cost_matrix(P)
        self.Acon = self._constraint_matrix()
        self._n_eq = (N + 1) * nx
        self._affine_maps()
        # target calculation: least squares of [[A - I, B], [C_y, 0]] [x_s; u_s] = [-E d; r]
        self._target_pinv = np.linalg.pinv(np.block([[m.A - np.eye(nx), m.B],
                                                     [m.C_y, np.zeros((m.C_y.shape[0], nu))]]))
        self.prob = osqp.OSQP()
        self.prob.setup(self.H, self._q0, self.Acon, self._l0, self._u0, **self.settings)
        self.last_z: np.ndarray | None = None
        #: the duals of the last OSQP solve, None when the last plan was not OSQP's
        self.last_y: np.ndarray | None = None
        self._build_unconstrained()
        self._u_all = slice((N + 1) * nx, (N + 1) * nx + N * nu)
        self._shift_perm = self._warm_start_permutation()
        self._dual_shift_perm = self._dual_warm_start_permutation()
        # the inequality rows' shift (each row a stage on), for the active-set guess
        self._side_shift = self._dual_shift_perm[self._n_eq: self._n_eq + self.maps.n_g] - self._n_eq
        #: the last plan's active bounds, over the input, rate and output rows: +1 at an
        #: upper bound, -1 at a lower, 0 free (the next step's active-set guess, shifted)
        self.last_side = np.zeros(self.maps.n_g, dtype=np.int8)
        self._dense: CondensedQP | None = None  # the 'daqp' backend's workspace
        self.use_backend(self.backend)

    # assembly -----------------------------------------------------------------------------
    def _cost_matrix(self, P: np.ndarray) -> sp.csc_matrix:
        """The QP's Hessian: stage costs on x and u, the rate cost on du, the terminal P.

        Assembled dense, then compressed (keeps the nonzeros only): at ~800 variables the
        dense array is 5 MB and its block writes are a twentieth of the time a sparse LIL
        matrix took (its per-block __setitem__ was half of an MPC's build)."""
        N, nx, nc = self.N, self.nx, self.nc
        ix, iu, isl = self._ix, self._iu, self._is
        Qx, Ru, Rd = self.Qx, self.Ru, self.Rd
        H = np.zeros((self.nz, self.nz))
        for k in range(N):
            H[ix(k), ix(k)] = Qx
            if k >= 1:
                H[iu(k - 1), iu(k - 1)] += Ru
            # du_k = u_k - u_{k-1}
            H[iu(k), iu(k)] += Rd
            if k >= 1:
                H[iu(k - 1), iu(k - 1)] += Rd
                H[iu(k - 1), iu(k)] = -Rd
                H[iu(k), iu(k - 1)] = -Rd
        H[ix(N), ix(N)] = P[:nx, :nx]
        H[iu(N - 1), iu(N - 1)] += P[nx:, nx:]
        H[ix(N), iu(N - 1)] = P[:nx, nx:]
        H[iu(N - 1), ix(N)] = P[nx:, :nx]
        for k in range(1, N + 1):
            H[isl(k), isl(k)] = self.slack_unit**2 * np.eye(nc)
        return sp.csc_matrix(2 * H)

    def _constraint_matrix(self) -> sp.csc_matrix:
        """Dynamics (equalities), input bounds, rate bounds, soft outputs, slacks >= 0
        (assembled dense, as :meth:`_cost_matrix`)."""
        m, N, nx, nu, nc = self.model, self.N, self.nx, self.nu, self.nc
        ix, iu, isl = self._ix, self._iu, self._is
        Aeq = np.zeros(((N + 1) * nx, self.nz))
        Aeq[ix(0), ix(0)] = np.eye(nx)
        for k in range(N):
            Aeq[slice((k + 1) * nx, (k + 2) * nx), ix(k + 1)] = np.eye(nx)
            Aeq[slice((k + 1) * nx, (k + 2) * nx), ix(k)] = -m.A
            Aeq[slice((k + 1) * nx, (k + 2) * nx), iu(k)] = -m.B
        Ain = np.zeros((N * nu, self.nz))
        Arate = np.zeros((N * nu, self.nz))
        for k in range(N):
            Ain[slice(k * nu, (k + 1) * nu), iu(k)] = np.eye(nu)
            Arate[slice(k * nu, (k + 1) * nu), iu(k)] = np.eye(nu)
            if k >= 1:
                Arate[slice(k * nu, (k + 1) * nu), iu(k - 1)] = -np.eye(nu)
        Alo = np.zeros((N * nc, self.nz))
        Ahi = np.zeros((N * nc, self.nz))
        Asl = np.zeros((N * nc, self.nz))
        for k in range(1, N + 1):
            r = slice((k - 1) * nc, k * nc)
            Alo[r, ix(k)] = m.C_c
            Alo[r, isl(k)] = self.slack_unit * np.eye(nc)
            Ahi[r, ix(k)] = m.C_c
            Ahi[r, isl(k)] = -self.slack_unit * np.eye(nc)
            Asl[r, isl(k)] = self.slack_unit * np.eye(nc)
        return sp.csc_matrix(np.vstack([Aeq, Ain, Arate, Alo, Ahi, Asl]))

    def _affine_maps(self) -> None:
        """q, l and u as affine maps of (x_s, u_s, u_prev) and (x_0, u_prev, d).

        They are taken once from the loop-built vectors on basis vectors, so each step is a
        few matrix-vector products.
        """
        nx, nu, nd = self.nx, self.nu, self.nd
        z3 = (np.zeros(nx), np.zeros(nu), np.zeros(nu))
        self._q0 = self._linear(*z3)
        self._Mq = np.column_stack(
            [self._linear(*(e[:nx], e[nx:nx + nu], e[nx + nu:])) - self._q0 for e in np.eye(nx + 2 * nu)])
        l0, u0 = self._bounds(np.zeros(nx), np.zeros(nu), np.zeros(nd))
        cols_l, cols_u = [], []
        fin_l, fin_u = np.isfinite(l0), np.isfinite(u0)
        for e in np.eye(nx + nu + nd):
            le, ue = self._bounds(e[:nx], e[nx:nx + nu], e[nx + nu:])
            dl, du = np.zeros_like(l0), np.zeros_like(u0)
            dl[fin_l], du[fin_u] = le[fin_l] - l0[fin_l], ue[fin_u] - u0[fin_u]  # infinite rows stay
            cols_l.append(dl)
            cols_u.append(du)
        self._l0, self._u0 = l0, u0
        self._Ml, self._Mu = np.column_stack(cols_l), np.column_stack(cols_u)

    def _warm_start_permutation(self) -> np.ndarray:
        """Each block of the previous solution (states, inputs, slacks) one step on, its
        last step repeated; one gather per step."""
        return _stage_shift(((self.N + 1, self.nx), (self.N, self.nu), (self.N, self.nc)))

    def _dual_warm_start_permutation(self) -> np.ndarray:
        """The constraints' multipliers one step on, as :meth:`_warm_start_permutation` does
        for the variables: each row block (initial state and dynamics, input bounds, rate
        bounds, soft lower and upper outputs, slacks) shifted by a stage, its last repeated.
        The initial state's multiplier becomes the first dynamics row's (the costate one
        step on)."""
        N, nx, nu, nc = self.N, self.nx, self.nu, self.nc
        return _stage_shift(((N + 1, nx), (N, nu), (N, nu), (N, nc), (N, nc), (N, nc)))

    # vectors ------------------------------------------------------------------------------
    def _linear(self, x_s: np.ndarray, u_s: np.ndarray, u_prev: np.ndarray) -> np.ndarray:
        N = self.N
        q = np.zeros(self.nz)
        for k in range(N):
            q[self._ix(k)] = -2 * self.Qx @ x_s
            if k >= 1:
                q[self._iu(k - 1)] += -2 * self.Ru @ u_s
        q[self._iu(0)] += -2 * self.Rd @ u_prev
        t = -2 * self.P_term @ np.r_[x_s, u_s]
        q[self._ix(N)] += t[: self.nx]
        q[self._iu(N - 1)] += t[self.nx:]
        for k in range(1, N + 1):
            q[self._is(k)] = self.weights.rho_slack * self.slack_unit
        return q

    def _bounds(self, x0: np.ndarray, u_prev: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        N, nu, nc, m = self.N, self.nu, self.nc, self.model
        beq = np.r_[x0, np.tile(m.E @ d, N)]
        lin, uin = np.tile(m.u_lo, N), np.tile(m.u_hi, N)
        lr, ur = np.tile(-m.du_max, N), np.tile(m.du_max, N)
        lr[:nu] += u_prev
        ur[:nu] += u_prev
        inf = np.full(N * nc, np.inf)
        l = np.r_[beq, lin, lr, np.tile(m.y_lo, N), -inf, np.zeros(N * nc)]
        u = np.r_[beq, uin, ur, inf, np.tile(m.y_hi, N), np.zeros(N * nc) if self.hard_bounds else inf]
        return l, u

    def target(self, d: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Steady state (x_s, u_s) with C_y x_s = r under the disturbance d (least squares)."""
        sol = self._target_pinv @ np.concatenate((-self.model.E @ d, r))
        return sol[: self.nx], sol[self.nx:]

    def solve(self, x0: np.ndarray, u_prev: np.ndarray, d: np.ndarray, r: np.ndarray,
              y_shift: np.ndarray | None = None) -> SolveResult:
        """Update the vectors, warm-start, solve (scaled deviations: state x0, last input
        u_prev, disturbances d, tracked references r).  ``y_shift`` (nc,): how far the
        constrained outputs' deviation origin has moved from the model's trim [their units]
        (a glide's depth moving with the dive); the output bounds move the other way.  Only
        OSQP's ``solved`` (or the exact unconstrained optimum) gives a plan; anything else
        comes back with ``plan = None`` and the status that says why."""
        # (the arrays' own .all(): np.all's dispatch was 4 us a call, 7 calls a step)
        if not (np.isfinite(x0).all() and np.isfinite(u_prev).all() and np.isfinite(d).all()
                and np.isfinite(r).all() and (y_shift is None or np.isfinite(y_shift).all())):
            return SolveResult(SolveStatus.NON_FINITE_DATA, None, 0, 0.0, "none")
        t0 = time.perf_counter()
        p_q, p_b = self._data(x0, u_prev, d, r)
        l, u = self._bound_vectors(p_b, y_shift)
        if self.shortcut:
            z = self._unconstrained(p_q, p_b, l, u)
            if z is not None:
                self.last_z, self.last_y = z, None
                self.last_side[:] = 0
                return SolveResult(SolveStatus.SOLVED, z[self._u_all].reshape(self.N, self.nu), 0,
                                   time.perf_counter() - t0, "unconstrained")
            found = None
            # with DAQP the active set is not tried: measured (bench_mpc.py, horizon 40) DAQP
            # alone gives p99 1.0 ms, max 3.6 ms; six active-set iterations first, p99 1.8 ms,
            # max 4.8 ms (the glide sawtooth's wall time then 4.1 s against 5.0 s)
            if self.active_set and self.backend != "daqp":
                guess = self.last_side[self._side_shift]
                found = self._active_set(p_q, p_b, l, u, guess)
                if found is None and guess.any():
                    # a guess far off (a bound left for the opposite one) can take longer
                    # to unlearn than to start afresh from the rows the optimum breaks
                    found = self._active_set(p_q, p_b, l, u, np.zeros_like(guess))
            if found is not None:
                z, self.last_side = found
                self.last_z, self.last_y = z, None
                return SolveResult(SolveStatus.SOLVED, z[self._u_all].reshape(self.N, self.nu), 0,
                                   time.perf_counter() - t0, "active set", max_slack=self._max_slack(z))
        q = self._q0 + self._Mq @ p_q
        if self.backend == "daqp":
            got = self._dense_solve(q, l, u, t0)
            if got is not None:
                return got
        self.prob.update(q=q, l=l, u=u)
        if self.last_z is not None:
            # primal and dual shifted a step: the duals cut the ADMM iterations by 12 % on
            # the campaign's constrained steps (see OSQP_SETTINGS).  After an unconstrained
            # plan no inequality is active: their multipliers start at 0, and the
            # dynamics' with them
            y = self.last_y[self._dual_shift_perm] if self.last_y is not None else np.zeros(self.Acon.shape[0])
            self.prob.warm_start(x=self._shifted(self.last_z), y=y)
        res = self.prob.solve(raise_error=False)
        dt = time.perf_counter() - t0
        status = status_of(res.info.status)
        if status is not SolveStatus.SOLVED or res.x is None or not np.all(np.isfinite(res.x)):
            return SolveResult(status if status is not SolveStatus.SOLVED else SolveStatus.OTHER, None,
                               int(res.info.iter), dt, "osqp", res.info.status)
        self.last_z, self.last_y = np.array(res.x), np.array(res.y)
        self._guess_from(self.last_y[self._n_eq: self._n_eq + self.maps.n_g], l, u)
        plan = self.last_z[self._u_all].reshape(self.N, self.nu)
        return SolveResult(status, plan, int(res.info.iter), dt, "osqp", res.info.status, self._max_slack(self.last_z))

    def _guess_from(self, yg: np.ndarray, l: np.ndarray, u: np.ndarray) -> None:
        """The rows a solver holds at a bound (multipliers ``yg`` of the inequality rows,
        > 0 at the upper bound): the next step's active-set guess."""
        g = self.Acon[self._n_eq: self._n_eq + self.maps.n_g] @ self.last_z
        near = _GUESS_TOL * (1.0 + np.abs(g))
        side = np.where((yg > 0) & (g >= u[self._n_eq: self._n_eq + self.maps.n_g] - near), 1,
                        np.where((yg < 0) & (g <= l[self._n_eq: self._n_eq + self.maps.n_g] + near), -1, 0))
        on_slack = self.maps.soft & (self.last_z[self.maps.slack_of] * self.slack_unit > _GUESS_TOL)
        self.last_side = np.where(on_slack & (side != 0), 2 * side, side).astype(np.int8)

    def use_backend(self, backend: str) -> None:
        """Solve the steps the shortcuts leave with ``backend`` ('osqp' or 'daqp'; the
        latter's condensed QP is built now, ~0.2 s at horizon 40, not in a step)."""
        if backend not in ("osqp", "daqp"):
            raise InputError(f"LinearMPC backend = {backend!r}: expected 'osqp' or 'daqp'")
        self.backend = backend
        if backend == "daqp" and self._dense is None:
            self._dense = CondensedQP(self.H, self.Acon, self._n_eq)

    def _dense_solve(self, q: np.ndarray, l: np.ndarray, u: np.ndarray, t0: float) -> SolveResult | None:
        """The step by DAQP on the condensed QP, or None (then OSQP)."""
        assert self._dense is not None
        z, lam = self._dense.solve(q, l, u)
        if z is None or not np.isfinite(z).all():
            return None
        self.last_z, self.last_y = z, None  # OSQP's next warm start: no duals of the dynamics
        self._guess_from(lam[: self.maps.n_g], l, u)
        return SolveResult(SolveStatus.SOLVED, z[self._u_all].reshape(self.N, self.nu), 0,
                           time.perf_counter() - t0, "daqp", "solved", self._max_slack(z))

    def _max_slack(self, z: np.ndarray) -> float:
        """The largest planned soft-bound violation [rad of pitch, m of depth] (0 when the
        bounds hold; > 0 when they cannot, or when the exact penalty is not)."""
        return float(max(0.0, np.max(z[self._u_all.stop:], initial=0.0)) * self.slack_unit)

    def fresh(self) -> LinearMPC:
        """This QP as just built: the same matrices (shared, never written to), a new OSQP
        solver set up on them and no warm start.  It solves exactly as a new ``LinearMPC``
        of the same model, weights and options does, without the ~50 ms of building its
        matrices and unconstrained maps again (a campaign flies thousands of runs on one
        design)."""
        new = copy.copy(self)
        new.prob = osqp.OSQP()
        new.prob.setup(self.H, self._q0, self.Acon, self._l0, self._u0, **self.settings)
        new.last_z = new.last_y = None
        new.last_side = np.zeros(self.maps.n_g, dtype=np.int8)
        new._dense = None if self._dense is None else self._dense.fresh()
        return new

    def _build_unconstrained(self) -> None:
        """The exact-optimum shortcuts' maps (:func:`~petrel_ctrl.control.mpc.active_set.unconstrained_maps`)."""
        self.maps = unconstrained_maps(self.H, self.Acon, N=self.N, nx=self.nx, nu=self.nu, nc=self.nc,
                                       n_eq=self._n_eq, q0=self._q0, Mq=self._Mq, l0=self._l0, Ml=self._Ml,
                                       hard_bounds=self.hard_bounds)

    def kkt_matrix(self) -> sp.csc_matrix:
        """KKT matrix of the QP with its inequalities dropped and the slacks at zero
        (:func:`~petrel_ctrl.control.mpc.active_set.kkt_matrix`)."""
        return kkt_matrix(self.H, self.Acon, self.maps.n0, self._n_eq)

    def _unconstrained(self, p_q: np.ndarray, p_b: np.ndarray, l: np.ndarray, u: np.ndarray) -> np.ndarray | None:
        """The QP's exact optimum when no inequality is active, else None
        (:func:`~petrel_ctrl.control.mpc.active_set.unconstrained_optimum`)."""
        return unconstrained_optimum(self.maps, p_q, p_b, l, u, self.nz)

    def _z_unconstrained(self, p_q: np.ndarray, p_b: np.ndarray) -> np.ndarray:
        return self.maps.z(p_q, p_b, self.nz)

    def _active_set(self, p_q: np.ndarray, p_b: np.ndarray, l: np.ndarray, u: np.ndarray,
                    guess: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """The exact optimum by the active-set iteration from ``guess``, or None
        (:func:`~petrel_ctrl.control.mpc.active_set.active_set`)."""
        return active_set(self.maps, p_q, p_b, l, u, guess, self.weights.rho_slack, self.slack_unit, self.nz)

    def unconstrained_first_input(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The first input's rows of the unconstrained optimum's affine map: (u0_0, G_q,
        G_b) with u_0 = u0_0 + G_q (x_s, u_s, u_prev) + G_b (x0, u_prev, d) (scaled)."""
        iu0 = slice((self.N + 1) * self.nx, (self.N + 1) * self.nx + self.nu)
        return self.maps.z0[iu0], self.maps.Zq[iu0], self.maps.Zb[iu0]

    @property
    def target_map(self) -> np.ndarray:
        """The target calculation's least-squares map: [x_s; u_s] = target_map [-E d; r]."""
        return self._target_pinv

    def _shifted(self, z: np.ndarray) -> np.ndarray:
        """The previous solution one step on (each block's last step repeated)."""
        return z[self._shift_perm]

    def _data(self, x0: np.ndarray, u_prev: np.ndarray, d: np.ndarray,
              r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The step's data as the QP uses it: (x_s, u_s, u_prev) for the cost, (x0, u_prev, d)
        for the bounds."""
        x_s, u_s = self.target(d, r)
        return np.concatenate((x_s, u_s, u_prev)), np.concatenate((x0, u_prev, d))

    def _bound_vectors(self, p_b: np.ndarray, y_shift: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(l, u) of the step's QP, from the precomputed affine maps; the output bounds less
        ``y_shift`` (see :meth:`solve`)."""
        l, u = self._l0 + self._Ml @ p_b, self._u0 + self._Mu @ p_b
        if y_shift is not None and np.any(y_shift):
            rows = self.output_bound_rows()
            n = self.N * self.nc
            shift = np.tile(np.asarray(y_shift, dtype=float), self.N)
            l[rows.start: rows.start + n] -= shift      # lower bounds: C_c x + s >= y_lo - shift
            u[rows.start + n: rows.stop] -= shift       # upper bounds: C_c x - s <= y_hi - shift
        return l, u

    def _vectors(self, p_q: np.ndarray, p_b: np.ndarray,
                 y_shift: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, l, u) of the step's QP, from the precomputed affine maps (``y_shift``: see
        :meth:`solve`)."""
        return (self._q0 + self._Mq @ p_q, *self._bound_vectors(p_b, y_shift))

    def output_bound_rows(self) -> slice:
        """Rows of the QP's constraint matrix holding the output bounds (lower, then upper)."""
        start = self._n_eq + 2 * self.N * self.nu
        return slice(start, start + 2 * self.N * self.nc)

    def solve_full(self, x0: np.ndarray, u_prev: np.ndarray, d: np.ndarray,
                   r: np.ndarray) -> tuple[SolveStatus, np.ndarray | None, np.ndarray | None]:
        """OSQP on the step's QP, cold and without the unconstrained shortcut, polished:
        (status, primal z, dual y); for design checks (the multipliers of the bounds), not
        for the loop.  The controller's own warm start is left as it was."""
        q, l, u = self._vectors(*self._data(x0, u_prev, d, r))
        prob = osqp.OSQP()
        prob.setup(self.H, q, self.Acon, l, u, **{**self.settings, "warm_starting": False, "polishing": True,
                                                   "max_iter": 20000})
        res = prob.solve(raise_error=False)
        st = status_of(res.info.status)
        if st is not SolveStatus.SOLVED:
            return st, None, None
        return st, np.array(res.x), np.array(res.y)

    def qp_matrices(self, x0: np.ndarray, u_prev: np.ndarray, d: np.ndarray, r: np.ndarray,
                    y_shift: np.ndarray | None = None):
        """(P, q, A, l, u) of the QP :meth:`solve` gives OSQP (for checking with another solver)."""
        q, l, u = self._vectors(*self._data(x0, u_prev, d, r), y_shift)
        return self.H, q, self.Acon, l, u
