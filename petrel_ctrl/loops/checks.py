"""The vocabulary of a design review, shared by every controller kind: a :class:`Check`
(status, the number behind it, the limit it is judged against), a :class:`Review` of one
controller for one scenario, one phase's :class:`DesignLoop` (sampled plant and LTI
controller), and the checks every closed loop gets whatever its controller
(:func:`loop_checks`: stability, disk margins at every loop break, noise to actuator,
sensor bias to steady offset, :mod:`.bias`).

Statuses: 'pass', 'warn', 'fail'; a check that could not be computed is 'fail' with the
reason (never a silent pass).  The kind-specific checks live with each kind
(:mod:`petrel_ctrl.kinds`); :mod:`petrel_ctrl.loops.review` puts them together.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg

from ..errors import InputError
from ..params import Vehicle
from ..scenario import Scenario
from ..signals import CONTROL_NAMES, STATE_INDEX
from ..trim import TrimPoint, trim_cruise, trim_glide
from .bias import bias_check_inputs
from .lti import ControllerLTI
from .margins import frequency_grid, phase_and_disk_margins
from .sensitivity import LoopAnalysis, analyse_loop, broken_loop, closed_loop

__all__ = ["DISK_FLOOR", "STATUSES", "Check", "Review", "DesignLoop", "grade", "loop_checks", "lti_screen",
           "noise_to_command", "plant_trim"]

STATUSES = ("pass", "warn", "fail")
#: disk-margin floors: (pass at or above, warn at or above)
DISK_FLOOR = (0.5, 0.3)


@dataclass(frozen=True)
class Check:
    """One check: what, of which phase, its status, the number, the limit, and why."""

    name: str
    phase: str
    status: str
    value: float | None
    limit: str
    detail: str

    def summary(self) -> dict[str, object]:
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class Review:
    """The checks of one controller's design for one scenario."""

    controller: str
    mode: str
    scenario: str
    checks: tuple[Check, ...]

    @property
    def status(self) -> str:
        """The worst status of any check ('fail' if there are none: nothing was reviewed)."""
        if not self.checks:
            return "fail"
        return max((c.status for c in self.checks), key=STATUSES.index)

    def failed(self, name: str | None = None) -> list[Check]:
        return [c for c in self.checks if c.status == "fail" and (name is None or c.name == name)]

    def summary(self) -> dict[str, object]:
        return {"controller": self.controller, "mode": self.mode, "scenario": self.scenario, "status": self.status,
                "checks": [c.summary() for c in self.checks]}


def grade(value: float, pass_at: float, warn_at: float, higher_is_better: bool = True) -> str:
    """'pass', 'warn' or 'fail' of a number against its two floors (or ceilings when
    ``higher_is_better`` is False); NaN fails, +inf is judged as a number."""
    if not math.isfinite(value) and value != math.inf:
        return "fail"
    if higher_is_better:
        return "pass" if value >= pass_at else "warn" if value >= warn_at else "fail"
    return "pass" if value <= pass_at else "warn" if value <= warn_at else "fail"


def noise_to_command(plant: control.StateSpace, ctrl: ControllerLTI, sigma: dict[str, float]) -> dict[str, float]:
    """RMS change per sample of each command [command unit] from white measurement noise of
    the given one-sigma per measurement (missing: 0), through the closed loop (stationary
    covariance by the discrete Lyapunov equation).  The plant must be strictly proper."""
    iu = [list(plant.input_labels).index(c) for c in ctrl.commands]
    iy = [list(plant.output_labels).index(m) for m in ctrl.measured]
    Ap, Bp, Cp = np.asarray(plant.A), np.asarray(plant.B)[:, iu], np.asarray(plant.C)[iy]
    if np.any(np.asarray(plant.D)[np.ix_(iy, iu)] != 0):
        raise InputError("noise_to_command: the plant has a direct feedthrough; not supported")
    F = ctrl.feedback
    Ak, Bk, Ck, Dk = (np.asarray(x) for x in (F.A, F.B, F.C, F.D))
    # u = Ck xk + Dk (Cp xp + n); xp+ = Ap xp + Bp u; xk+ = Ak xk + Bk (Cp xp + n)
    A = np.block([[Ap + Bp @ Dk @ Cp, Bp @ Ck], [Bk @ Cp, Ak]])
    B = np.vstack([Bp @ Dk, Bk])
    C = np.hstack([Dk @ Cp, Ck])
    D = Dk
    W = np.diag([sigma.get(m, 0.0) ** 2 for m in ctrl.measured])
    X = scipy.linalg.solve_discrete_lyapunov(A, B @ W @ B.T)
    var_u = C @ X @ C.T + D @ W @ D.T
    cov_1 = C @ A @ X @ C.T + C @ B @ W @ D.T  # E[u_k u_{k-1}']
    var_du = 2 * np.diag(var_u) - 2 * np.diag(cov_1)
    return {c: float(math.sqrt(max(v, 0.0))) for c, v in zip(ctrl.commands, var_du)}


