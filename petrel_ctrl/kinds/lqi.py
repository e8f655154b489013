"""The LQI controller kind: LQR with integral action (MATLAB's ``lqi``) on the exact
discrete linearisation, the baseline a control engineer sets beside PID and MPC.

**Design** (per phase: cruise; the glide's dive and climb).  The plant is the MPC's
prediction model at the phase's trim (:func:`petrel_ctrl.control.mpc.mpc_model`: the exact
linearisation with the slow actuators' states, zero-order hold at the sample time, scaled
states and inputs), so the two model-based controllers are designed on the same model.
Integrators q on the tracked outputs that have references: depth, heading and speed in
cruise (inputs delta_h, delta_v, n), the heading in glide (inputs lp, gamma_r, m0; the
path angle and net buoyancy are regulated to the phase's trim, as the sawtooth
supervisor, not a loop, turns the dive).  One discrete-time Riccati equation on
xi = [x; q], q+ = q + h (y_i - r), gives u = -K_x (x_hat - Pi r) - K_q q, where Pi puts
each reference in its own state (depth and heading are ignorable coordinates of the
dynamics: a level cruise at another depth or heading is the same trim; a speed step's
other states are the integrator's to find).  The weights (:class:`LQIWeights`) are Bryson's
rule: one over the square of an acceptable excursion.

**Estimate**: the MPC's steady-state Kalman filter of the model with its constant
disturbances (:func:`petrel_ctrl.control.mpc.kalman`); the control law uses the state
estimate only (the integrators, not the disturbance estimate, remove offsets).

**Limits, rates, anti-windup, engagement**: each command is held to Table 3 (forward
thrust only) and to its actuator's rate per sample around the last command.  When it is
clipped, the integrators are bled towards the clipped command by a fraction h / T_t of the
difference (back-calculation, as the PID's ``back_calculation``; T_t = :data:`T_TRACK`).
At engagement (and at each glide inflection) the integrators are set so that the first
command is the actuators' present one (least squares where there are fewer integrators
than commands: the glide; then the rate limit carries the command over).  The depth and
heading references of a cruise pass the scenario's reference governor (``[mpc]
depth_leash``, ``heading_leash_deg``: within that distance of the estimate; the depth
target moving no faster than the flight-path angle :data:`PITCH_MARGIN_DEG` inside the
scenario's pitch bound, :func:`petrel_ctrl.autopilots.pitch_bound_deg`, the MPC's, since
the LQI has no constraint of its own), and a channel is not
integrated while its reference is governed (conditional integration), so the integrators
never wind up on a large step.

**LTI form**: while no clip and no governor acts, the controller is the discrete LTI map
of :func:`lqi_controller` (state: the predicted estimate and the integrators).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import control
import numpy as np
import scipy.linalg

from .. import autopilots
from ..control.interface import Measurement, References, sawtooth_phase, sawtooth_start
from ..control.mpc import MPCModel, kalman
from ..control.mpc.model import physical_input, trim_value
from ..errors import InputError
from ..frames import heading_setpoint
from ..loops.checks import Check, DesignLoop, Review, loop_checks, lti_screen, plant_trim
from ..loops.lti import REF_PREFIX, ControllerLTI, sampled_plant
from ..params import Vehicle
from ..request import DesignRequest
from ..scenario import Scenario
from ..signals import CONTROL_NAMES
from ..validate import positive, real_array
from .base import ControllerKind

__all__ = ["KIND", "LQIWeights", "LQIPhase", "LQIAutopilot", "design_phase", "lqi_controller", "build",
           "design_loops", "review", "screen", "fixed_phase", "T_TRACK", "PITCH_MARGIN_DEG"]

#: the back-calculation time constant of the integrators' anti-windup [s]
T_TRACK = 2.0
#: how far inside the scenario's pitch bound the depth governor's flight-path angle is [deg]:
#: the pitch peaks 2-3 deg past the path angle it follows (cruise_depth_heading's 20 m step at
#: 1.5 m/s, R1: a 20 deg path angle pitched 22.8 deg; without the rate limit, 36 deg)
PITCH_MARGIN_DEG = 10.0
#: the outputs integrated by mode (each one tracked by the MPC's model of that mode)
_INTEGRATED = {"cruise": ("z", "psi", "u"), "glide": ("psi",)}


@dataclass(frozen=True, kw_only=True)
class LQIWeights:
    """Bryson weights of the LQI, one over the square of an acceptable excursion.

    Attributes
    ----------
    q_y : tuple of float
        On the tracked outputs of the mode's model, in its order (cruise: depth [1/m^2],
        heading [1/rad^2], speed [s^2/m^2]; glide: path angle, heading [1/rad^2], net
        buoyancy [1/kg^2]).
    t_i : tuple of float
        The integrators' time scales [s], one per integrated output (cruise: depth,
        heading, speed; glide: heading): the weight on an integrator is its output's weight
        over t_i^2.
    r_u : tuple of float
        On the commands [1/unit^2] (cruise: delta_h, delta_v, n; glide: lp, gamma_r, m0).
    q_reg : float
        On every state (scaled), for a well-posed Riccati equation.
    """

    q_y: tuple[float, ...]
    t_i: tuple[float, ...]
    r_u: tuple[float, ...]
    q_reg: float = 1e-3

    def __post_init__(self) -> None:
        for name in ("q_y", "r_u"):
            real_array(f"LQIWeights.{name}", getattr(self, name), lo=0.0)
        real_array("LQIWeights.t_i", self.t_i, lo=0.0, lo_open=True, unit="s")
        positive("LQIWeights.q_reg", self.q_reg)

    @classmethod
    def cruise(cls) -> LQIWeights:
        """Depth 2 m, heading 5 deg, speed 0.1 m/s; integrators over 20, 10 and 10 s;
        rudders 0.3 rad, propeller 5 rev/s."""
        return cls(q_y=(1 / 2.0**2, 1 / math.radians(5.0) ** 2, 1 / 0.1**2), t_i=(20.0, 10.0, 10.0),
                   r_u=(1 / 0.3**2, 1 / 0.3**2, 1 / 5.0**2))

    @classmethod
    def glide(cls) -> LQIWeights:
        """Path angle 5 deg, heading 10 deg, net buoyancy 0.1 kg; the heading integrated over
        200 s; pitch battery 2 cm, roll mass 30 deg, buoyancy 0.05 kg.

        The buoyancy engine is the slow actuator (0.02 kg/s): with 0.3 kg here and 2 deg
        on the path angle, sensor noise alone moved its command 1.35x its rate limit per
        sample (the review's noise check, glide_sawtooth on R1); with these weights 0.02x,
        the pitch battery 0.08x, the input disk margins 1.3."""
        return cls(q_y=(1 / math.radians(5.0) ** 2, 1 / math.radians(10.0) ** 2, 1 / 0.1**2), t_i=(200.0,),
                   r_u=(1 / 0.02**2, 1 / math.radians(30.0) ** 2, 1 / 0.05**2))


@dataclass(frozen=True)
class LQIPhase:
    """One phase's design: the model, the estimator (A_a, C_a, L), the gains K_x (on the
    scaled state) and K_q (on the integrators), Pi (references into the scaled state), the
    rows C_i of the integrated outputs (physical deviations of the scaled state)."""

    model: MPCModel
    integrated: tuple[str, ...]
    A_a: np.ndarray
    C_a: np.ndarray
    L: np.ndarray
    K_x: np.ndarray
    K_q: np.ndarray
    Pi: np.ndarray
    C_i: np.ndarray


def design_phase(m: MPCModel, mode: str, w: LQIWeights, noise_meas: np.ndarray) -> LQIPhase:
    """The LQI of one phase's model (module docstring); an :class:`InputError` names a
    weight of the wrong length."""
    nx, nu = m.B.shape
    integrated = _INTEGRATED[mode]
    for name, n in (("q_y", len(m.tracked)), ("t_i", len(integrated)), ("r_u", nu)):
        if len(getattr(w, name)) != n:
            raise InputError(f"LQIWeights.{name} = {getattr(w, name)}: expected {n} values for the {mode} model "
                             f"(tracked {list(m.tracked)}, integrated {list(integrated)}, inputs {list(m.inputs)})")
    C_i = np.array([m.C_y[m.tracked.index(n)] for n in integrated])
    nq = len(integrated)
    A = np.block([[m.A, np.zeros((nx, nq))], [m.h * C_i, np.eye(nq)]])
    B = np.vstack([m.B, np.zeros((nq, nu))])
    q_i = np.array([w.q_y[m.tracked.index(n)] for n in integrated]) / np.array(w.t_i) ** 2
    Qx = m.C_y.T @ np.diag(w.q_y) @ m.C_y + w.q_reg * np.eye(nx)
    Q = scipy.linalg.block_diag(0.5 * (Qx + Qx.T), np.diag(q_i))
    R = np.diag(np.array(w.r_u) * m.s_u**2)  # per physical unit^2: scaled inputs
    try:
        P = scipy.linalg.solve_discrete_are(A, B, Q, R)
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise InputError(f"LQI at the {mode} trim: no stabilising Riccati solution ({exc}); the integrated "
                         f"outputs {list(integrated)} may not all be reachable in steady state") from None
    K = np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)
    Pi = np.zeros((nx, nq))
    for j, n in enumerate(integrated):
        i = m.states.index(n)
        Pi[i, j] = 1.0 / m.s_x[i]
    A_a, C_a, L = kalman(m, noise_meas)
    return LQIPhase(m, integrated, A_a, C_a, L, K[:, :nx], K[:, nx:], Pi, C_i)


def lqi_controller(ph: LQIPhase, phase: str) -> ControllerLTI:
    """The LQI as a discrete LTI controller (while no clip or governor acts).

    State [xa; q]: the predicted estimate xa = [x_hat; d_hat] and the integrators.  One
    sample: xa_c = xa + L (y - C_a xa); u = -K_x (x_hat_c - Pi r) - K_q q;
    q+ = q + h (C_i x_hat_c - r); xa+ = A_a xa_c + [B; 0] u.  Inputs the model's measured
    outputs and ``ref:<integrated>``; outputs the commands (physical deviations)."""
    m = ph.model
    nx, nu = m.B.shape
    na, nq = ph.A_a.shape[0], len(ph.integrated)
    IL = np.eye(na) - ph.L @ ph.C_a
    G = np.hstack([-ph.K_x, np.zeros((nu, na - nx))])  # on xa_c
    Ci = np.hstack([ph.C_i, np.zeros((nq, na - nx))])
    Bbar = np.vstack([m.B, np.zeros((na - nx, nu))])
    Pr = ph.K_x @ ph.Pi
    A_K = np.block([[ph.A_a @ IL + Bbar @ G @ IL, -Bbar @ ph.K_q], [m.h * Ci @ IL, np.eye(nq)]])
    B_K = np.block([[ph.A_a @ ph.L + Bbar @ G @ ph.L, Bbar @ Pr], [m.h * Ci @ ph.L, -m.h * np.eye(nq)]])
    Su = np.diag(m.s_u)
    C_K = Su @ np.hstack([G @ IL, -ph.K_q])
    D_K = Su @ np.hstack([G @ ph.L, Pr])
    refs = tuple(REF_PREFIX + n for n in ph.integrated)
    states = [f"x_hat.{s}" for s in m.states] + [f"d_hat.{k}" for k in range(na - nx)] + \
        [f"q.{n}" for n in ph.integrated]
    sys = control.ss(A_K, B_K, C_K, D_K, m.h, inputs=[*m.measured, *refs], outputs=list(m.inputs), states=states,
                     name=f"lqi {phase}")
    return ControllerLTI(sys, tuple(m.measured), refs, tuple(m.inputs), m.trim, f"lqi {phase}")


@dataclass
class LQIAutopilot:
    """The LQI autopilot of a scenario (module docstring): cruise, or glide with the
    sawtooth supervisor choosing the dive's or the climb's design at the band's edges."""

    phases: dict[str, LQIPhase]
    mode: str
    depth_band: tuple[float, float] | None = None
    depth_leash: float = math.inf      #: [m] the governor's largest depth target from the estimate
    heading_leash: float = math.inf    #: [rad] the same for the heading
    #: [m/s] the fastest the governed depth target moves (the climb or descent rate of a
    #: flight-path angle inside the pitch bound)
    depth_rate_max: float = math.inf
    name: str = "lqi"
    phase: str = "cruise"
    counts: dict[str, int] = field(default_factory=dict)
    switches: list[dict[str, Any]] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.counts = {"steps": 0, "clipped": 0, "reference_governed": 0, "heading_governed": 0}
        self.z_ref = math.nan
        self.z_target = math.nan  # the governed depth target of the last sample (deviation) [m]

    def _y(self, meas: Measurement) -> np.ndarray:
        """The measured outputs less their trim values (the depth less ``z_ref``)."""
        m = self.phases[self.phase].model
        return np.array([meas.act[CONTROL_NAMES.index(n[:-7])] - trim_value(m.trim, n) if n.endswith("_actual")
                         else meas.z - self.z_ref if n == "z" else getattr(meas, n) - trim_value(m.trim, n)
                         for n in m.measured])

    def _r(self, meas: Measurement, refs: References, x_hat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The integrated outputs' references as deviations, through the governor, and which
        of them the governor moved this sample."""
        ph = self.phases[self.phase]
        m, r, governed = ph.model, [], []
        for n in ph.integrated:
            want = {"z": lambda: refs.depth - self.z_ref,
                    "psi": lambda: heading_setpoint(meas.psi, refs.heading) - trim_value(m.trim, "psi"),
                    "u": lambda: refs.speed - trim_value(m.trim, "u")}[n]()
            leash, key = (self.depth_leash, "reference_governed") if n == "z" else \
                (self.heading_leash, "heading_governed") if n == "psi" else (math.inf, "")
            est = float(x_hat[m.states.index(n)] * m.s_x[m.states.index(n)])
            governed.append(abs(want - est) > leash)
            if governed[-1]:
                self.counts[key] += 1
                want = est + math.copysign(leash, want - est)
            if n == "z" and self.depth_rate_max < math.inf:
                step = self.depth_rate_max * m.h
                last = self.z_target if math.isfinite(self.z_target) else est
                if abs(want - last) > step:
                    governed[-1] = True
                    self.counts[key] += 1
                    want = last + math.copysign(step, want - last)
                self.z_target = want
            r.append(want)
        return np.array(r), np.array(governed, dtype=bool)

    def _engage(self, meas: Measurement, refs: References, u_last: np.ndarray) -> None:
        """Estimate from the measurements (least squares), and integrators set so that the
        next command is ``u_last`` (physical, (6,))."""
        ph = self.phases[self.phase]
        m = ph.model
        nx = m.A.shape[0]
        self.z_ref = float(meas.z) if m.z_rate else trim_value(m.trim, "z")
        self.z_target = math.nan
        self.xa = np.zeros(ph.A_a.shape[0])
        self.xa[:nx] = np.linalg.lstsq(m.C_m, self._y(meas), rcond=None)[0]
        k = [CONTROL_NAMES.index(n) for n in m.inputs]
        self.u_prev = (np.asarray(u_last)[k] - m.trim.u[k]) / m.s_u
        x_hat = self.xa[:nx]
        # -K_x (x_hat - Pi r) - K_q q = u_prev, solved for q (least squares)
        rhs = -self.u_prev - ph.K_x @ (x_hat - ph.Pi @ self._r(meas, refs, x_hat)[0])
        self.q = np.linalg.lstsq(ph.K_q, rhs, rcond=None)[0]

    def start(self, meas: Measurement, refs: References, u0: np.ndarray) -> None:
        """Engage at the measured state with the actuators' commands ``u0`` (6,)."""
        if self.mode == "glide":
            self.phase = sawtooth_start(meas.z, self.depth_band[1])
        self._engage(meas, refs, u0)

    def step(self, t: float, meas: Measurement, refs: References) -> np.ndarray:
        """The six commands [Table 3 units] for the sample at ``t`` [s]."""
        if self.mode == "glide":
            z = meas.z
            new = sawtooth_phase(self.phase, z, *self.depth_band)
            if new != self.phase:
                u_last = self._physical(self.u_prev)
                self.phase = new
                self.switches.append({"t": t, "depth": z, "to": new})
                self._engage(meas, refs, u_last)
        ph = self.phases[self.phase]
        m = ph.model
        nx = m.A.shape[0]
        self.xa = self.xa + ph.L @ (self._y(meas) - ph.C_a @ self.xa)
        x_hat = self.xa[:nx]
        r, governed = self._r(meas, refs, x_hat)
        u_lin = -ph.K_x @ (x_hat - ph.Pi @ r) - ph.K_q @ self.q
        lo, hi = np.maximum(m.u_lo, self.u_prev - m.du_max), np.minimum(m.u_hi, self.u_prev + m.du_max)
        u = np.minimum(np.maximum(u_lin, lo), hi)
        self.counts["steps"] += 1
        # a channel whose reference the governor moved is not integrated this sample: its
        # error is the governor's ramp, which the state feedback follows (integrated, the ramp's
        # lag came back as 11 % overshoot of cruise_depth_heading's depth and heading steps)
        self.q = self.q + m.h * np.where(governed, 0.0, ph.C_i @ x_hat - r)
        if np.any(u != u_lin):
            self.counts["clipped"] += 1
            # back-calculation: bleed the integrators towards the clipped command
            self.q -= min(1.0, m.h / T_TRACK) * np.linalg.lstsq(ph.K_q, u - u_lin, rcond=None)[0]
        self.u_prev = u
        self.xa = ph.A_a @ self.xa
        self.xa[:nx] += m.B @ u
        self.z_ref += m.z_rate * m.h
        return self._physical(u)

    def _physical(self, u_dev: np.ndarray) -> np.ndarray:
        return physical_input(self.phases[self.phase].model, u_dev)

    @property
    def events(self) -> dict[str, Any]:
        """Counts (steps, clipped, governed references) and the glide's switches."""
        return {**self.counts, "switches": self.switches}


def _phases(vehicle: Vehicle, req: DesignRequest) -> dict[str, LQIPhase]:
    w = LQIWeights.cruise() if req.mode == "cruise" else LQIWeights.glide()
    models = autopilots.mpc_models(vehicle, dataclasses.replace(req, mpc=dataclasses.replace(req.mpc, schedule=False)))
    noise = autopilots.noise_vector(req.noise, next(iter(models.values())))
    return {ph: design_phase(m, req.mode, w, noise) for ph, m in models.items()}


def build(vehicle: Vehicle, req: DesignRequest, *, gains: object = None, schedule: bool = False) -> LQIAutopilot:
    """The LQI autopilot designed on ``vehicle`` for a scenario (at its trim; in glide its
    dive and climb).  It takes no gains file and no speed schedule."""
    if gains is not None:
        raise InputError("gains: a gains file holds PID gains; the LQI is designed from the scenario")
    if schedule:
        raise InputError("schedule = True: the LQI is designed at the scenario's trim; it has no speed schedule")
    o = req.mpc
    phases = _phases(vehicle, req)
    if req.mode == "cruise":
        bound = req.pitch_bound_deg
        path = math.radians(max(bound - PITCH_MARGIN_DEG, bound / 2))
        speed = trim_value(phases["cruise"].model.trim, "u")
        return LQIAutopilot(phases, "cruise", depth_leash=o.depth_leash, heading_leash=math.radians(o.heading_leash_deg),
                            depth_rate_max=speed * math.sin(path))
    g = req.glide
    # no governor in glide (as the MPC's, the [mpc] leashes are cruise options): a glide turns
    # at 0.09 deg/s at the roll mass's limit (R1), and a heading held 5 deg ahead with its
    # integrator frozen never put the roll mass over far enough (glide_sawtooth: 50 deg short)
    return LQIAutopilot(phases, "glide", (g.depth_top, g.depth_bottom), phase="dive")


def design_loops(vehicle: Vehicle, req: DesignRequest, plant_vehicle: Vehicle, *,
                 gains: object = None) -> list[DesignLoop]:
    """The design's loop per phase, closed on ``plant_vehicle``'s sampled plant."""
    if gains is not None:
        raise InputError("gains: a gains file holds PID gains; the LQI is designed from the request")
    return _loops(_phases(vehicle, req), req, plant_vehicle)


def _loops(phases: dict[str, LQIPhase], req: DesignRequest, plant_vehicle: Vehicle) -> list[DesignLoop]:
    out = []
    for phase, ph in phases.items():
        K = lqi_controller(ph, phase)
        tp = plant_trim(plant_vehicle, K.trim, req.mode)
        out.append(DesignLoop(phase, sampled_plant(tp, K.h, CONTROL_NAMES, K.measured), K))
    return out


def review(vehicle: Vehicle, sc: Scenario, plant_vehicle: Vehicle | None = None) -> Review:
    """The closed-loop checks of every phase and the LQI's own: every integrated output
    reachable in steady state ([[A - I, B], [C_i, 0]] of full row rank), and the estimator
    stable."""
    checks: list[Check] = []
    req = DesignRequest.of(sc)
    phases = _phases(vehicle, req)
    for d in _loops(phases, req, vehicle if plant_vehicle is None else plant_vehicle):
        ph, m = phases[d.phase], phases[d.phase].model
        nx, nu = m.B.shape
        T = np.block([[m.A - np.eye(nx), m.B], [ph.C_i, np.zeros((len(ph.integrated), nu))]])
        rank = int(np.linalg.matrix_rank(T, tol=1e-9 * np.linalg.norm(T)))
        checks.append(Check("integrated outputs reachable", d.phase, "pass" if rank == T.shape[0] else "fail",
                            float(rank), f"rank [[A - I, B], [C_i, 0]] = {T.shape[0]}",
                            f"integrators on {list(ph.integrated)}"))
        rho = float(np.max(np.abs(np.linalg.eigvals(ph.A_a @ (np.eye(len(ph.A_a)) - ph.L @ ph.C_a)))))
        checks.append(Check("estimator stable", d.phase, "pass" if rho < 1 else "fail", rho, "spectral radius < 1",
                            "A_a (I - L C_a), the predicted estimate's error dynamics"))
        checks += loop_checks(d.phase, d.plant, d.controller, sc, vehicle)[0]
    return Review(KIND.name, sc.mode, sc.name, tuple(checks))


def fixed_phase(vehicle: Vehicle, req: DesignRequest) -> tuple[LQIAutopilot, ControllerLTI]:
    """The autopilot held in its first phase (the glide's band opened: it never turns the
    dive), and that phase's LTI form."""
    ap = build(vehicle, req)
    if req.mode == "glide":
        ap.depth_band = (-math.inf, math.inf)
    phase = "cruise" if req.mode == "cruise" else "dive"
    return ap, lqi_controller(ap.phases[phase], phase)


def screen(design_v: Vehicle, plant: Vehicle, req: DesignRequest, *, gains: object = None) -> dict[str, Any]:
    """The campaign's linear screen: the LTI form closed on the plant's sampled
    linearisation (``stable``, ``max_abs_z``, ``disk_margin`` [-], ``phase_margin_deg`` [deg])."""
    if gains is not None:
        raise InputError("gains: a gains file holds PID gains; the LQI is designed from the request")
    return lti_screen(design_loops(design_v, req, plant))


KIND = ControllerKind(
    name="lqi", summary="LQR with integral action on the exact discrete linearisation, Kalman estimate, anti-windup",
    build=build, design_loops=design_loops, review=review, screen=screen, fixed_phase=fixed_phase,
    scheduled=lambda req: False, color="tab:green", sim_cost_s=(0.0037, 0.0020))
