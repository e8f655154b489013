"""Linear MPC on the CasADi-linearised model, solved by OSQP (the only module importing osqp).

Model: the zero-order-hold discretisation (sample h) of the linearisation at a trim with
the first-order actuators, in deviation variables x = X - X*, u = U - U*, plus constant
disturbances d (offset-free tracking: a bias on each actuator's effect, and a depth rate):

    x+ = A x + B u + E d,   d+ = d,   y = C_y x (tracked),   y_m = C_m x (measured)

estimated by a steady-state Kalman filter.  A target calculation gives the steady state
(x_s, u_s) that puts the tracked outputs on their references under d.  The QP over
z = [x_0..x_N, u_0..u_{N-1}, s_1..s_N] is

    min  sum_{k<N} |x_k - x_s|^2_Qx + |u_{k-1} - u_s|^2_Ru + |u_k - u_{k-1}|^2_Rd
         + |[x_N; u_{N-1}] - [x_s; u_s]|^2_P + rho 1's + |s|^2
    s.t. x_0 = x_hat, x_{k+1} = A x_k + B u_k + E d_hat,
         u_min <= u_k <= u_max (Table 3 less the trim), |u_k - u_{k-1}| <= rate h,
         y_lo - s_k <= C_c x_k <= y_hi + s_k, s_k >= 0  (pitch and depth, soft;
         the QP carries s in units of _SLACK_UNIT, for ADMM's sake)

with P the solution of the discrete Riccati equation of the augmented system
xi = [x; u_prev], input du: the unconstrained MPC is the LQR of that system.  The QP is
built once (fixed sparsity); each step updates q, l and u and warm-starts from the shifted
previous solution.  Before OSQP, each step evaluates the QP's optimum without its
inequalities (affine in the step's data, from one KKT factorisation made at build time);
when that point meets every bound it is the QP's exact optimum, and OSQP is not called
(in steady cruise, most steps).  The linear penalty rho per unit of slack is exact (the soft constraints
hold whenever they can) as long as rho exceeds their multipliers, and keeps the QP always
feasible.

Solver handling: only an OSQP ``solved`` status is applied.  Any other (inaccurate,
maximum iterations, infeasible, non-finite data) is counted and logged with its step; the
controller then applies the shifted previous plan while one is left, then a safe hold (the
last applied input).  OSQP tolerances 3e-6 (absolute and relative), without polishing,
keep the applied input within 1e-3 of its range of a high-accuracy solution (tested against
Clarabel; see OSQP_SETTINGS for the measured trade-off).  The input and rate bounds then
hold to that tolerance, and the controller clips the applied input onto them exactly,
reporting the largest such clip.
"""

from __future__ import annotations

import enum
import math
import time
from dataclasses import dataclass, field

import control
import numpy as np
import osqp
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg
from threadpoolctl import threadpool_limits

from ..errors import InputError
from ..frames import heading_setpoint
from ..linearization import linearize
from ..params import Vehicle
from ..scenario import Scenario
from ..signals import CONTROL_NAMES, STATE_NAMES
from ..trim import TrimPoint, trim_cruise, trim_glide

__all__ = ["SolveStatus", "MPCWeights", "MPCModel", "LinearMPC", "MPCAutopilot", "mpc_model",
           "mpc_autopilot", "unconstrained_poles", "OSQP_SETTINGS", "OSQP_SETTINGS_GLIDE"]


class SolveStatus(enum.Enum):
    """OSQP outcomes, mapped to what the controller does with them."""

    SOLVED = "solved"
    INACCURATE = "solved inaccurate"
    MAX_ITER = "maximum iterations"
    PRIMAL_INFEASIBLE = "primal infeasible"
    DUAL_INFEASIBLE = "dual infeasible"
    NON_FINITE_DATA = "non-finite data"
    OTHER = "other"


_STATUS_MAP = {
    "solved": SolveStatus.SOLVED,
    "solved inaccurate": SolveStatus.INACCURATE,
    "maximum iterations reached": SolveStatus.MAX_ITER,
    "primal infeasible": SolveStatus.PRIMAL_INFEASIBLE,
    "primal infeasible inaccurate": SolveStatus.PRIMAL_INFEASIBLE,
    "dual infeasible": SolveStatus.DUAL_INFEASIBLE,
    "dual infeasible inaccurate": SolveStatus.DUAL_INFEASIBLE,
}

#: OSQP settings (see the module docstring for why these tolerances).
# Measured on the 1201 QPs of 120 s of the cruise depth-and-heading run (horizon 40), each
# against Clarabel at 1e-10 (largest applied-input error as a fraction of its range; median
# and mean solve; QPs not solved), with the slacks in _SLACK_UNIT:
#   OSQP's default Ruiz scaling (10 passes), polished, 3e-6: 7.2e-4, 1.54 / 4.27 ms, 2
#   the same unpolished:                                      5.0e-4, 0.82 / 3.43 ms, 1
#   1 scaling pass, unpolished, 3e-6 (these settings):        5.1e-4, 1.32 / 2.45 ms, 0
#   1 scaling pass, unpolished, 1e-5:                         1.3e-3 (over the 1e-3 target)
# The variables are already scaled to O(1) (mpc_model); more Ruiz passes slowed ADMM when
# the pitch bound is active (a 20 m depth step rides it for ~8 s): the mean, and the
# 95th percentile (6.5 against 14 ms), matter more to a closed loop than the median.
# Polishing cost ~0.7 ms a solve and bought no accuracy that the target needs.
OSQP_SETTINGS = {"eps_abs": 3e-6, "eps_rel": 3e-6, "polishing": False, "scaling": 1, "max_iter": 4000,
                 "check_termination": 5, "verbose": False, "warm_starting": True, "adaptive_rho": True}
