"""Loop analysis of a plant and controller pair: the closed loop's poles, the sensitivity S
and complementary sensitivity T at the plant inputs and outputs, loop-at-a-time classical
and disk margins at every input and output, and the multi-loop disk margin (simultaneous
perturbations of all inputs, or all outputs).

Conventions.  The controller's feedback part K_y maps the plant's measured outputs to its
commands (u = K_y y + K_r r, deviations); the loop broken at the plant input is
L_i = -K_y P, at the output L_o = -P K_y (negative feedback: the closed loop is
(I + L)^-1).  Discrete systems are evaluated on the unit circle z = exp(j w h) for
0 < w < pi / h [rad/s]; continuous ones at s = j w.

* The margins (classical, disk, the mu bound) are :mod:`.margins`'s.
* An unstable closed loop has no margin: its disk margins are 0 and its verdict says so.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import control
import numpy as np

from ..errors import InputError
from .lti import ControllerLTI
from .margins import (DiskMargin, Response, classical_margins, disk_margin, evaluate, frequency_grid, mu_upper,
                      phase_and_disk_margins)

__all__ = [
    "ChannelMargins",
    "DiskMargin",
    "LoopAnalysis",
    "Response",
    "analyse_loop",
    "broken_loop",
    "phase_and_disk_margins",
    "classical_margins",
    "closed_loop",
    "disk_margin",
    "evaluate",
    "frequency_grid",
    "mu_upper",
]


@dataclass(frozen=True)
class ChannelMargins:
    """Loop-at-a-time margins of one broken channel (the others closed).

    Attributes
    ----------
    at : {'input', 'output'}
    channel : str
        The command (input) or measurement (output) broken.
    gain_margin : float
        Classical gain margin [-] (see the module docstring; inf if the loop never crosses
        the negative real axis).
    phase_margin_deg : float
        Classical phase margin [deg] (inf if |l| never crosses 1).
    phase_crossover, gain_crossover : float
        Their frequencies [rad/s] (nan if none).
    disk : DiskMargin
    """

    at: str
    channel: str
    gain_margin: float
    phase_margin_deg: float
    phase_crossover: float
    gain_crossover: float
    disk: DiskMargin

    @property
    def gain_margin_db(self) -> float:
        return 20 * math.log10(self.gain_margin) if 0 < self.gain_margin < math.inf else \
            (math.inf if self.gain_margin == math.inf else -math.inf)

    def summary(self) -> dict[str, object]:
        return {"at": self.at, "channel": self.channel, "gain_margin_db": self.gain_margin_db,
                "phase_margin_deg": self.phase_margin_deg, "gain_crossover_radps": self.gain_crossover,
                "phase_crossover_radps": self.phase_crossover, "disk_margin": self.disk.alpha,
                "disk_gain_range": list(self.disk.gain_range), "disk_phase_deg": self.disk.phase_deg,
                "disk_frequency_radps": self.disk.frequency}


@dataclass(frozen=True)
class LoopAnalysis:
    """What :func:`analyse_loop` finds (frequencies in rad/s; poles as z for a discrete loop).

    ``verdict``: 'stable' (every closed-loop pole inside the unit circle, or in the open
    left half plane for a continuous loop), 'unstable', or 'incomplete' (nothing could be
    judged: a non-finite model).  ``sigma``: the largest singular value of S and T at the
    inputs and outputs on ``omega``.
    """

    kind: str
    h: float
    poles: np.ndarray
    verdict: str
    spectral_radius: float
    least_damping: float
    omega: np.ndarray = field(repr=False)
    sigma: dict[str, np.ndarray] = field(repr=False)
    peaks: dict[str, float]
    inputs: tuple[ChannelMargins, ...]
    outputs: tuple[ChannelMargins, ...]
    multiloop_input: DiskMargin
    multiloop_output: DiskMargin
    #: at the peak of S at the outputs: (frequency [rad/s], the measurement a disturbance
    #: there enters most, the measurement it shows most in), from S's top singular vectors
    output_peak_direction: tuple[float, str, str] = (math.nan, "", "")

    @property
    def stable(self) -> bool:
        return self.verdict == "stable"

    @property
    def smallest_disk_margin(self) -> float:
        """The smallest of every loop-at-a-time and multi-loop disk margin [-]."""
        return min([c.disk.alpha for c in (*self.inputs, *self.outputs)]
                   + [self.multiloop_input.alpha, self.multiloop_output.alpha])

    def summary(self) -> dict[str, object]:
        """Machine-readable summary (SI, deg, dB; poles as continuous equivalents ln z / h)."""
        ce = _continuous(self.poles, self.h)
        return {"kind": self.kind, "sample_time_s": self.h, "verdict": self.verdict,
                "spectral_radius": self.spectral_radius, "least_damping": self.least_damping,
                "slowest_pole_real": float(np.max(ce.real)) if len(ce) else None,
                "peaks": dict(self.peaks),
                "inputs": [c.summary() for c in self.inputs], "outputs": [c.summary() for c in self.outputs],
                "multiloop_input_disk_margin": self.multiloop_input.alpha,
                "multiloop_input_gain_range": list(self.multiloop_input.gain_range),
                "multiloop_input_phase_deg": self.multiloop_input.phase_deg,
                "multiloop_output_disk_margin": self.multiloop_output.alpha,
                "multiloop_output_gain_range": list(self.multiloop_output.gain_range),
                "multiloop_output_phase_deg": self.multiloop_output.phase_deg,
                "output_peak_frequency_radps": self.output_peak_direction[0],
                "output_peak_from": self.output_peak_direction[1], "output_peak_to": self.output_peak_direction[2]}


# --- evaluation -------------------------------------------------------------------------------


def _continuous(poles: np.ndarray, h: float) -> np.ndarray:
    p = np.asarray(poles, dtype=complex)
    if not h:
        return p
    with np.errstate(divide="ignore", invalid="ignore"):  # a pole at z = 0 (a pure delay): -inf
        return np.log(p) / h


# --- interconnection --------------------------------------------------------------------------


def _check_pair(plant: control.StateSpace, ctrl: ControllerLTI) -> None:
    missing_u = [c for c in ctrl.commands if c not in plant.input_labels]
    missing_y = [m for m in ctrl.measured if m not in plant.output_labels]
    if missing_u or missing_y:
        raise InputError(f"loop analysis: the plant lacks the controller's commands {missing_u} or measurements "
                         f"{missing_y} (plant inputs {list(plant.input_labels)}, outputs {list(plant.output_labels)})")
    if not math.isclose(float(plant.dt or 0.0), ctrl.h, rel_tol=1e-12):
        raise InputError(f"loop analysis: plant sample time {plant.dt} s differs from the controller's {ctrl.h} s")


def _plant_part(plant: control.StateSpace, ctrl: ControllerLTI) -> control.StateSpace:
    """The plant from the controller's commands to its measurements."""
    iu = [list(plant.input_labels).index(c) for c in ctrl.commands]
    iy = [list(plant.output_labels).index(m) for m in ctrl.measured]
    return control.ss(plant.A, np.asarray(plant.B)[:, iu], np.asarray(plant.C)[iy], np.asarray(plant.D)[np.ix_(iy, iu)],
                      plant.dt, inputs=list(ctrl.commands), outputs=list(ctrl.measured),
                      states=list(plant.state_labels), name="plant")


