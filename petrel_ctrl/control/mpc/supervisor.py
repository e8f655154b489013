"""The MPC autopilot: the supervisor around one or more QPs (cruise, scheduled by speed;
glide, dive and climb), with its estimator, target calculation, reference governor and
fallback ladder (only a solved plan is applied; then the shifted previous plan; then a
hold of the last input).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ...frames import heading_setpoint
from ...signals import CONTROL_NAMES
from ..interface import Measurement, References, sawtooth_phase, sawtooth_start
from .estimator import kalman
from .model import MPCModel, physical_input, trim_value, trim_values
from .qp import LinearMPC

__all__ = ["MPCAutopilot"]

#: how far inside its own bounds the MPC puts a clipped target [m for depth]
_TARGET_MARGIN = {"z": 0.5}
#: the estimated |pitch| [rad] up to which the level-flight heading leash applies, and from
#: which the (tighter) heading leash does (MPCAutopilot.heading_leash_level)
LEVEL_PITCH, DIVE_PITCH = math.radians(5.0), math.radians(15.0)


def _measurement_layout(m: MPCModel) -> tuple[tuple[tuple[bool, Any], ...], np.ndarray, int | None]:
    """For each of ``m.measured``: (an actuator?, its index in ``Measurement.act`` or its
    field name); their trim values (0 for the depth, measured from ``z_ref``); the depth's
    position (None if not measured)."""
    src = tuple((True, CONTROL_NAMES.index(n[: -len("_actual")])) if n.endswith("_actual") else (False, n)
                for n in m.measured)
    trim = np.array([0.0 if n == "z" else trim_value(m.trim, n) for n in m.measured])
    return src, trim, (m.measured.index("z") if "z" in m.measured else None)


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
    #: reference governor: largest distance of the heading target from the estimated heading [rad]
    heading_leash: float = math.inf
    #: the heading leash in level flight [rad] (None: ``heading_leash`` at every pitch).  It
    #: applies while the estimated |pitch| is below LEVEL_PITCH, ``heading_leash`` beyond
    #: DIVE_PITCH, linear in between: the wide leash turns faster where a turn cannot meet
    #: a dive at its pitch bound
    heading_leash_level: float | None = None
    log: list[dict] = field(default_factory=list)
    counts: dict[str, int] = field(default_factory=dict)
    solve_times: list[float] = field(default_factory=list)
    iters: list[int] = field(default_factory=list)

    def __post_init__(self) -> None:
        self._filters = {k: kalman(m.model, self.noise_meas) for k, m in self.mpcs.items()}
        # where each model's measured outputs come from, and their trim values (read every step)
        self._meas_layouts = {k: _measurement_layout(M.model) for k, M in self.mpcs.items()}
        #: the absolute depth [m] the model's depth deviation is measured from: the trim's in
        #: cruise (level: it stays); in glide the depth at engagement or at the last
        #: inflection, moving at the model's z_rate (see mpc_model)
        self.z_ref = math.nan
        self.counts = {"steps": 0, "solved": 0, "solved_unconstrained": 0, "solved_active_set": 0,
                       "solved_daqp": 0,
                       "not_solved": 0,
                       "fallback_shifted": 0, "fallback_hold": 0, "reference_clipped": 0,
                       "reference_governed": 0, "heading_governed": 0, "soft_bound_planned_past": 0}
        self.switches: list[dict[str, float]] = []
        self.max_clip = 0.0

    def _ctx(self):
        mpc = self.mpcs[self.phase]
        return mpc, mpc.model, self._filters[self.phase]

    def _meas_vector(self, meas: Measurement) -> np.ndarray:
        """The current model's measured outputs less their trim values (the depth less
        ``z_ref``), in the order of its ``measured``."""
        src, trim, iz = self._meas_layouts[self.phase]
        act = meas.act
        y = np.array([act[k] if is_act else getattr(meas, k) for is_act, k in src]) - trim
        if iz is not None:
            y[iz] -= self.z_ref
        return y

    def _y_shift(self, m: MPCModel) -> np.ndarray | None:
        """How far the depth reference has moved from the model's trim depth, for the
        constrained outputs (None when it has not: cruise)."""
        if "z" not in m.constrained:
            return None
        dz = self.z_ref - trim_value(m.trim, "z")
        if dz == 0.0:
            return None
        s = np.zeros(len(m.constrained))
        s[m.constrained.index("z")] = dz
        return s

    def _init_estimate(self, meas: Measurement, u_last: np.ndarray | None = None) -> None:
        """Estimate from the measurements (least squares); ``u_last``: the last applied
        command (physical, (6,)), from which the new QP's rate bounds start (default: the
        actuators' measured positions, at engagement)."""
        mpc, m, (A_a, C_a, L) = self._ctx()
        nx, nd = m.E.shape
        xa = np.zeros(nx + nd)
        # a glide's depth deviation starts at 0 where it engages or turns (its trim's depth is
        # a scenario's start, not where the vehicle is); a cruise keeps its trim's depth
        self.z_ref = float(meas.z) if m.z_rate else trim_value(m.trim, "z")
        y = self._meas_vector(meas)
        # least-squares initial state from the measurements
        xa[:nx] = np.linalg.lstsq(m.C_m, y, rcond=None)[0]
        self.xa = xa
        k = [CONTROL_NAMES.index(n) for n in m.inputs]
        u0 = np.array(meas.act if u_last is None else u_last)[k]
        self.u_prev = (u0 - m.trim.u[k]) / m.s_u
        self.plan: np.ndarray | None = None
        self.plan_age = 0
        mpc.last_z = None

    def start(self, meas: Measurement, refs: References, u0: np.ndarray) -> None:
        if self.mode == "glide":
            self.phase = sawtooth_start(meas.z, self.depth_band[1])
        if self.schedule:
            self.phase = min(self.schedule, key=lambda sk: abs(sk[0] - meas.u))[1]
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
        x_phys = trim_values(old_m) + old_m.s_x * self.xa[:nx]
        self.xa = np.concatenate(((x_phys - trim_values(new_m)) / new_m.s_x, self.xa[nx:]))
        k = [CONTROL_NAMES.index(n) for n in old_m.inputs]
        u_phys = old_m.trim.u[k] + old_m.s_u * self.u_prev
        self.u_prev = (u_phys - new_m.trim.u[k]) / new_m.s_u
        if not new_m.z_rate:
            self.z_ref = trim_value(new_m.trim, "z")
        self.phase = new
        self.plan, self.plan_age = None, 0
        self.mpcs[new].last_z = None

    def _refs(self, meas: Measurement, refs: References, m: MPCModel,
              x_hat: np.ndarray) -> np.ndarray:
        tp = m.trim
        r = []
        for n in m.tracked:
            if n == "z":
                r.append(refs.depth - trim_value(tp, "z"))
            elif n == "psi":
                r.append(heading_setpoint(meas.psi, refs.heading) - trim_value(tp, "psi"))
            elif n == "u":
                r.append(refs.speed - trim_value(tp, "u"))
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
        # Reference governor: the depth and heading targets stay within their leash of the
        # estimate, so a large step is flown as a moving target the linear model can predict.
        # Depth: without it a 60 m step at 1.5 m/s asked for 75-109 deg of pitch and lost the
        # vehicle (the soft pitch bound's exact penalty, rho_slack above the multipliers,
        # fails when the depth error is that large).  Heading: a large step asked at once puts
        # the rudder hard over and rolls the vehicle, which the model linearised wings-level
        # does not predict; on a steep dive the roll then pitched it past the soft pitch bound.
        for n, leash, key in (("z", self.depth_leash, "reference_governed"),
                              ("psi", self._heading_leash(m, x_hat), "heading_governed")):
            if n in m.tracked:
                i, j = m.tracked.index(n), m.states.index(n)
                est = float(x_hat[j] * m.s_x[j])
                if abs(r[i] - est) > leash:
                    self.counts[key] += 1
                    r[i] = est + math.copysign(leash, r[i] - est)
        return r

    def _heading_leash(self, m: MPCModel, x_hat: np.ndarray) -> float:
        """The heading leash [rad] at the estimated pitch (see ``heading_leash_level``)."""
        if self.heading_leash_level is None or "theta" not in m.states:
            return self.heading_leash
        j = m.states.index("theta")
        theta = abs(trim_value(m.trim, "theta") + float(x_hat[j] * m.s_x[j]))
        f = min(max((theta - LEVEL_PITCH) / (DIVE_PITCH - LEVEL_PITCH), 0.0), 1.0)
        return self.heading_leash_level + f * (self.heading_leash - self.heading_leash_level)

    def step(self, t: float, meas: Measurement, refs: References) -> np.ndarray:
        if self.mode == "glide":
            z = meas.z
            new = sawtooth_phase(self.phase, z, *self.depth_band)
            if new != self.phase:
                # The last applied command carries into the new QP, so its rate bounds hold
                # across the switch (from the actuators' positions instead, the first command
                # of the new phase jumped by up to 6x a rate-limited sample).
                u_last = self._physical(self.u_prev)
                self.phase = new
                self.switches.append({"t": t, "depth": z, "to": new})
                self._init_estimate(meas, u_last)
        elif self.schedule:
            new = self._scheduled(meas.u)
            if new != self.phase:
                self.switches.append({"t": t, "speed": meas.u, "to": new})
                self.transfer(new)
        mpc, m, (A_a, C_a, L) = self._ctx()
        nx, nu = m.B.shape
        # correct the estimate with this sample's measurements
        y = self._meas_vector(meas)
        self.xa = self.xa + L @ (y - C_a @ self.xa)
        x_hat, d_hat = self.xa[:nx], self.xa[nx:]
        res = mpc.solve(x_hat, self.u_prev, d_hat, self._refs(meas, refs, m, x_hat), self._y_shift(m))
        self.counts["steps"] += 1
        self.iters.append(res.iterations)  # 0 where OSQP was not needed (unconstrained optimum, active set)
        if res.max_slack > 1e-3:  # a plan that gives up a soft bound
            self.counts["soft_bound_planned_past"] += 1
        self.solve_times.append(res.solve_time_s)
        if res.solved:
            self.counts["solved"] += 1
            self.counts["solved_unconstrained"] += res.path == "unconstrained"
            self.counts["solved_active_set"] += res.path == "active set"
            self.counts["solved_daqp"] += res.path == "daqp"
            self.plan, self.plan_age = res.plan, 0
            du = res.plan[0]
        else:
            self.counts["not_solved"] += 1
            self.log.append({"t": t, "status": res.status.value, "osqp": res.osqp_status})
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
        if res.solved:
            self.max_clip = max(self.max_clip, float(np.max(np.abs(dc - du))) / 2)  # scaled range is 2
        du = dc
        self.u_prev = du
        # predict to the next sample; the depth reference moves with the trim's depth rate
        self.xa = A_a @ self.xa
        self.xa[:nx] += m.B @ du
        self.z_ref += m.z_rate * m.h
        return self._physical(du)

    def _physical(self, u_dev: np.ndarray) -> np.ndarray:
        """Commands (6,) [Table 3 units] of the current model's scaled deviation input, held
        to Table 3's limits themselves (float round-off)."""
        return physical_input(self.mpcs[self.phase].model, u_dev)

    @property
    def events(self) -> dict[str, object]:
        st = np.array(self.solve_times) * 1e3
        osqp_it = [i for i in self.iters if i > 0]
        return {**self.counts, "median_solve_ms": float(np.median(st)) if len(st) else None,
                "max_solve_ms": float(np.max(st)) if len(st) else None,
                "median_osqp_iterations": float(np.median(osqp_it)) if osqp_it else None,
                "max_clip_of_range": self.max_clip,
                "non_solved_log": self.log[:50], "switches": self.switches}