#: The glide MPC's: OSQP's default Ruiz scaling, polished, unit slacks.  Measured on the
#: glide sawtooth: with the cruise settings (one pass, slack unit 0.2) 52 of 2401 QPs in
#: 1200 s went unsolved, 31 steps on the hold, 4.1 m past the yo band's bottom; with these,
#: 1 of 4801 in 2400 s, 2.0 m (unpolished: 10, 2.3 m).  At its 0.5 s sample the polish is
#: cheap.
OSQP_SETTINGS_GLIDE = {**OSQP_SETTINGS, "scaling": 10, "polishing": True}
_SLACK_UNIT_GLIDE = 1.0


# The QP carries the slacks as s = _SLACK_UNIT s' (a column scaling: each row keeps its
# value and its multiplier; penalties stay per unit of the true slack).  Measured (horizon
# 40; ADMM iterations a solve; solve time of the 1201 QPs of 120 s of cruise depth+heading;
# QPs unsolved in 20 s of recovery from 10 m past a soft depth bound):
#   unit 1:    quiet cruise 134, depth step 208, 4.0 s of solves; recovery 392, 1 unsolved
#   unit 0.2:  2.7 s of solves; riding a depth bound 87 (1: 142); recovery 745, 1 unsolved
#   unit 0.05: quiet cruise 44, depth step 90, 2.2 s; recovery 1361, 15 unsolved
# Small units speed the usual case (slacks at zero) and slow the rare one (a bound
# already violated); 0.2 takes most of the first and little of the second.
_SLACK_UNIT = 0.2  # the cruise MPC's (the glide MPC's: _SLACK_UNIT_GLIDE)
#: how far inside its own bounds the MPC puts a clipped target [m for depth]
_TARGET_MARGIN = {"z": 0.5}


@dataclass(frozen=True, kw_only=True)
class MPCWeights:
    """Weights and horizon.

    ``q_y``: per tracked output [1/unit^2]; ``r_du`` per input on its change [1/unit^2];
    ``r_u`` per input on its distance from the target; ``q_reg``: on all states, for a
    well-posed Riccati equation.
    """

    # Bryson's rule, 1 / (acceptable excursion)^2, for the cruise MPC (depth 5 m, heading
    # 5 deg, speed 0.1 m/s; rudder change 2 deg and thrust change 1 rev/s per sample).
    # Equal weights let the optimiser trade heading for depth through the propeller-torque
    # roll (yaw rate tilts into pitch): a 48 deg heading excursion on a depth step.
    horizon: int = 40
    q_y: tuple[float, ...] = (1 / 5.0**2, 1 / math.radians(5.0) ** 2, 1 / 0.1**2)
    r_du: tuple[float, ...] = (1 / 0.035**2, 1 / 0.035**2, 1 / 1.0**2)
    r_u: tuple[float, ...] = (1 / 0.3**2, 1 / 0.3**2, 1 / 5.0**2)
    q_reg: float = 1e-3
    # Exact penalty per unit of slack. It is also the multiplier of s >= 0 whenever the soft
    # constraints are inactive: 1e4 made cold solves take 845 ADMM iterations, 1e2 takes 75.
    rho_slack: float = 1e2

    def __post_init__(self) -> None:
        if not 2 <= self.horizon <= 400:
            raise InputError(f"MPC horizon = {self.horizon}: expected 2..400 steps")
        for name in ("q_y", "r_du", "r_u"):
            if any(not (math.isfinite(v) and v >= 0) for v in getattr(self, name)):
                raise InputError(f"MPC weights {name} = {getattr(self, name)}: expected finite values >= 0")


@dataclass(frozen=True)
class MPCModel:
    """Discrete deviation model at a trim and the rows the MPC uses (see module docstring)."""

    trim: TrimPoint
    h: float
    A: np.ndarray
    B: np.ndarray
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    C_y: np.ndarray           # tracked outputs
    tracked: tuple[str, ...]
    C_m: np.ndarray           # measured outputs
    measured: tuple[str, ...]
    C_c: np.ndarray           # softly constrained outputs
    constrained: tuple[str, ...]
    y_lo: np.ndarray          # soft bounds, deviation units
    y_hi: np.ndarray
    u_lo: np.ndarray          # input bounds, deviation units (scaled)
    u_hi: np.ndarray
    du_max: np.ndarray        # per-step input change (scaled)
    s_x: np.ndarray           # state scales: x_physical = s_x * x
    s_u: np.ndarray           # input scales: u_physical = s_u * u
    E: np.ndarray             # disturbance inputs: effective-actuator biases, a depth-rate bias


