"""The MPC's prediction model and its weights: the zero-order-hold discretisation of the
exact linearisation at a trim, in scaled deviation variables, with the disturbance inputs
of offset-free tracking; and the Riccati terms of its unconstrained law.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg

from ...errors import InputError
from ...linearization import linearize
from ...signals import CONTROL_NAMES, STATE_NAMES
from ...trim import TrimPoint
from ...validate import finite_real, integer_in, positive, real_array

__all__ = ["MPCWeights", "MPCModel", "mpc_model", "augmented_lqr", "unconstrained_poles", "trim_value",
           "trim_values", "physical_input"]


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
        integer_in("MPCWeights.horizon", self.horizon, 2, 400, unit="steps")
        for name in ("q_y", "r_du", "r_u"):
            real_array(f"MPCWeights.{name}", getattr(self, name), lo=0.0)
        finite_real("MPCWeights.q_reg", self.q_reg, lo=0.0)
        # the exact-penalty slack cost: zero or negative would reward a violated bound
        positive("MPCWeights.rho_slack", self.rho_slack)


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
    #: the trim's own depth rate [m/s, down positive] (0 in level cruise; a glide's descent
    #: or climb): the depth the deviations are taken from moves at this rate
    z_rate: float = 0.0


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
        return np.array([C_all[out.index(n)] for n in names]).reshape(len(names), C_all.shape[1])

    measured = tuple(n for n in ("z", "phi", "theta", "psi", "u", "q", "r") if n in out) + \
        tuple(f"{n}_actual" for n in inputs if n not in fast)
    for what, names in (("tracked", tracked), ("constrained", list(constrained))):
        unknown = [n for n in names if n not in out]
        if unknown:
            raise InputError(f"{what}: {unknown} not among the MPC model's outputs {out}")
    # The bounds are absolute; the model is in deviations from the trim, so each bound is
    # taken from its own output's trim value (every output's: a steady turn trims at a bank
    # angle, a speed bound is about the trim speed; only z and theta used to be shifted and
    # a bound on any other output was read as a deviation).
    y0 = {n: trim_value(tp, n) for n in constrained}
    y_lo = np.array([constrained[n][0] - y0[n] for n in constrained])
    y_hi = np.array([constrained[n][1] - y0[n] for n in constrained])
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
    E = _disturbance_inputs(As, Bs, keep, inputs, fast, h / s_x[keep.index("z")])
    # A glide trim is steady in everything but depth, which it changes at V sin(-gamma):
    # the deviation model is about the trim's moving depth (the supervisor moves its depth
    # reference at this rate).  About a fixed depth, the estimator read the dive's own descent
    # as a 0.23 m/s depth-rate disturbance and the target calculation then asked the
    # vehicle to stop diving: m0 drifted 0.09 kg off its set point in the first 200 s of a
    # dive (0.36 kg in 1200 s).
    return MPCModel(tp, h, As, Bs, tuple(keep), tuple(inputs),
                    rows(tracked) @ Sx, tuple(tracked), rows(measured) @ Sx, measured,
                    rows(list(constrained)) @ Sx, tuple(constrained), y_lo, y_hi,
                    (lo - tp.u[k]) / s_u, (hi - tp.u[k]) / s_u, np.array(v.actuators.rate)[k] * h / s_u,
                    s_x, s_u, E, tp.depth_rate)


def _disturbance_inputs(As: np.ndarray, Bs: np.ndarray, keep: list[str], inputs: tuple[str, ...],
                        fast: list[str], dz: float) -> np.ndarray:
    """The offset-free disturbances' input matrix E (scaled): one bias per input's effect on
    the vehicle, and a depth-rate bias (``dz``: one m/s of it over a sample, in scaled depth)."""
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
    e_z[keep.index("z")] = dz
    return np.column_stack([E, e_z])


def augmented_lqr(m: MPCModel, w: MPCWeights) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(A_xi, B_xi, Q_xi, R_du, P) of xi = [x; u_prev] with input du; P from the DARE."""
    nx, nu = m.B.shape
    Qx = m.C_y.T @ np.diag(w.q_y) @ m.C_y + w.q_reg * np.eye(nx)
    Qx = 0.5 * (Qx + Qx.T)  # symmetric to the last bit: C'QC rounds unevenly, python-control's dlqr checks
    A_xi = np.block([[m.A, m.B], [np.zeros((nu, nx)), np.eye(nu)]])
    B_xi = np.vstack([m.B, np.eye(nu)])
    # input weights are per physical unit^2: in scaled inputs they grow by s_u^2
    Q_xi = scipy.linalg.block_diag(Qx, np.diag(np.array(w.r_u) * m.s_u**2) + 1e-9 * np.eye(nu))
    R = np.diag(np.array(w.r_du) * m.s_u**2)
    P = scipy.linalg.solve_discrete_are(A_xi, B_xi, Q_xi, R)
    return A_xi, B_xi, Q_xi, R, 0.5 * (P + P.T)


def unconstrained_poles(m: MPCModel, w: MPCWeights) -> np.ndarray:
    """Closed-loop eigenvalues of the unconstrained MPC (its LQR on xi = [x; u_prev]) with
    perfect state knowledge, as continuous-time equivalents ln(z) / h [1/s]."""
    A, B, Q, R, _ = augmented_lqr(m, w)
    _, _, z = control.dlqr(A, B, Q, R)
    return np.log(np.asarray(z, dtype=complex)) / m.h


def physical_input(m: MPCModel, u_dev: np.ndarray) -> np.ndarray:
    """The six commands [Table 3 units] of the model's scaled deviation input ``u_dev``
    (the model's inputs moved from its trim, the others at it), held to Table 3's limits
    themselves (float round-off of the scaled bounds)."""
    u = m.trim.u.copy()
    for i, n in enumerate(m.inputs):
        u[CONTROL_NAMES.index(n)] += m.s_u[i] * u_dev[i]
    lim = m.trim.vehicle.limits
    return np.minimum(np.maximum(u, lim.lower), lim.upper)


def trim_value(tp: TrimPoint, name: str) -> float:
    """Physical trim value of any output of the MPC model: a vehicle state, an actuator
    position (``<control>_actual``), one of the model's named outputs (speed, alpha, beta,
    path_angle) or the depth rate."""
    if name.endswith("_actual"):
        return float(tp.u[CONTROL_NAMES.index(name[: -len("_actual")])])
    if name in STATE_NAMES:
        return float(tp.x[STATE_NAMES.index(name)])
    if name == "depth_rate":
        return tp.depth_rate
    return tp.outputs[name]


def trim_values(m: MPCModel) -> np.ndarray:
    """Physical trim values of the MPC model's states (vehicle states and actuator positions)."""
    return np.array([trim_value(m.trim, n) for n in m.states])
