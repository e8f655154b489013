"""A tuning target and a tuned loop, and the loop quantities designs are judged by: the
PID's transfer function and response, its noise gain, the closed loop's dominant damping,
and a PID closed on a multivariable linear model."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import control
import numpy as np

from ...analysis import Margins, frequency_response
from ...errors import InputError
from ..pid import PID, PIDGains, PIDLimits

__all__ = ["LoopTarget", "TunedLoop", "pid_tf", "close_loop_on", "noise_gain", "dominant_damping"]


@dataclass(frozen=True, kw_only=True)
class LoopTarget:
    """What a tuned loop must meet.

    Attributes
    ----------
    crossover : float, optional
        Gain-crossover frequency [rad/s]; None: the fastest the margins allow.
    phase_margin_deg : float
        Phase margin at the crossover [deg] (default 60).
    gain_margin_db : float
        Smallest gain margin accepted [dB] (default 6).
    structure : {'PID', 'PI', 'PD', 'P'}
    integral_ratio : float
        a in ki = kp wc / a: the integral zero a factor a below the crossover.
    derivative_filter : float
        N in t_f = Td / N.
    max_crossover : float
        Upper end of the automatic crossover search [rad/s].
    min_damping : float
        Damping floor of the closed-loop oscillatory poles below the Nyquist frequency
        (default 0.25): margins alone passed an integral-only glide pitch loop whose
        pendulum rang at zeta = 0.05.  0.25 keeps the cruise heading loop's design (its
        least-damped pole has zeta = 0.298; a 0.3 floor dropped its crossover from 0.4 to
        0.008 rad/s); the glide pitch loop asks for 0.3.
    max_noise_gain : float, optional
        Largest RMS gain from white measurement noise to the command (:func:`noise_gain`,
        command unit per measured unit); None: no limit.  The glide heading PID had 36 (rad
        of roll-mass angle per rad of heading) and moved the roll mass 115 rad in 2400 s of
        0.2 deg heading noise.  With a limit, a PID target may settle for its PI, and the
        measurement gets the lightest low-pass t_y (on a grid of the crossover cap's time
        scale) that meets the limit.
    """

    crossover: float | None = None
    phase_margin_deg: float = 60.0
    gain_margin_db: float = 6.0
    structure: str = "PID"
    integral_ratio: float = 5.0
    derivative_filter: float = 10.0
    max_crossover: float = 5.0
    min_damping: float = 0.25
    max_noise_gain: float | None = None

    def __post_init__(self) -> None:
        if self.structure not in ("PID", "PI", "PD", "P"):
            raise InputError(f"structure = {self.structure!r}: expected PID, PI, PD or P")
        if not 10.0 <= self.phase_margin_deg <= 89.0:
            raise InputError(f"phase_margin_deg = {self.phase_margin_deg}: expected in [10, 89]")
        if self.crossover is not None and not self.crossover > 0:
            raise InputError(f"crossover = {self.crossover}: expected > 0 rad/s")
        if not self.gain_margin_db >= 0:
            raise InputError(f"gain_margin_db = {self.gain_margin_db}: expected >= 0")
        if not 0.0 <= self.min_damping < 1.0:
            raise InputError(f"min_damping = {self.min_damping}: expected in [0, 1)")
        if self.max_noise_gain is not None and not self.max_noise_gain > 0:
            raise InputError(f"max_noise_gain = {self.max_noise_gain}: expected > 0 or None")


@dataclass(frozen=True)
class TunedLoop:
    """A tuned loop and what it achieves on the linear plant.

    Attributes
    ----------
    name : str
    gains : PIDGains
        In the loop's SI units (e.g. rad of rudder per rad of pitch).
    sign : float
        Sign of the plant gain (the gains carry it, so the loop gain is positive).
    crossover : float
        Design crossover [rad/s].
    margins : Margins
        Achieved margins (independent check, delay by Pade).
    bandwidth : float
        Closed-loop -3 dB bandwidth [rad/s] (nan if none).
    step : dict
        Closed-loop step metrics of the linear loop: rise_time_s, overshoot_pct,
        settling_time_s.
    closed_loop_poles : ndarray
    explanation : str
    plant, controller, loop : control.TransferFunction
    h : float
        Controller sample time [s] the loop was tuned for.
    """

    name: str
    gains: PIDGains
    sign: float
    crossover: float
    margins: Margins
    bandwidth: float
    step: dict[str, float]
    closed_loop_poles: np.ndarray
    explanation: str
    plant: control.TransferFunction = field(repr=False)
    controller: control.TransferFunction = field(repr=False)
    loop: control.TransferFunction = field(repr=False)
    h: float = 0.0

    @property
    def noise_gain(self) -> float:
        """Gain from measurement noise to the command (see :func:`noise_gain`)."""
        return noise_gain(self.gains.scaled(self.sign), self.crossover, self.h)

    @property
    def sensitivity_peak(self) -> float:
        """Ms = max |1 / (1 + L(j w))| up to the Nyquist frequency (1e3 rad/s for h = 0)."""
        w = np.geomspace(1e-5, math.pi / self.h if self.h > 0 else 1e3, 3000)
        return float(np.max(np.abs(1.0 / (1.0 + frequency_response(self.loop, w)))))

    def summary(self) -> dict[str, object]:
        """Gains, achieved margins, bandwidth, step metrics, closed-loop poles (SI, deg, dB)."""
        m = self.margins
        poles = sorted(self.closed_loop_poles, key=lambda z: (z.real, z.imag))
        osc = [p for p in poles if p.imag > 1e-9 and abs(p) > 0]
        return {
            "loop": self.name, "kp": self.gains.kp, "ki": self.gains.ki, "kd": self.gains.kd,
            "t_f_s": self.gains.t_f, "t_y_s": self.gains.t_y, "crossover_radps": self.crossover,
            "phase_margin_deg": m.phase_margin, "gain_margin_db": m.gain_margin_db,
            "delay_margin_s": m.delay_margin, "disk_margin": m.disk_margin,
            "bandwidth_radps": self.bandwidth, **self.step,
            "noise_gain": self.noise_gain, "sensitivity_peak": self.sensitivity_peak,
            "slowest_pole": max((p.real for p in poles), default=None),
            "least_damping": min((-p.real / abs(p) for p in osc), default=None),
            "poles": [{"re": float(p.real), "im": float(p.imag)} for p in poles if p.imag >= -1e-12],
            "explanation": self.explanation,
        }


def pid_tf(g: PIDGains) -> control.TransferFunction:
    """C(s) = (kp + ki/s + kd s/(t_f s + 1)) / (t_y s + 1), from the measurement to the command."""
    s = control.tf("s")
    c = control.tf([g.kp], [1])
    if g.ki:
        c = c + g.ki / s
    if g.kd:
        c = c + g.kd * s / (g.t_f * s + 1)
    if g.t_y:
        c = c / (g.t_y * s + 1)
    return control.tf(c)


def _C(g: PIDGains, w: float) -> complex:
    jw = 1j * w
    c = g.kp + (g.ki / jw if g.ki else 0) + (g.kd * jw / (g.t_f * jw + 1) if g.kd else 0)
    return c / (1 + jw * g.t_y)


def _integrators(G: control.TransferFunction) -> int:
    return int(np.sum(np.abs(G.poles()) < 1e-7))


def _plant_sign(G: control.TransferFunction) -> float:
    k = _integrators(G)
    w = 1e-5
    g = complex(frequency_response(G, np.array([w]))[0]) * (1j * w) ** k
    return 1.0 if g.real >= 0 else -1.0


def noise_gain(g: PIDGains, wc: float, h: float) -> float:
    """RMS gain from white measurement noise to the command, sigma_u / sigma_y.

    Exact for the discrete PID as :class:`petrel_ctrl.control.pid.PID` runs it at sample
    time h: the root sum of squares of its impulse response with the integral left out
    (white noise through an integrator is a random walk, which the closed loop removes).
    1 for a unit P controller; the derivative (here on the measured angle itself: one taken
    from a gyro sees the gyro's noise instead) and the low-pass t_y act through it.  For
    h = 0 the continuous counterpart over 1e3 wc.
    """
    if h <= 0:
        w_hi = 1e3 * wc
        w = np.linspace(wc / 10, w_hi, 4000)
        pd = dataclasses.replace(g, ki=0.0)
        return float(math.sqrt(np.trapezoid([abs(_C(pd, x)) ** 2 for x in w], w) / w_hi))
    pid = PID(dataclasses.replace(g, ki=0.0), PIDLimits(anti_windup="none"), h)
    pid.reset(y=0.0)
    n = int(20 * (max(g.t_y, g.t_f) + h) / h) + 2
    u = [pid.step(0.0, 1.0 if k == 0 else 0.0) for k in range(n)]
    return float(math.sqrt(sum(x * x for x in u)))


def dominant_damping(poles: np.ndarray, h: float) -> float:
    """Least damping ratio of the closed-loop oscillatory poles below the Nyquist frequency
    pi / h [rad/s] (all of them for h = 0), 1 if none.  Faster poles are the delay's Pade
    approximant, not modes a sampled loop can show."""
    w_max = math.pi / h if h > 0 else math.inf
    osc = [p for p in poles if p.imag > 1e-9 and abs(p) < w_max]
    return float(min((-p.real / abs(p) for p in osc), default=1.0))

def _delayed_response(Gs: control.TransferFunction, wc: float, h: float) -> complex:
    """G(j wc) with the zero-order hold's half-sample delay."""
    return complex(frequency_response(Gs, np.array([wc]))[0]) * np.exp(-1j * wc * h / 2)


def close_loop_on(sys: control.StateSpace, inp: str, meas: str, C: control.TransferFunction,
                  ref_name: str) -> control.StateSpace:
    """Close ``inp = C (r - meas)`` around the multivariable linear model ``sys``.

    Returns a state-space model whose input ``ref_name`` is the loop's set point, replacing
    ``inp`` (the other inputs kept), with all of ``sys``'s outputs: the plant an outer loop
    sees.  Built by ``control.interconnect`` (4 ms against 0.35 ms for the hand-written
    block algebra it replaced, once per design; the two agree to 3e-14 in the outer loop's
    frequency response).
    """
    if inp not in sys.input_labels or meas not in sys.output_labels:
        raise InputError(f"close_loop_on: {inp!r} must be an input and {meas!r} an output of the model "
                         f"(inputs {list(sys.input_labels)}, outputs {list(sys.output_labels)})")
    if np.any(np.abs(np.asarray(sys.D)[list(sys.output_labels).index(meas)]) > 0):
        raise InputError(f"close_loop_on: output {meas!r} has direct feedthrough; not supported")
    Cs = control.ss(C)
    ctrl = control.ss(Cs.A, Cs.B, Cs.C, Cs.D, inputs=["e"], outputs=[inp],
                      states=[f"{inp}_pid{k}" for k in range(Cs.nstates)], name="controller")
    error = control.summing_junction(inputs=[ref_name, f"-{meas}"], output="e", name="error")
    plant = control.ss(sys.A, sys.B, sys.C, sys.D, inputs=list(sys.input_labels),
                       outputs=list(sys.output_labels), states=list(sys.state_labels), name="plant")
    others = [n for n in sys.input_labels if n != inp]
    return control.interconnect([plant, ctrl, error], inplist=[ref_name, *others], outlist=list(sys.output_labels),
                                inputs=[ref_name, *others], outputs=list(sys.output_labels))