def mpc_model(tp: TrimPoint, h: float, inputs: tuple[str, ...], tracked: tuple[str, ...],
              constrained: dict[str, tuple[float, float]]) -> MPCModel:
    """The MPC model at a trim: vehicle states (x, y dropped) and the slow inputs' actuators.

    An actuator whose time constant is at most the sample time (the rudders: 0.1 s) is
    quasi-static here: its position is the command, so its column of the continuous model
    becomes the command's input column.  The half-sample lag this neglects is left to the
    feedback and the offset-free observer; dropping those states cut the 95th-percentile
    solve time from 26 to 3.4 ms (cruise, horizon 40).  The others (buoyancy engine, pitch
    battery, roll mass, propeller) keep their first-order states.  ``tracked`` and
    ``constrained`` name kept states or linearisation outputs; the constraint bounds are
    absolute values (converted to deviations).
    """
    v = tp.vehicle
    full = linearize(tp, drop=("x", "y"), actuators=True)
    tau = dict(zip(CONTROL_NAMES, v.actuators.tau))
    fast = [n for n in inputs if tau[n] <= h]
    keep = [s for s in full.state_labels
            if not s.endswith("_actual") or (s[: -len("_actual")] in inputs and s[: -len("_actual")] not in fast)]
    labels = list(full.state_labels)
    ix = [labels.index(s) for s in keep]
    Ac, Bc_all = np.asarray(full.A), np.asarray(full.B)
    Ac_k = Ac[np.ix_(ix, ix)]
    Bc = np.column_stack([Ac[ix, labels.index(f"{n}_actual")] if n in fast
                          else Bc_all[ix, list(full.input_labels).index(n)] for n in inputs])
    # zero-order hold: exp([[A, B], [0, 0]] h)
    n_s, n_i = Ac_k.shape[0], len(inputs)
    Phi = scipy.linalg.expm(np.block([[Ac_k, Bc], [np.zeros((n_i, n_s + n_i))]]) * h)
    A, B = Phi[:n_s, :n_s], Phi[:n_s, n_s:]
    C_all = np.asarray(full.C)[:, ix]
    out = list(full.output_labels)

    def rows(names):
        return np.array([C_all[out.index(n)] for n in names])

    measured = tuple(n for n in ("z", "phi", "theta", "psi", "u", "q", "r") if n in out) + \
        tuple(f"{n}_actual" for n in inputs if n not in fast)
    y0 = {n: float(tp.x[STATE_NAMES.index(n)]) for n in ("z", "theta")}
    y_lo = np.array([constrained[n][0] - y0.get(n, 0.0) for n in constrained])
    y_hi = np.array([constrained[n][1] - y0.get(n, 0.0) for n in constrained])
    k = [CONTROL_NAMES.index(n) for n in inputs]
    lo, hi = np.array(v.limits.lower)[k], np.array(v.limits.upper)[k]
    if "n" in inputs:  # forward thrust only: reverse thrust leaves the model's domain
        lo[list(inputs).index("n")] = 0.0
    # Scaled variables (x = s_x x_bar, u = s_u u_bar): states by a typical excursion,
    # inputs and actuator states by half their range.  OSQP's ADMM needs far fewer
    # iterations on O(1) variables.
    typical = {"u": 0.1, "v": 0.1, "w": 0.1, "p": 0.05, "q": 0.05, "r": 0.05,
               "phi": 0.1, "theta": 0.1, "psi": 0.1, "z": 5.0}
    half = dict(zip(CONTROL_NAMES, (np.array(v.limits.upper) - np.array(v.limits.lower)) / 2))
    s_x = np.array([typical[n] if n in typical else half[n[: -len("_actual")]] for n in keep])
    s_u = np.array([half[n] for n in inputs])
    Sx, Sxi = np.diag(s_x), np.diag(1 / s_x)
    As, Bs = Sxi @ A @ Sx, Sxi @ B @ np.diag(s_u)
    # The offset-free disturbance is a bias on the actuators' effect on the vehicle: for a
    # modelled actuator its column with the actuator's own row zeroed (the encoder reads the
    # actuator exactly, so a disturbance on it could never explain a speed or depth offset),
    # for a quasi-static one the input column itself.
    E = Bs.copy()
    for i, n in enumerate(inputs):
        if n not in fast:
            j = keep.index(f"{n}_actual")
            E[:, i] = As[:, j]
            E[j, i] = 0.0
    # One more: a depth-rate bias [m/s], a vertical current.  In the relative-velocity
    # model a uniform current reaches the tracked outputs only through z_dot; no actuator
    # bias explains it (measured: a 5 cm/s vertical current left a 0.6 m depth offset with
    # the actuator biases alone), since the vehicle then holds depth at a pitch and heave
    # the model would call a climb.
    e_z = np.zeros(len(keep))
    e_z[keep.index("z")] = h / s_x[keep.index("z")]
    E = np.column_stack([E, e_z])
    return MPCModel(tp, h, As, Bs, tuple(keep), tuple(inputs),
                    rows(tracked) @ Sx, tuple(tracked), rows(measured) @ Sx, measured,
                    rows(list(constrained)) @ Sx, tuple(constrained), y_lo, y_hi,
                    (lo - tp.u[k]) / s_u, (hi - tp.u[k]) / s_u, np.array(v.actuators.rate)[k] * h / s_u,
                    s_x, s_u, E)