def loop_checks(phase: str, plant: control.StateSpace, ctrl: ControllerLTI, sc: Scenario,
                 vehicle: Vehicle) -> tuple[list[Check], LoopAnalysis | None]:
    """Stability, disk margins and noise to actuator of one loop."""
    checks: list[Check] = []
    try:
        a = analyse_loop(plant, ctrl)
    except Exception as exc:  # noqa: BLE001  reported as a failed check with the reason
        return [Check("closed loop stable", phase, "fail", None, "spectral radius < 1",
                      f"analysis failed: {type(exc).__name__}: {exc}")], None
    checks.append(Check("closed loop stable", phase, "pass" if a.stable else "fail", a.spectral_radius,
                        "spectral radius < 1", f"{len(a.poles)} closed-loop poles; least damping {a.least_damping:.3g}"))
    p, w = DISK_FLOOR
    for c in (*a.inputs, *a.outputs):
        checks.append(Check(f"disk margin at {c.at} {c.channel}", phase, grade(c.disk.alpha, p, w), c.disk.alpha,
                            f">= {p} pass, >= {w} warn",
                            f"gain {c.disk.gain_range[0]:.3g}-{c.disk.gain_range[1]:.3g}, phase +-{c.disk.phase_deg:.3g} "
                            f"deg at {c.disk.frequency:.3g} rad/s; classical GM {c.gain_margin_db:.3g} dB, "
                            f"PM {c.phase_margin_deg:.3g} deg"))
    mi, mo = a.multiloop_input, a.multiloop_output
    checks.append(Check("multi-loop disk margin at the inputs", phase, grade(mi.alpha, p, w), mi.alpha,
                        f">= {p} pass, >= {w} warn",
                        f"all {len(ctrl.commands)} commands at once: gain {mi.gain_range[0]:.3g}-{mi.gain_range[1]:.3g}, "
                        f"phase +-{mi.phase_deg:.3g} deg at {mi.frequency:.3g} rad/s"))
    checks.append(Check("multi-loop disk margin at the outputs", phase, "pass" if mo.alpha >= w else "warn", mo.alpha,
                        f">= {w} pass, else warn",
                        f"all {len(ctrl.measured)} measurements at once: gain {mo.gain_range[0]:.3g}-"
                        f"{mo.gain_range[1]:.3g}, phase +-{mo.phase_deg:.3g} deg at {mo.frequency:.3g} rad/s"))
    if a.stable:
        try:
            dn = noise_to_command(plant, ctrl, sc.noise.sigmas())
            rates = dict(zip(CONTROL_NAMES, vehicle.actuators.rate))
            for cmd, v in dn.items():
                ratio = v / (rates[cmd] * ctrl.h)
                checks.append(Check(f"noise to {cmd}", phase, grade(ratio, 0.3, 1.0, higher_is_better=False), ratio,
                                    "RMS change per sample / rate limit per sample: <= 0.3 pass, <= 1 warn",
                                    f"{v:.3g} per sample of {ctrl.h:g} s against {rates[cmd] * ctrl.h:.3g}"))
        except Exception as exc:  # noqa: BLE001
            checks.append(Check("noise to actuator", phase, "fail", None, "", f"not computed: {exc}"))
        try:
            status, value, limit, detail = bias_check_inputs(plant, ctrl, sc)
            checks.append(Check("sensor bias to steady offset", phase, status, value, limit, detail))
        except Exception as exc:  # noqa: BLE001
            checks.append(Check("sensor bias to steady offset", phase, "fail", None, "", f"not computed: {exc}"))
    return checks, a


@dataclass(frozen=True)
class DesignLoop:
    """One phase's loop: the sampled plant and the LTI controller (see the module docstring)."""

    phase: str
    plant: control.StateSpace
    controller: ControllerLTI

    def analyse(self) -> LoopAnalysis:
        return analyse_loop(self.plant, self.controller)


def plant_trim(plant_vehicle: Vehicle, tp: TrimPoint, mode: str) -> TrimPoint:
    """The plant's trim at the design trim's specification (``mode`` 'cruise': speed and
    depth; 'glide': path angle, m0 and depth)."""
    depth = float(tp.x[STATE_INDEX["z"]])
    if mode == "cruise":
        return trim_cruise(plant_vehicle, float(tp.outputs["speed"]), depth=depth)
    return trim_glide(plant_vehicle, float(tp.outputs["path_angle"]), m0=abs(float(tp.u[0])), depth=depth)


def lti_screen(loops: list[DesignLoop]) -> dict[str, float | bool]:
    """The campaign's linear screen of discrete LTI loops (one per phase): ``max_abs_z``, the
    largest closed-loop |z| over the phases; ``stable`` when it is below 1; and the smallest
    loop-at-a-time input margins over the phases and commands, ``disk_margin`` [-] and
    ``phase_margin_deg`` [deg] (each command broken, the other loops and the estimator
    closed; the discrete loop judged up to the Nyquist frequency), both 0 when a phase's
    closed loop is unstable: an unstable loop has no margin (as :func:`analyse_loop` says)."""
    worst, dm_min, pm_min = 0.0, math.inf, math.inf
    for loop in loops:
        A_cl = np.asarray(closed_loop(loop.plant, loop.controller).A)
        if not np.all(np.isfinite(A_cl)):
            raise ValueError(f"screen: the {loop.phase} closed loop has non-finite entries")
        rho = float(np.max(np.abs(np.linalg.eigvals(A_cl))))
        worst = max(worst, rho)
        if rho >= 1.0:
            dm_min = pm_min = 0.0
            continue
        grid = frequency_grid(loop.controller.h)
        for command in loop.controller.commands:
            L = broken_loop(loop.plant, loop.controller, "input", command)
            # the crossings bracketed on the 800-point grid and refined by Brent's method on the
            # discrete loop (control.stability_margins' polynomial method loses the phase of
            # 40-state loops); the same margins to 1e-12 as on 4000 points, 6x faster
            pm, dm = phase_and_disk_margins(L, grid)
            dm_min, pm_min = min(dm_min, dm), min(pm_min, pm)
    return {"stable": worst < 1.0, "max_abs_z": worst, "disk_margin": dm_min, "phase_margin_deg": pm_min}