def closed_loop(plant: control.StateSpace, ctrl: ControllerLTI) -> control.StateSpace:
    """The closed loop from the controller's references to the plant's outputs and the
    commands (deviations)."""
    _check_pair(plant, ctrl)
    P = control.ss(plant.A, plant.B, plant.C, plant.D, plant.dt, inputs=list(plant.input_labels),
                   outputs=list(plant.output_labels), states=list(plant.state_labels), name="plant")
    # commands the controller does not drive stay at their trim (inputs held at 0)
    held = [u for u in plant.input_labels if u not in ctrl.commands]
    K = control.ss(ctrl.sys.A, ctrl.sys.B, ctrl.sys.C, ctrl.sys.D, ctrl.sys.dt, inputs=list(ctrl.sys.input_labels),
                   outputs=[f"{c}" for c in ctrl.commands], states=list(ctrl.sys.state_labels), name="controller")
    outs = [*plant.output_labels] + [f"cmd:{c}" for c in ctrl.commands]
    sys = control.interconnect([P, K], inplist=[*ctrl.references, *held], outlist=[*plant.output_labels,
                                                                                *ctrl.commands],
                               inputs=[*ctrl.references, *held], outputs=outs, check_unused=False)
    return sys


def broken_loop(plant: control.StateSpace, ctrl: ControllerLTI, at: str, channel: str) -> control.StateSpace:
    """The SISO loop l seen when one channel is broken and every other loop is closed, in
    the negative-feedback convention (the channel's closed loop is 1 / (1 + l)).

    ``at='input'``: ``channel`` a command; l = -(command computed) / (command applied).
    ``at='output'``: ``channel`` a measurement; l = -(measurement returned) / (measurement
    fed to the controller)."""
    _check_pair(plant, ctrl)
    P, Ky = _plant_part(plant, ctrl), ctrl.feedback
    if at == "input":
        if channel not in ctrl.commands:
            raise InputError(f"broken_loop: channel {channel!r} is not a command {list(ctrl.commands)}")
        Pi = [c if c != channel else "brk:in" for c in ctrl.commands]
        Ko = [c if c != channel else "brk:out" for c in ctrl.commands]
        P2 = control.ss(P.A, P.B, P.C, P.D, P.dt, inputs=Pi, outputs=list(P.output_labels), name="plant")
        K2 = control.ss(Ky.A, Ky.B, Ky.C, Ky.D, Ky.dt, inputs=list(Ky.input_labels), outputs=Ko, name="controller")
    elif at == "output":
        if channel not in ctrl.measured:
            raise InputError(f"broken_loop: channel {channel!r} is not a measurement {list(ctrl.measured)}")
        Po = [m if m != channel else "brk:out" for m in ctrl.measured]
        Ki = [m if m != channel else "brk:in" for m in ctrl.measured]
        P2 = control.ss(P.A, P.B, P.C, P.D, P.dt, inputs=list(P.input_labels), outputs=Po, name="plant")
        K2 = control.ss(Ky.A, Ky.B, Ky.C, Ky.D, Ky.dt, inputs=Ki, outputs=list(Ky.output_labels), name="controller")
    else:
        raise InputError(f"broken_loop: at = {at!r}: expected 'input' or 'output'")
    sys = control.interconnect([P2, K2], inplist=["brk:in"], outlist=["brk:out"], inputs=["brk:in"],
                               outputs=["brk:out"], check_unused=False)
    return control.ss(sys.A, sys.B, -np.asarray(sys.C), -np.asarray(sys.D), sys.dt, name=f"L {at} {channel}")