def _augmented_lqr(m: MPCModel, w: MPCWeights) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(A_xi, B_xi, Q_xi, R_du, P) of xi = [x; u_prev] with input du; P from the DARE."""
    nx, nu = m.B.shape
    Qx = m.C_y.T @ np.diag(w.q_y) @ m.C_y + w.q_reg * np.eye(nx)
    A_xi = np.block([[m.A, m.B], [np.zeros((nu, nx)), np.eye(nu)]])
    B_xi = np.vstack([m.B, np.eye(nu)])
    # input weights are per physical unit^2: in scaled inputs they grow by s_u^2
    Q_xi = scipy.linalg.block_diag(Qx, np.diag(np.array(w.r_u) * m.s_u**2) + 1e-9 * np.eye(nu))
    R = np.diag(np.array(w.r_du) * m.s_u**2)
    P = scipy.linalg.solve_discrete_are(A_xi, B_xi, Q_xi, R)
    return A_xi, B_xi, Q_xi, R, 0.5 * (P + P.T)


@dataclass
class LinearMPC:
    """The QP of one MPC model, built once; :meth:`solve` updates vectors and solves."""

    model: MPCModel
    weights: MPCWeights = field(default_factory=MPCWeights)
    settings: dict = field(default_factory=lambda: dict(OSQP_SETTINGS))
    #: output bounds as hard constraints (slacks fixed at 0): a diagnostic, the QP can then
    #: be infeasible
    hard_bounds: bool = False
    #: try the QP's unconstrained optimum first (see :meth:`_unconstrained`); False: OSQP
    #: every step
    shortcut: bool = True
    #: the QP's slack variables are s / slack_unit (see _SLACK_UNIT)
    slack_unit: float = _SLACK_UNIT

    def __post_init__(self) -> None:
        m, w = self.model, self.weights
        N = w.horizon
        nx, nu = m.B.shape
        nc = m.C_c.shape[0]
        if len(w.q_y) != m.C_y.shape[0] or len(w.r_du) != nu or len(w.r_u) != nu:
            raise InputError(f"MPC weights: q_y needs {m.C_y.shape[0]} values, r_du and r_u {nu}")
        self.N, self.nx, self.nu, self.nc = N, nx, nu, nc
        self.nd = m.E.shape[1]
        self.nz = (N + 1) * nx + N * nu + N * nc
        _, _, Q_xi, Rd, P = _augmented_lqr(m, w)
        self.P_term = P
        Qx, Ru = Q_xi[:nx, :nx], Q_xi[nx:, nx:]
        self.Qx, self.Ru, self.Rd = Qx, Ru, Rd
        ix = lambda k: slice(k * nx, (k + 1) * nx)  # noqa: E731
        iu = lambda k: slice((N + 1) * nx + k * nu, (N + 1) * nx + (k + 1) * nu)  # noqa: E731
        isl = lambda k: slice((N + 1) * nx + N * nu + (k - 1) * nc, (N + 1) * nx + N * nu + k * nc)  # noqa: E731
        self._ix, self._iu, self._is = ix, iu, isl
        H = sp.lil_matrix((self.nz, self.nz))
        for k in range(N):
            H[ix(k), ix(k)] = Qx
            if k >= 1:
                H[iu(k - 1), iu(k - 1)] = H[iu(k - 1), iu(k - 1)].toarray() + Ru
            # du_k = u_k - u_{k-1}
            H[iu(k), iu(k)] = H[iu(k), iu(k)].toarray() + Rd
            if k >= 1:
                H[iu(k - 1), iu(k - 1)] = H[iu(k - 1), iu(k - 1)].toarray() + Rd
                H[iu(k - 1), iu(k)] = -Rd
                H[iu(k), iu(k - 1)] = -Rd
        H[ix(N), ix(N)] = P[:nx, :nx]
        H[iu(N - 1), iu(N - 1)] = H[iu(N - 1), iu(N - 1)].toarray() + P[nx:, nx:]
        H[ix(N), iu(N - 1)] = P[:nx, nx:]
        H[iu(N - 1), ix(N)] = P[nx:, :nx]
        for k in range(1, N + 1):
            H[isl(k), isl(k)] = self.slack_unit**2 * np.eye(nc)
        self.H = sp.csc_matrix(2 * H)
        # constraints: dynamics (equalities), input bounds, rate bounds, soft outputs, slacks >= 0
        rows = []
        Aeq = sp.lil_matrix(((N + 1) * nx, self.nz))
        Aeq[ix(0), ix(0)] = np.eye(nx)
        for k in range(N):
            Aeq[slice((k + 1) * nx, (k + 2) * nx), ix(k + 1)] = np.eye(nx)
            Aeq[slice((k + 1) * nx, (k + 2) * nx), ix(k)] = -m.A
            Aeq[slice((k + 1) * nx, (k + 2) * nx), iu(k)] = -m.B
        rows.append(Aeq)
        Ain = sp.lil_matrix((N * nu, self.nz))
        Arate = sp.lil_matrix((N * nu, self.nz))
        for k in range(N):
            Ain[slice(k * nu, (k + 1) * nu), iu(k)] = np.eye(nu)
            Arate[slice(k * nu, (k + 1) * nu), iu(k)] = np.eye(nu)
            if k >= 1:
                Arate[slice(k * nu, (k + 1) * nu), iu(k - 1)] = -np.eye(nu)
        rows += [Ain, Arate]
        Alo = sp.lil_matrix((N * nc, self.nz))
        Ahi = sp.lil_matrix((N * nc, self.nz))
        Asl = sp.lil_matrix((N * nc, self.nz))
        for k in range(1, N + 1):
            r = slice((k - 1) * nc, k * nc)
            Alo[r, ix(k)] = m.C_c
            Alo[r, isl(k)] = self.slack_unit * np.eye(nc)
            Ahi[r, ix(k)] = m.C_c
            Ahi[r, isl(k)] = -self.slack_unit * np.eye(nc)
            Asl[r, isl(k)] = self.slack_unit * np.eye(nc)
        rows += [Alo, Ahi, Asl]
        self.Acon = sp.csc_matrix(sp.vstack(rows))
        self._n_eq = (N + 1) * nx
        # q, l and u are affine in (x_s, u_s, u_prev) and (x_0, u_prev, d): the maps are
        # taken once from the loop-built vectors on basis vectors, so each step is a
        # few matrix-vector products.
        z3 = (np.zeros(nx), np.zeros(nu), np.zeros(nu))
        self._q0 = self._linear(*z3)
        self._Mq = np.column_stack(
            [self._linear(*(e[:nx], e[nx:nx + nu], e[nx + nu:])) - self._q0 for e in np.eye(nx + 2 * nu)])
        nd = self.nd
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
        # target calculation: least squares of [[A - I, B], [C_y, 0]] [x_s; u_s] = [-E d; r]
        self._target_pinv = np.linalg.pinv(np.block([[m.A - np.eye(nx), m.B],
                                                     [m.C_y, np.zeros((m.C_y.shape[0], nu))]]))
        self.prob = osqp.OSQP()
        self.prob.setup(self.H, self._q0, self.Acon, l0, u0, **self.settings)
        self.last_z: np.ndarray | None = None
        self._build_unconstrained()
        self._u_all = slice((N + 1) * nx, (N + 1) * nx + N * nu)
        # warm start: each block of the previous solution (states, inputs, slacks) one step
        # on, its last step repeated; one gather per step
        blocks, o = [], 0
        for n_steps, size in ((N + 1, nx), (N, nu), (N, nc)):
            idx = o + np.arange(n_steps * size).reshape(n_steps, size)
            blocks.append(np.vstack([idx[1:], idx[-1:]]).ravel())
            o += n_steps * size
        self._shift_perm = np.concatenate(blocks)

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

    def solve(self, x0: np.ndarray, u_prev: np.ndarray, d: np.ndarray, r: np.ndarray) -> tuple[SolveStatus, np.ndarray | None, dict]:
        """Update the vectors, warm-start, solve.  Returns (status, plan of inputs (N, nu)
        or None, info with iterations and solve time [s])."""
        if not (np.all(np.isfinite(x0)) and np.all(np.isfinite(u_prev)) and np.all(np.isfinite(d))
                and np.all(np.isfinite(r))):
            return SolveStatus.NON_FINITE_DATA, None, {"iter": 0, "solve_time_s": 0.0}
        t0 = time.perf_counter()
        p_q, p_b = self._data(x0, u_prev, d, r)
        l, u = self._bound_vectors(p_b)
        if self.shortcut:
            z = self._unconstrained(p_q, p_b, l, u)
            if z is not None:
                self.last_z = z
                return SolveStatus.SOLVED, z[self._u_all].reshape(self.N, self.nu), {
                    "iter": 0, "solve_time_s": time.perf_counter() - t0, "osqp_status": "", "path": "unconstrained"}
        self.prob.update(q=self._q0 + self._Mq @ p_q, l=l, u=u)
        if self.last_z is not None:
            self.prob.warm_start(x=self._shifted(self.last_z))
        res = self.prob.solve(raise_error=False)
        dt = time.perf_counter() - t0
        status = _STATUS_MAP.get(res.info.status, SolveStatus.OTHER)
        info = {"iter": int(res.info.iter), "solve_time_s": dt, "osqp_status": res.info.status, "path": "osqp"}
        if status is not SolveStatus.SOLVED or res.x is None or not np.all(np.isfinite(res.x)):
            return (status if status is not SolveStatus.SOLVED else SolveStatus.OTHER), None, info
        self.last_z = np.array(res.x)
        plan = self.last_z[self._u_all].reshape(self.N, self.nu)
        # the largest planned soft-bound violation [rad of pitch, m of depth]
        # (0 when the bounds hold; > 0 when they cannot, or when the exact penalty is not)
        info["max_slack"] = float(max(0.0, np.max(self.last_z[self._u_all.stop:], initial=0.0)) * self.slack_unit)
        return status, plan, info

    def _build_unconstrained(self) -> None:
        """Affine maps from (x_s, u_s, u_prev) and (x0, u_prev, d) to the optimum of the QP
        with its inequalities dropped and the slacks at zero (the dynamics alone: one KKT
        system, solved once), and to that optimum's inequality rows."""
        n0, n_eq = (self.N + 1) * self.nx + self.N * self.nu, self._n_eq
        K = self.kkt_matrix()
        # right-hand sides: -q (x and u parts) and the equalities' b, both affine
        rhs_q = np.vstack([-np.column_stack([self._q0[:n0], self._Mq[:n0]]), np.zeros((n_eq, 1 + self._Mq.shape[1]))])
        rhs_b = np.vstack([np.zeros((n0, 1 + self._Ml.shape[1])), np.column_stack([self._l0[:n_eq], self._Ml[:n_eq]])])
        # K is ~1 % dense (1022 x 1022 at horizon 40): a sparse LU takes ~10 ms on one core,
        # where the dense symmetric solve took 0.1-0.2 s quiet and 6-15 s when its
        # multithreaded BLAS competed for the two cores with other processes.
        sol = _solve_kkt(K, np.hstack([rhs_q, rhs_b]))[:n0]
        kq = 1 + self._Mq.shape[1]
        self._z0 = sol[:, 0] + sol[:, kq]
        self._Zq, self._Zb = sol[:, 1:kq], sol[:, kq + 1:]
        A_in = self.Acon[n_eq:, :n0]
        self._c0, self._Cq, self._Cb = A_in @ self._z0, A_in @ self._Zq, A_in @ self._Zb
        self._n0 = n0

    def kkt_matrix(self) -> sp.csc_matrix:
        """KKT matrix [[H, A_eq'], [A_eq, 0]] of the QP with its inequalities dropped and the
        slacks at zero (sparse), over z = [x_0..x_N, u_0..u_{N-1}] and the equalities'
        multipliers."""
        n0, n_eq = (self.N + 1) * self.nx + self.N * self.nu, self._n_eq
        H = self.H[:n0, :n0]
        Aeq = self.Acon[:n_eq, :n0]
        return sp.csc_matrix(sp.bmat([[H, Aeq.T], [Aeq, None]]))

    def _unconstrained(self, p_q: np.ndarray, p_b: np.ndarray, l: np.ndarray, u: np.ndarray) -> np.ndarray | None:
        """The QP's exact optimum when no inequality is active, else None.

        With the slacks at zero the QP without its inequalities is the dynamics-constrained
        LQR problem, whose optimum is affine in the step's data.  If that point meets every
        input, rate and output bound it is the QP's optimum (KKT: the inequality multipliers
        are zero, those of s >= 0 equal rho_slack > 0) to round-off, and OSQP is not needed;
        most steps of steady cruise are such.  The check is strict (no tolerance).
        """
        n_eq = self._n_eq
        c = self._c0 + self._Cq @ p_q + self._Cb @ p_b
        if not (np.all(c >= l[n_eq:]) and np.all(c <= u[n_eq:])):
            return None
        z = np.zeros(self.nz)
        z[: self._n0] = self._z0 + self._Zq @ p_q + self._Zb @ p_b
        return z

    def _shifted(self, z: np.ndarray) -> np.ndarray:
        """The previous solution one step on (each block's last step repeated)."""
        return z[self._shift_perm]

    def _data(self, x0: np.ndarray, u_prev: np.ndarray, d: np.ndarray,
              r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The step's data as the QP uses it: (x_s, u_s, u_prev) for the cost, (x0, u_prev, d)
        for the bounds."""
        x_s, u_s = self.target(d, r)
        return np.concatenate((x_s, u_s, u_prev)), np.concatenate((x0, u_prev, d))

    def _bound_vectors(self, p_b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(l, u) of the step's QP, from the precomputed affine maps."""
        return self._l0 + self._Ml @ p_b, self._u0 + self._Mu @ p_b

    def _vectors(self, p_q: np.ndarray, p_b: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, l, u) of the step's QP, from the precomputed affine maps."""
        return (self._q0 + self._Mq @ p_q, *self._bound_vectors(p_b))

    def qp_matrices(self, x0: np.ndarray, u_prev: np.ndarray, d: np.ndarray, r: np.ndarray):
        """(P, q, A, l, u) of the QP :meth:`solve` gives OSQP (for checking with another solver)."""
        q, l, u = self._vectors(*self._data(x0, u_prev, d, r))
        return self.H, q, self.Acon, l, u


def _solve_kkt(K: sp.csc_matrix, rhs: np.ndarray) -> np.ndarray:
    """Solve K X = rhs for the sparse symmetric indefinite KKT matrix (sparse LU)."""
    return scipy.sparse.linalg.splu(sp.csc_matrix(K)).solve(rhs)


def _kalman(m: MPCModel, noise_meas: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Steady-state Kalman gain of the disturbance-augmented model (A_a, C_a, L)."""
    nx, nd = m.E.shape
    A_a = np.block([[m.A, m.E], [np.zeros((nd, nx)), np.eye(nd)]])
    C_a = np.hstack([m.C_m, np.zeros((m.C_m.shape[0], nd))])
    Qw = scipy.linalg.block_diag(1e-6 * np.eye(nx), 1e-4 * np.eye(nd))
    Rv = np.diag(np.maximum(noise_meas, 1e-6) ** 2)
    Pf = scipy.linalg.solve_discrete_are(A_a.T, C_a.T, Qw, Rv)
    L = Pf @ C_a.T @ np.linalg.inv(C_a @ Pf @ C_a.T + Rv)
    return A_a, C_a, L


@dataclass
class MPCAutopilot:
    """MPC autopilot for a scenario: cruise (delta_h, delta_v, n tracking depth, heading,
    speed) or glide (lp, gamma_r, m0 tracking glide-path angle, heading, net buoyancy,
    with the sawtooth supervisor choosing dive or climb and its MPC)."""

    mpcs: dict[str, LinearMPC]
    noise_meas: np.ndarray
    mode: str
    depth_band: tuple[float, float] | None = None
    name: str = "mpc"
    phase: str = "cruise"
    #: cruise gain scheduling: (trim speed [m/s], key in ``mpcs``), increasing speeds
    schedule: tuple[tuple[float, str], ...] = ()
    #: reference governor: largest distance of the depth target from the estimated depth [m]
    depth_leash: float = math.inf
    log: list[dict] = field(default_factory=list)
    counts: dict[str, int] = field(default_factory=dict)
    solve_times: list[float] = field(default_factory=list)
    iters: list[int] = field(default_factory=list)

    def __post_init__(self) -> None:
        self._filters = {k: _kalman(m.model, self.noise_meas) for k, m in self.mpcs.items()}
        self.counts = {"steps": 0, "solved": 0, "solved_unconstrained": 0, "not_solved": 0,
                       "fallback_shifted": 0, "fallback_hold": 0, "reference_clipped": 0,
                       "reference_governed": 0, "soft_bound_planned_past": 0}
        self.switches: list[dict[str, float]] = []
        self.max_clip = 0.0

    def _ctx(self):
        mpc = self.mpcs[self.phase]
        return mpc, mpc.model, self._filters[self.phase]

    def _meas_vector(self, meas: dict[str, float], m: MPCModel) -> np.ndarray:
        """Measured outputs less their trim values, in the order of ``m.measured``."""
        y = np.empty(len(m.measured))
        for i, n in enumerate(m.measured):
            raw = meas["act"][CONTROL_NAMES.index(n[: -len("_actual")])] if n.endswith("_actual") else meas[n]
            y[i] = raw - _trim_value(m.trim, n)
        return y

    def _init_estimate(self, meas: dict[str, float], u_last: np.ndarray | None = None) -> None:
        """Estimate from the measurements (least squares); ``u_last``: the last applied
        command (physical, (6,)), from which the new QP's rate bounds start (default: the
        actuators' measured positions, at engagement)."""
        mpc, m, (A_a, C_a, L) = self._ctx()
        nx, nd = m.E.shape
        xa = np.zeros(nx + nd)
        y = self._meas_vector(meas, m)
        # least-squares initial state from the measurements
        xa[:nx] = np.linalg.lstsq(m.C_m, y, rcond=None)[0]
        self.xa = xa
        k = [CONTROL_NAMES.index(n) for n in m.inputs]
        u0 = np.array(meas["act"] if u_last is None else u_last)[k]
        self.u_prev = (u0 - m.trim.u[k]) / m.s_u
        self.plan: np.ndarray | None = None
        self.plan_age = 0
        mpc.last_z = None

    def start(self, meas: dict[str, float], refs: dict[str, float], u0: np.ndarray) -> None:
        if self.mode == "glide":
            self.phase = "dive" if meas["z"] < self.depth_band[1] else "climb"
        if self.schedule:
            self.phase = min(self.schedule, key=lambda sk: abs(sk[0] - meas["u"]))[1]
        self._init_estimate(meas)

    def _scheduled(self, speed: float) -> str:
        """The model for a measured speed [m/s]: the nearest trim speed, switching to a
        neighbour only a fifth of the spacing past the midpoint (hysteresis against noise)."""
        speeds = [sk[0] for sk in self.schedule]
        i = [sk[1] for sk in self.schedule].index(self.phase)
        if i + 1 < len(speeds) and speed > speeds[i] + 0.7 * (speeds[i + 1] - speeds[i]):
            return self.schedule[i + 1][1]
        if i > 0 and speed < speeds[i] - 0.7 * (speeds[i] - speeds[i - 1]):
            return self.schedule[i - 1][1]
        return self.phase

    def transfer(self, new: str) -> None:
        """Switch to the model ``new``, carrying the estimate over in physical units (state
        and last input re-expressed about the new trim; the disturbances, already in the
        models' common scaled units, kept).  The new QP starts cold."""
        old_m, new_m = self.mpcs[self.phase].model, self.mpcs[new].model
        nx = old_m.A.shape[0]
        x_phys = _trim_values(old_m) + old_m.s_x * self.xa[:nx]
        self.xa = np.concatenate(((x_phys - _trim_values(new_m)) / new_m.s_x, self.xa[nx:]))
        k = [CONTROL_NAMES.index(n) for n in old_m.inputs]
        u_phys = old_m.trim.u[k] + old_m.s_u * self.u_prev
        self.u_prev = (u_phys - new_m.trim.u[k]) / new_m.s_u
        self.phase = new
        self.plan, self.plan_age = None, 0
        self.mpcs[new].last_z = None

    def _refs(self, meas: dict[str, float], refs: dict[str, float], m: MPCModel,
              x_hat: np.ndarray) -> np.ndarray:
        tp = m.trim
        r = []
        for n in m.tracked:
            if n == "z":
                r.append(refs["depth"] - tp.x[11])
            elif n == "psi":
                r.append(heading_setpoint(meas["psi"], refs["heading"]) - tp.x[8])
            elif n == "u":
                r.append(refs["speed"] - tp.x[0])
            elif n == "path_angle":
                r.append(0.0)  # the trim's own path angle is the commanded one
            elif n == "m0_actual":
                r.append(0.0)
        r = np.array(r)
        # A reference beyond the MPC's own output bounds (a depth below depth_max) is moved
        # inside them by _TARGET_MARGIN: the target calculation asks only for a steady state
        # the bounds allow, and noise does not keep the bound flickering in and out of the
        # active set.  Measured, 200 s at a 300 m bound with a 330 m reference: left outside,
        # 1170 ADMM iterations a step and 7 QPs unsolved (68 s wall); on the bound, 4
        # unsolved; 0.5 m inside, 38 iterations, none unsolved (2.9 s).  Counted in events.
        for i, n in enumerate(m.tracked):
            if n in m.constrained:
                j = m.constrained.index(n)
                mg = _TARGET_MARGIN.get(n, 0.0)
                c = min(max(r[i], m.y_lo[j] + mg), m.y_hi[j] - mg)
                if c != r[i]:
                    self.counts["reference_clipped"] += 1
                    r[i] = c
        if "z" in m.tracked:
            # Reference governor: the target stays within depth_leash of the estimated depth,
            # so a large step is flown as a moving target the linear model can predict.
            # Without it a 60 m step at 1.5 m/s asked for 75-109 deg of pitch and lost the
            # vehicle: the soft pitch bound's exact penalty (rho_slack above the multipliers)
            # fails when the depth error is that large.
            i, j = m.tracked.index("z"), m.states.index("z")
            z_hat = float(x_hat[j] * m.s_x[j])
            if abs(r[i] - z_hat) > self.depth_leash:
                self.counts["reference_governed"] += 1
                r[i] = z_hat + math.copysign(self.depth_leash, r[i] - z_hat)
        return r

    def step(self, t: float, meas: dict[str, float], refs: dict[str, float]) -> np.ndarray:
        if self.mode == "glide":
            z = meas["z"]
            new = "climb" if (self.phase == "dive" and z >= self.depth_band[1]) else \
                "dive" if (self.phase == "climb" and z <= self.depth_band[0]) else self.phase
            if new != self.phase:
                # The last applied command carries into the new QP, so its rate bounds hold
                # across the switch (from the actuators' positions instead, the first command
                # of the new phase jumped by up to 6x a rate-limited sample).
                u_last = self._physical(self.u_prev)
                self.phase = new
                self.switches.append({"t": t, "depth": z, "to": new})
                self._init_estimate(meas, u_last)
        elif self.schedule:
            new = self._scheduled(meas["u"])
            if new != self.phase:
                self.switches.append({"t": t, "speed": meas["u"], "to": new})
                self.transfer(new)
        mpc, m, (A_a, C_a, L) = self._ctx()
        nx, nu = m.B.shape
        # correct the estimate with this sample's measurements
        y = self._meas_vector(meas, m)
        self.xa = self.xa + L @ (y - C_a @ self.xa)
        x_hat, d_hat = self.xa[:nx], self.xa[nx:]
        status, plan, info = mpc.solve(x_hat, self.u_prev, d_hat, self._refs(meas, refs, m, x_hat))
        self.counts["steps"] += 1
        self.iters.append(info["iter"])  # 0 where the unconstrained optimum needed no OSQP
        if info.get("max_slack", 0.0) > 1e-3:  # a plan that gives up a soft bound
            self.counts["soft_bound_planned_past"] += 1
        self.solve_times.append(info["solve_time_s"])
        if status is SolveStatus.SOLVED and plan is not None:
            self.counts["solved"] += 1
            self.counts["solved_unconstrained"] += info.get("path") == "unconstrained"
            self.plan, self.plan_age = plan, 0
            du = plan[0]
        else:
            self.counts["not_solved"] += 1
            self.log.append({"t": t, "status": status.value, "osqp": info.get("osqp_status", "")})
            self.plan_age += 1
            if self.plan is not None and self.plan_age < len(self.plan):
                du = self.plan[self.plan_age]
                self.counts["fallback_shifted"] += 1
            else:
                du = self.u_prev  # safe hold
                self.counts["fallback_hold"] += 1
        # The QP meets its input and rate bounds to the solver tolerance (eps_abs in the
        # scaled inputs), a fallback plan only those it was planned under: the applied input
        # is clipped to both around the last applied one.  A solved plan's clip is round-off;
        # its largest value, as a fraction of the input's range, is reported in the events.
        lo = np.maximum(m.u_lo, self.u_prev - m.du_max)
        hi = np.minimum(m.u_hi, self.u_prev + m.du_max)
        dc = np.minimum(np.maximum(du, lo), hi)
        if status is SolveStatus.SOLVED:
            self.max_clip = max(self.max_clip, float(np.max(np.abs(dc - du))) / 2)  # scaled range is 2
        du = dc
        self.u_prev = du
        # predict to the next sample
        self.xa = A_a @ self.xa
        self.xa[:nx] += m.B @ du
        return self._physical(du)

    def _physical(self, u_dev: np.ndarray) -> np.ndarray:
        """Commands (6,) [Table 3 units] of the current model's scaled deviation input, held
        to Table 3's limits themselves (float round-off)."""
        m = self.mpcs[self.phase].model
        u = m.trim.u.copy()
        for i, n in enumerate(m.inputs):
            u[CONTROL_NAMES.index(n)] += m.s_u[i] * u_dev[i]
        lim = m.trim.vehicle.limits
        return np.minimum(np.maximum(u, lim.lower), lim.upper)

    @property
    def events(self) -> dict[str, object]:
        st = np.array(self.solve_times) * 1e3
        osqp_it = [i for i in self.iters if i > 0]
        return {**self.counts, "median_solve_ms": float(np.median(st)) if len(st) else None,
                "max_solve_ms": float(np.max(st)) if len(st) else None,
                "median_osqp_iterations": float(np.median(osqp_it)) if osqp_it else None,
                "max_clip_of_range": self.max_clip,
                "non_solved_log": self.log[:50], "switches": self.switches}


def _trim_value(tp: TrimPoint, name: str) -> float:
    """Physical trim value of a vehicle state or of an actuator position (``<control>_actual``)."""
    if name.endswith("_actual"):
        return float(tp.u[CONTROL_NAMES.index(name[: -len("_actual")])])
    return float(tp.x[STATE_NAMES.index(name)])


def _trim_values(m: MPCModel) -> np.ndarray:
    """Physical trim values of the MPC model's states (vehicle states and actuator positions)."""
    return np.array([_trim_value(m.trim, n) for n in m.states])


def _noise_vector(noise, m: MPCModel) -> np.ndarray:
    """One-sigma noise of each measured output (encoders: 1e-4 of the unit, for the filter)."""
    d2r = math.radians
    sig = {"z": noise.depth, "phi": d2r(noise.roll_deg), "theta": d2r(noise.pitch_deg),
           "psi": d2r(noise.heading_deg), "u": noise.speed, "q": d2r(noise.rate_degps), "r": d2r(noise.rate_degps)}
    return np.array([sig.get(n, 1e-4) for n in m.measured])


def mpc_autopilot(vehicle: Vehicle, sc: Scenario, weights: MPCWeights | None = None) -> MPCAutopilot:
    """The MPC autopilot for a scenario, built at its trim(s), with its ``[mpc]`` options
    (output bounds, hard bounds, cruise speed scheduling, depth leash).

    Built with one BLAS thread: its dense algebra is small (Riccati equations of ~50
    states), and with the two cores loaded by other work a multithreaded BLAS made the
    build 25 % slower (0.17 against 0.13 s at horizon 40, analyses/bench_mpc.py).
    """
    with threadpool_limits(limits=1, user_api="blas"):
        return _mpc_autopilot(vehicle, sc, weights)


def _mpc_autopilot(vehicle: Vehicle, sc: Scenario, weights: MPCWeights | None) -> MPCAutopilot:
    noise = sc.noise
    d2r = math.radians
    o = sc.mpc
    def bounds(pitch_default_deg: float) -> dict[str, tuple[float, float]]:
        pitch = d2r(pitch_default_deg if o.pitch_max_deg is None else o.pitch_max_deg)
        return {"theta": (-pitch, pitch), "z": (o.depth_min, o.depth_max)}

    if sc.mode == "cruise":
        w = weights or MPCWeights()
        speeds = o.schedule_speeds if o.schedule else (sc.initial_speed,)
        mpcs = {}
        for v in speeds:
            tp = trim_cruise(vehicle, v, depth=sc.initial_depth)
            model = mpc_model(tp, sc.dt, ("delta_h", "delta_v", "n"), ("z", "psi", "u"), bounds(30.0))
            mpcs[f"cruise@{v:g}" if o.schedule else "cruise"] = LinearMPC(model, w, hard_bounds=o.hard_bounds)
        first = next(iter(mpcs.values())).model
        schedule = tuple(zip(speeds, mpcs)) if o.schedule else ()
        return MPCAutopilot(mpcs, _noise_vector(noise, first), "cruise", schedule=schedule,
                            phase=next(iter(mpcs)), depth_leash=o.depth_leash)
    g = sc.glide
    assert g is not None
    w = weights or MPCWeights(horizon=40, q_y=(400.0, 100.0, 10.0), r_du=(1e3, 30.0, 10.0),
                              r_u=(10.0, 1.0, 0.1))
    mpcs = {}
    for ph, sign in (("dive", -1.0), ("climb", 1.0)):
        tp = trim_glide(vehicle, sign * d2r(g.path_angle_deg), m0=g.m0, depth=sc.initial_depth)
        model = mpc_model(tp, sc.dt, ("lp", "gamma_r", "m0"), ("path_angle", "psi", "m0_actual"), bounds(50.0))
        mpcs[ph] = LinearMPC(model, w, dict(OSQP_SETTINGS_GLIDE), hard_bounds=o.hard_bounds,
                             slack_unit=_SLACK_UNIT_GLIDE)
    nm = _noise_vector(noise, mpcs["dive"].model)
    return MPCAutopilot(mpcs, nm, "glide", (g.depth_top, g.depth_bottom))


def unconstrained_poles(m: MPCModel, w: MPCWeights) -> np.ndarray:
    """Closed-loop eigenvalues of the unconstrained MPC (its LQR on xi = [x; u_prev]) with
    perfect state knowledge, as continuous-time equivalents ln(z) / h [1/s]."""
    A, B, Q, R, _ = _augmented_lqr(m, w)
    _, _, z = control.dlqr(A, B, Q, R)
    return np.log(np.asarray(z, dtype=complex)) / m.h
