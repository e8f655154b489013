"""The autopilots as discrete linear time-invariant controllers, and the sampled plant they
close on.

While no limit binds, each autopilot is an LTI map from the sample's measurements and
references to its commands (deviations from the trim, SI units and radians):

* **PID** (:func:`pid_controller`): every loop of a cruise or glide design together, each
  exactly as :class:`petrel_ctrl.control.pid.PID` runs it at its sample time (forward-Euler
  integral, backward-Euler filtered derivative taken from the rate gyro, measurement
  low-pass), the depth loop's pitch command feeding the pitch loop.  Linear while no output
  or rate limit binds (the anti-windup term is then zero).
* **MPC** (:func:`mpc_controller`): the steady-state Kalman filter of the disturbance
  model, the target calculation and the QP's optimum without its inequalities (which
  :class:`petrel_ctrl.control.mpc.LinearMPC` applies whenever it meets every bound), with
  the last input as a state, as :class:`petrel_ctrl.control.mpc.MPCAutopilot` runs them:
  correct the estimate with this sample's measurement, solve, apply, predict.

Both compute the command from the current sample (a direct feedthrough D), as the
simulated loops do: the computation delay is not modelled.  The plant
(:func:`sampled_plant`) is the zero-order-hold discretisation of the exact linearisation
with the actuators, at the controller's sample time.

Signal names: measurements as in :class:`petrel_ctrl.control.interface.Measurement` (``z``,
``theta``, ``q``, ``psi``, ``r``, ``u``, ``phi``) and actuator positions
``<control>_actual``; references ``ref:<name>`` (``ref:z``, ``ref:psi``, ``ref:u``, ...);
commands by control name (``delta_h``, ``n``, ``lp``, ...).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import control
import numpy as np

from ..control.autopilot import CruiseDesign, GlideDesign
from ..control.autopilot.topology import LOOPS, gains_key
from ..control.mpc import LinearMPC, kalman
from ..control.pid import PIDGains
from ..errors import InputError
from ..linearization import linearize
from ..trim import TrimPoint

__all__ = ["REF_PREFIX", "ControllerLTI", "mpc_controller", "pid_controller", "pid_loop_lti", "pid_matrices",
           "sampled_plant"]

REF_PREFIX = "ref:"


@dataclass(frozen=True)
class ControllerLTI:
    """A discrete controller with the names of its inputs split by role.

    Attributes
    ----------
    sys : control.StateSpace
        Discrete (``sys.dt`` the sample time [s]); inputs ``measured + references``, outputs
        ``commands``; deviations from the trim (SI, radians; n in rev/s).
    measured, references, commands : tuple of str
    trim : TrimPoint
        The trim the deviations are taken about.
    kind : str
        The controller kind and the phase, e.g. 'mpc cruise', 'pid dive', 'lqi climb'.
    """

    sys: control.StateSpace
    measured: tuple[str, ...]
    references: tuple[str, ...]
    commands: tuple[str, ...]
    trim: TrimPoint
    kind: str

    @property
    def h(self) -> float:
        return float(self.sys.dt)

    @property
    def feedback(self) -> control.StateSpace:
        """The measurement-to-command part K_y (the references' columns dropped)."""
        n = len(self.measured)
        s = self.sys
        return control.ss(s.A, s.B[:, :n], s.C, s.D[:, :n], s.dt, inputs=list(self.measured),
                          outputs=list(self.commands), states=list(s.state_labels))


# --- PID ------------------------------------------------------------------------------------


def pid_matrices(g: PIDGains, h: float, *, gyro: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                                                               tuple[str, ...]]:
    """The (A, B, C, D) of :func:`pid_loop_lti` as arrays, inputs (ref, meas[, rate]), and
    its state names (the robust tuner evaluates thousands of gain sets on them)."""
    states = ["I", "D"] + (["y_f"] if g.t_y > 0 else []) + ([] if gyro else ["y_prev"])
    inputs = ["ref", "meas"] + (["rate"] if gyro else [])
    ns, ni = len(states), len(inputs)
    S = {s: np.eye(ns + ni)[k] for k, s in enumerate(states)}  # each quantity: a row over [states; inputs]
    W = {s: np.eye(ns + ni)[ns + k] for k, s in enumerate(inputs)}
    y_f = (g.t_y * S["y_f"] + h * W["meas"]) / (g.t_y + h) if g.t_y > 0 else W["meas"]
    dy = h * W["rate"] if gyro else y_f - S["y_prev"]
    d_new = (g.t_f * S["D"] - g.kd * dy) / (g.t_f + h)
    u = g.kp * (g.b * W["ref"] - y_f) + S["I"] + d_new
    nxt = {"I": S["I"] + h * g.ki * (W["ref"] - y_f), "D": d_new, "y_f": y_f, "y_prev": y_f}
    M = np.array([nxt[s] for s in states])
    return M[:, :ns], M[:, ns:], u[None, :ns], u[None, ns:], tuple(states)


def pid_loop_lti(g: PIDGains, h: float, *, gyro: bool, name: str, ref: str, meas: str, rate: str | None,
                 out: str) -> control.StateSpace:
    """One :class:`petrel_ctrl.control.pid.PID` at sample time ``h`` [s] as a discrete
    state space, inputs ``(ref, meas[, rate])``, output ``out`` (deviations).

    The step it reproduces, with y the (low-passed) measurement:
    ``y_f = (t_y y_f + h y) / (t_y + h)``; ``dy = h y_rate`` (gyro) or ``y_f - y_prev``;
    ``D = (t_f D - kd dy) / (t_f + h)``; ``u = kp (b r - y_f) + I + D``;
    ``I += h ki (r - y_f)``.  States: I, D, y_f (if t_y > 0), y_prev (without a gyro).
    """
    A, B, C, D, states = pid_matrices(g, h, gyro=gyro)
    inputs = [ref, meas] + ([rate] if gyro else [])
    return control.ss(A, B, C, D, h, inputs=inputs, outputs=[out], states=[f"{name}.{s}" for s in states], name=name)


def pid_controller(design: CruiseDesign | GlideDesign, phase: str = "dive") -> ControllerLTI:
    """All the loops of a PID design as one discrete controller.

    Cruise: measured ``z, theta, q, psi, r, u``; references ``ref:z, ref:psi, ref:u``;
    commands ``delta_h, delta_v, n`` (the depth loop's pitch command feeding the pitch loop).
    Glide, ``phase`` 'dive' or 'climb': measured ``theta, q, psi, r``; references
    ``ref:theta`` (the trim's, 0 in deviations), ``ref:psi``; commands ``lp, gamma_r``
    (m0 is the sawtooth's, not a loop's).
    """
    h, L = design.h, design.loops
    if isinstance(design, CruiseDesign):
        mode, tp, kind, phase = "cruise", design.trim, "pid cruise", "cruise"
    elif isinstance(design, GlideDesign):
        if phase not in ("dive", "climb"):
            raise InputError(f"phase = {phase!r}: expected 'dive' or 'climb'")
        mode, tp, kind = "glide", (design.dive if phase == "dive" else design.climb), f"pid {phase}"
    else:
        raise InputError(f"pid_controller: expected a CruiseDesign or GlideDesign, got {type(design).__name__}")
    table = LOOPS[mode]  # the loop topology, as data (control.autopilot.topology)
    blocks = [pid_loop_lti(L[gains_key(lp, phase)].gains, h, gyro=lp.rate is not None, name=lp.name,
                           ref=lp.reference, meas=lp.sensor, rate=lp.rate, out=lp.command) for lp in table]
    measured = tuple(s for lp in table for s in (lp.sensor, lp.rate) if s is not None)
    refs = tuple(lp.reference for lp in table if lp.reference.startswith("ref:"))
    cmds = tuple(lp.command for lp in table if lp.drives_actuator)
    sys = control.interconnect(blocks, inplist=[*measured, *refs], outlist=list(cmds),
                               inputs=[*measured, *refs], outputs=list(cmds), name=kind)
    # states named <loop>.<state> (interconnect prefixes each block's name)
    sys = control.ss(sys.A, sys.B, sys.C, sys.D, h, inputs=list(sys.input_labels), outputs=list(sys.output_labels),
                     states=[s for b in blocks for s in b.state_labels], name=kind)
    return ControllerLTI(sys, measured, refs, cmds, tp, kind)


# --- MPC ------------------------------------------------------------------------------------


def mpc_controller(mpc: LinearMPC, noise_meas: np.ndarray, phase: str = "cruise",
                   estimator_gain: np.ndarray | None = None) -> ControllerLTI:
    """The unconstrained MPC with its Kalman disturbance estimator as a discrete controller.

    State: the predicted estimate [x_hat; d_hat] (scaled, as the supervisor keeps it) and
    the last input u_prev (scaled).  One sample: xa_c = xa + L (y - C_a xa); du = G_x x_hat
    + G_d d_hat + G_u u_prev + G_r r (the QP's optimum without inequalities: affine in the
    step's data, with the target (x_s, u_s) linear in (d, r)); xa+ = A_a xa_c + [B; 0] du;
    u_prev+ = du.  Inputs: the model's measured outputs (``m.measured``) and its tracked
    references (``ref:<name>``), physical deviations; outputs the commands (physical
    deviations, ``m.inputs``).  ``noise_meas``: the measurement sigmas the filter was built
    with (as :class:`petrel_ctrl.control.mpc.MPCAutopilot` is); ``estimator_gain``
    replaces its Kalman gain L (a variant under review).
    """
    m = mpc.model
    nx, nu = m.B.shape
    nd = m.E.shape[1]
    A_a, C_a, L = kalman(m, np.asarray(noise_meas, dtype=float))
    if estimator_gain is not None:
        if np.shape(estimator_gain) != L.shape:
            raise InputError(f"estimator_gain: expected shape {L.shape}, got {np.shape(estimator_gain)}")
        L = np.asarray(estimator_gain, dtype=float)
    z0, Zq, Zb = mpc.unconstrained_first_input()  # first input's rows of the unconstrained optimum
    if np.max(np.abs(z0), initial=0.0) > 1e-12:
        raise AssertionError("unconstrained MPC optimum has a constant term; the LTI form assumes none")
    # Zq acts on [x_s, u_s, u_prev], Zb on [x0, u_prev, d]; (x_s, u_s) = T [-E d; r]
    T = mpc.target_map
    Td, Tr = T[:, : nx] @ (-m.E), T[:, nx:]
    Zs = Zq[:, : nx + nu]  # on [x_s; u_s]
    G_x = Zb[:, :nx]
    G_u = Zq[:, nx + nu:] + Zb[:, nx: nx + nu]
    G_d = Zb[:, nx + nu:] + Zs @ Td
    G_r = Zs @ Tr
    G_a = np.hstack([G_x, G_d])
    na = nx + nd
    IL = np.eye(na) - L @ C_a
    Bbar = np.vstack([m.B, np.zeros((nd, nu))])
    A_K = np.block([[A_a @ IL + Bbar @ G_a @ IL, Bbar @ G_u], [G_a @ IL, G_u]])
    B_K = np.block([[A_a @ L + Bbar @ G_a @ L, Bbar @ G_r], [G_a @ L, G_r]])
    Su = np.diag(m.s_u)
    C_K = Su @ np.hstack([G_a @ IL, G_u])
    D_K = Su @ np.hstack([G_a @ L, G_r])
    refs = tuple(REF_PREFIX + n for n in m.tracked)
    states = [f"x_hat.{s}" for s in m.states] + [f"d_hat.{k}" for k in range(nd)] + [f"u_prev.{n}" for n in m.inputs]
    sys = control.ss(A_K, B_K, C_K, D_K, m.h, inputs=[*m.measured, *refs], outputs=list(m.inputs), states=states,
                     name=f"mpc {phase}")
    return ControllerLTI(sys, tuple(m.measured), refs, tuple(m.inputs), m.trim, f"mpc {phase}")


# --- plant ----------------------------------------------------------------------------------


def sampled_plant(tp: TrimPoint, h: float, inputs: Sequence[str], outputs: Sequence[str],
                  drop: Sequence[str] = ("x", "y")) -> control.StateSpace:
    """The zero-order-hold discretisation (sample ``h`` [s]) of the exact linearisation with
    the actuators at ``tp``: inputs the named commands, outputs the named measurements
    (states, ``<control>_actual`` or :data:`petrel_ctrl.linearization.EXTRA_OUTPUTS`);
    deviations from the trim (body-frame velocities, Euler angles, NED depth)."""
    return linearize(tp, drop=drop, actuators=True, inputs=list(inputs), outputs=list(outputs), dt=h,
                     name="plant")