# --- margins ----------------------------------------------------------------------------------


def _channel(S: np.ndarray, j: int, omega: np.ndarray, loop: control.StateSpace, at: str, name: str,
             stable: bool) -> ChannelMargins:
    gm, pm, wpc, wgc = classical_margins(loop)
    resp = Response(loop)
    # S_jj = 1 / (1 + l_j): the broken loop evaluates it anywhere, for the peak's refinement
    dm = disk_margin(S[:, j:j + 1, j:j + 1], omega, lambda w: 1.0 / (1.0 + resp(np.array([w]))[0])) if stable \
        else DiskMargin.of(0.0, math.nan)
    return ChannelMargins(at, name, gm, pm, wpc, wgc, dm)


# --- the analysis -----------------------------------------------------------------------------


def analyse_loop(plant: control.StateSpace, ctrl: ControllerLTI, *, omega: np.ndarray | None = None,
                 channels_in: Sequence[str] | None = None, channels_out: Sequence[str] | None = None) -> LoopAnalysis:
    """Closed-loop poles, S and T at the plant inputs and outputs, loop-at-a-time and
    multi-loop margins of ``ctrl`` closed on ``plant`` (module docstring).

    ``plant``: discrete at the controller's sample time (:func:`petrel_ctrl.loops.sampled_plant`),
    with the controller's commands among its inputs and its measurements among its outputs.
    ``channels_in`` / ``channels_out``: the commands and measurements to break one at a time
    (default all).  ``omega`` [rad/s]: the grid (default :func:`frequency_grid`).
    """
    _check_pair(plant, ctrl)
    h = ctrl.h
    w = frequency_grid(h) if omega is None else np.asarray(omega, dtype=float)
    cl = closed_loop(plant, ctrl)
    A = np.asarray(cl.A)
    if not np.all(np.isfinite(A)):
        raise InputError("loop analysis: the closed loop has non-finite entries (is the plant's trim valid?)")
    poles = np.linalg.eigvals(A)
    rho = float(np.max(np.abs(poles))) if len(poles) else 0.0
    stable = rho < 1.0 if h else bool(np.max(poles.real) < 0)
    ce = _continuous(poles, h)
    w_nyq = math.pi / h if h else math.inf
    osc = [p for p in ce if p.imag > 1e-9 and abs(p.imag) < w_nyq * (1 - 1e-9)]
    zeta = float(min((-p.real / abs(p) for p in osc), default=1.0))
    Pf = evaluate(_plant_part(plant, ctrl), w)          # (nw, ny, nu)
    Kf = evaluate(ctrl.feedback, w)                     # (nw, nu, ny)
    nu, ny = len(ctrl.commands), len(ctrl.measured)
    Li = -Kf @ Pf
    Lo = -Pf @ Kf
    Si = np.linalg.inv(np.eye(nu)[None] + Li)
    So = np.linalg.inv(np.eye(ny)[None] + Lo)
    Ti, To = np.eye(nu)[None] - Si, np.eye(ny)[None] - So
    sig = {k: np.linalg.norm(M, ord=2, axis=(1, 2)) for k, M in (("S_input", Si), ("T_input", Ti),
                                                                 ("S_output", So), ("T_output", To))}
    peaks = {k: float(np.max(v)) for k, v in sig.items()}
    cin = list(ctrl.commands) if channels_in is None else list(channels_in)
    cout = list(ctrl.measured) if channels_out is None else list(channels_out)
    for name, chosen, valid in (("channels_in", cin, ctrl.commands), ("channels_out", cout, ctrl.measured)):
        # no channel to break leaves no margin to compute (the multi-loop one included)
        bad = [c for c in chosen if c not in valid]
        if bad or not chosen or len(set(chosen)) != len(chosen):
            raise InputError(f"{name} = {chosen}: expected distinct names among {list(valid)}, at least one")
    ins = tuple(_channel(Si, list(ctrl.commands).index(c), w, broken_loop(plant, ctrl, "input", c), "input", c, stable)
                for c in cin)
    outs = tuple(_channel(So, list(ctrl.measured).index(m), w, broken_loop(plant, ctrl, "output", m), "output", m,
                          stable) for m in cout)
    none = DiskMargin.of(0.0, math.nan)
    rP, rK = Response(_plant_part(plant, ctrl)), Response(ctrl.feedback)

    def S_in(x: float) -> np.ndarray:
        return np.linalg.inv(np.eye(nu) - rK(np.array([x]))[0] @ rP(np.array([x]))[0])

    # at the outputs only the measurements broken one at a time are perturbed together
    iy = [list(ctrl.measured).index(m) for m in cout]

    def S_out(x: float) -> np.ndarray:
        return np.linalg.inv(np.eye(ny) - rP(np.array([x]))[0] @ rK(np.array([x]))[0])[np.ix_(iy, iy)]

    mli = disk_margin(Si, w, S_in) if stable else none
    mlo = disk_margin(So[:, iy][:, :, iy], w, S_out) if stable else none
    k = int(np.argmax(sig["S_output"]))
    U, _, Vh = np.linalg.svd(So[k])
    direction = (float(w[k]), ctrl.measured[int(np.argmax(np.abs(Vh[0])))], ctrl.measured[int(np.argmax(np.abs(U[:, 0])))])
    return LoopAnalysis(ctrl.kind, h, poles, "stable" if stable else "unstable", rho, zeta, w, sig, peaks, ins, outs,
                        mli, mlo, direction)
