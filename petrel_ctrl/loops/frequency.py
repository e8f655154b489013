"""The measured frequency response of the nonlinear model (what Simulink's ``frestimate``
does): a sampled sinusoid added to one command around a trim, the vehicle simulated, and
the first harmonic of each output taken, for several frequencies and amplitudes, beside
the exact linear prediction.

The excitation is d_k = a sin(w k h), held over each sample h (the controller's zero-order
hold), so the linear prediction is the discrete transfer at z = exp(j w h), exact for the
sampled loop:

* open loop (no controller): the command is the trim's plus d; the prediction is the
  sampled linearisation from that command to the outputs;
* closed loop (an autopilot and its LTI form, :mod:`petrel_ctrl.loops.lti`): d is added to
  the autopilot's command at the plant input (an input disturbance); the prediction is the
  closed loop from that disturbance to the outputs (:func:`disturbance_response`).

After the transient (the time the linear prediction's response takes to fall below 1e-6 of
its peak, in its first difference so that integrating outputs settle too), ``periods``
whole periods are fitted by least squares with an offset, a drift, and harmonics 1 to 3.
The first harmonic over the input's is the measured response; the root sum of squares of
harmonics 2 and 3 over the first is the harmonic distortion, a nonlinearity indicator.
Noise-free measurements.  Plant 'nonlinear' is the model's RK4 zero-order-hold step (as
:func:`petrel_ctrl.closed_loop.run` flies); 'linear' the sampled linearisation, for checking
the method itself.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import control
import numpy as np

from ..control.interface import Controller, References
from ..errors import InputError
from ..linearization import linearize
from ..signals import CONTROL_NAMES, STATE_INDEX, STATE_NAMES
from ..flight import Flight, Guard, exact_measurement
from ..validate import frequencies, integer_in, positive, real_array
from ..trim import TrimPoint
from .lti import ControllerLTI
from .sensitivity import Response, closed_loop

__all__ = ["HARMONICS", "MeasuredResponse", "disturbance_response", "measure_response"]
#: the model's own domain (finite state, |pitch| below 85 deg): a run that leaves it measures nothing
_DOMAIN = Guard()

#: harmonics fitted (the first is the response; the others the distortion)
HARMONICS = 3
_FULL = list(STATE_NAMES) + [f"{c}_actual" for c in CONTROL_NAMES]


@dataclass(frozen=True)
class MeasuredResponse:
    """Measured and predicted responses of ``outputs`` to a sinusoid on ``input``.

    Attributes
    ----------
    input : str
        The command excited (Table 3 unit).
    outputs : tuple of str
        States or ``<control>_actual`` (SI, radians).
    loop : str
        'open' or the controller's kind (e.g. 'pid cruise').
    plant : str
        'nonlinear' or 'linear'.
    omega : ndarray, shape (n_w,)
        Frequencies [rad/s].
    amplitudes : ndarray, shape (n_a,)
        Excitation amplitudes [input unit].
    measured : ndarray, shape (n_a, n_w, n_out), complex
        First harmonic of each output over the input's [output unit / input unit].
    distortion : ndarray, shape (n_a, n_w, n_out)
        Harmonics 2-3 over the first [-].
    linear : ndarray, shape (n_w, n_out), complex
        The linear prediction.
    failed : ndarray of bool, shape (n_a, n_w)
        Runs that left the model's domain (their entries NaN).
    omega_dense, linear_dense : ndarray
        The linear prediction on a dense grid around the frequencies run (for plots).
    """

    input: str
    outputs: tuple[str, ...]
    loop: str
    plant: str
    omega: np.ndarray
    amplitudes: np.ndarray
    measured: np.ndarray = field(repr=False)
    distortion: np.ndarray = field(repr=False)
    linear: np.ndarray = field(repr=False)
    failed: np.ndarray = field(repr=False)
    omega_dense: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0))
    linear_dense: np.ndarray = field(repr=False, default_factory=lambda: np.zeros((0, 0), dtype=complex))

    def departure(self) -> np.ndarray:
        """|measured - linear| / |linear| per amplitude and output, the largest over the
        frequencies, shape (n_a, n_out) (inf for a failed run)."""
        rel = np.abs(self.measured - self.linear[None]) / np.maximum(np.abs(self.linear[None]), 1e-300)
        rel = np.where(self.failed[:, :, None], np.inf, rel)
        return np.max(rel, axis=1)

    def amplitude_limit(self, threshold: float = 0.10) -> dict[str, float | None]:
        """Per output, the amplitude at which the measured response first departs from the
        linear one by ``threshold`` (interpolated between the amplitudes run; the smallest
        amplitude if already there; None if never, within the amplitudes run)."""
        dep = self.departure()
        order = np.argsort(np.abs(self.amplitudes))
        a = np.abs(self.amplitudes)[order]
        out: dict[str, float | None] = {}
        for j, name in enumerate(self.outputs):
            e = dep[order, j]
            above = np.nonzero(e > threshold)[0]
            if not len(above):
                out[name] = None
            elif above[0] == 0:
                out[name] = float(a[0])
            else:
                k = above[0]
                e1 = min(e[k], 1e6)
                out[name] = float(a[k - 1] + (threshold - e[k - 1]) * (a[k] - a[k - 1]) / (e1 - e[k - 1]))
        return out

    def summary(self) -> dict[str, object]:
        dep = self.departure()
        return {"input": self.input, "outputs": list(self.outputs), "loop": self.loop, "plant": self.plant,
                "omega_radps": self.omega.tolist(), "amplitudes": self.amplitudes.tolist(),
                "departure": {o: dep[:, j].tolist() for j, o in enumerate(self.outputs)},
                "max_distortion": {o: np.nanmax(self.distortion[:, :, j], axis=1).tolist()
                                   for j, o in enumerate(self.outputs)},
                "amplitude_at_10pct": self.amplitude_limit(0.10)}


def disturbance_response(plant: control.StateSpace, ctrl: ControllerLTI, inp: str) -> control.StateSpace:
    """The closed loop from a disturbance added to the command ``inp`` at the plant input to
    every plant output (deviations)."""
    if inp not in plant.input_labels:
        raise InputError(f"disturbance_response: {inp!r} is not a plant input {list(plant.input_labels)}")
    j = list(plant.input_labels).index(inp)
    B = np.asarray(plant.B)
    # the same plant with the disturbance as an extra input entering like the command
    P2 = control.ss(plant.A, np.hstack([B, B[:, [j]]]), plant.C, np.hstack([plant.D, np.asarray(plant.D)[:, [j]]]),
                    plant.dt, inputs=[*plant.input_labels, "dist:" + inp], outputs=list(plant.output_labels),
                    states=list(plant.state_labels))
    cl = closed_loop(P2, ctrl)
    k = list(cl.input_labels).index("dist:" + inp)
    n = len(plant.output_labels)
    return control.ss(cl.A, np.asarray(cl.B)[:, [k]], np.asarray(cl.C)[:n], np.asarray(cl.D)[:n, [k]], cl.dt,
                      inputs=["dist:" + inp], outputs=list(plant.output_labels))


def _settle_steps(G: control.StateSpace, max_steps: int) -> int:
    """Samples until the first difference of G's impulse response stays below 1e-6 of its
    peak (integrating outputs settle to a drift the fit takes up)."""
    A, B, C = (np.asarray(m) for m in (G.A, G.B, G.C))
    x = B[:, 0].copy()
    y_prev = np.zeros(C.shape[0])
    hist = []
    for _ in range(max_steps):
        y = C @ x
        hist.append(np.max(np.abs(y - y_prev)))
        y_prev = y
        x = A @ x
    hist = np.array(hist)
    peak = np.max(hist) if len(hist) else 0.0
    big = np.nonzero(hist > 1e-6 * peak)[0]
    return int(big[-1] + 1) if len(big) else 0


def _fit(t: np.ndarray, y: np.ndarray, w: float) -> tuple[complex, float]:
    """First-harmonic phasor Y (y ~ Im(Y exp(j w t))) and the distortion of y sampled at t."""
    cols = [np.ones_like(t), t - t[0]]
    for n in range(1, HARMONICS + 1):
        cols += [np.sin(n * w * t), np.cos(n * w * t)]
    X = np.column_stack(cols)
    c = np.linalg.lstsq(X, y, rcond=None)[0]
    Y = [complex(c[2 + 2 * k], c[3 + 2 * k]) for k in range(HARMONICS)]
    dist = math.sqrt(sum(abs(v) ** 2 for v in Y[1:])) / abs(Y[0]) if abs(Y[0]) > 0 else math.inf
    return Y[0], dist


def _checked(tp: TrimPoint, inp: str, outputs: Sequence[str], omega: Sequence[float], amplitudes: Sequence[float],
             h: float, controller: Controller | None, lti: ControllerLTI | None, plant: str,
             periods: int) -> tuple[float, np.ndarray, np.ndarray, int, int]:
    """:func:`measure_response`'s arguments checked: (h [s], omega [rad/s], amplitudes,
    periods, the excited command's index), or the InputError that names the bad one."""
    if inp not in CONTROL_NAMES:
        raise InputError(f"input = {inp!r}: expected one of {CONTROL_NAMES}")
    bad = [o for o in outputs if o not in _FULL]
    if bad or not outputs:
        raise InputError(f"outputs {bad or list(outputs)}: expected states or <control>_actual among {_FULL}")
    h = positive("h", h, unit="s")
    w = frequencies("omega", omega)
    if np.any(w >= math.pi / h):
        raise InputError(f"omega = {w.tolist()} rad/s: expected values in (0, {math.pi / h:.4g}) (Nyquist, h = {h:g} s)")
    a_all = real_array("amplitudes", amplitudes, lo=0.0, lo_open=True, unit=f"[{inp} unit]")
    if (controller is None) != (lti is None):
        raise InputError("measure_response: a closed loop needs both the controller and its LTI form (lti)")
    if plant not in ("nonlinear", "linear"):
        raise InputError(f"plant = {plant!r}: expected 'nonlinear' or 'linear'")
    periods = integer_in("periods", periods, 2, 10_000)
    k_in = CONTROL_NAMES.index(inp)
    lo, hi = tp.vehicle.limits.bounds(inp)
    if np.any(tp.u[k_in] + a_all > hi) or np.any(tp.u[k_in] - a_all < lo):
        raise InputError(f"amplitudes = {a_all.tolist()}: the excitation {inp} = {tp.u[k_in]:.4g} +- a leaves "
                         f"Table 3's [{lo:g}, {hi:g}]")
    return h, w, a_all, periods, k_in


def _stepper(tp: TrimPoint, lin: control.StateSpace, h: float, plant: str):
    """One sample of the plant measured on, ``step(x, u, k) -> x_next`` (full state with the
    actuators): the nonlinear model's flight step, or the sampled linearisation ``lin``
    about the trim's own motion."""
    if plant == "nonlinear":
        flight = Flight(tp.vehicle, h)
        return lambda x, u, k: np.array(flight.step(x, u)).ravel()
    x_trim = np.r_[tp.x, tp.u]
    keep = [_FULL.index(s) for s in lin.state_labels]
    Ad, Bd = np.asarray(lin.A), np.asarray(lin.B)
    # deviations about the trim's own motion: a glide trim's depth moves at V sin(-gamma)
    drift = np.zeros(len(x_trim))
    drift[_FULL.index("z")] = tp.depth_rate * h

    def step(x: np.ndarray, u: np.ndarray, k: int) -> np.ndarray:
        dev = x - (x_trim + k * drift)
        xn = x_trim + (k + 1) * drift
        xn[keep] += Ad @ dev[keep] + Bd @ (u - tp.u)
        return xn

    return step


def _fly(step, x_trim: np.ndarray, u_trim: np.ndarray, controller: Controller | None, refs: References, k_in: int,
         a: float, wk: float, h: float, n: int, iy: list[int]) -> np.ndarray | None:
    """One run: ``n`` samples with the sinusoid ``a sin(wk t)`` added to command ``k_in``
    (on the controller's commands, or on the trim's), the outputs ``iy`` recorded; None if
    the state left the model's domain."""
    x = x_trim.copy()
    if controller is not None:
        controller.start(exact_measurement(x), refs, u_trim.copy())
    Y = np.empty((n, len(iy)))
    for k in range(n):
        u = controller.step(k * h, exact_measurement(x), refs) if controller is not None else u_trim.copy()
        u = np.array(u, dtype=float)
        u[k_in] += a * math.sin(wk * k * h)
        Y[k] = x[iy]
        x = step(x, u, k)
        if _DOMAIN.violation(x) is not None:
            return None
    return Y


def measure_response(tp: TrimPoint, inp: str, outputs: Sequence[str], omega: Sequence[float],
                     amplitudes: Sequence[float], *, h: float, controller: Controller | None = None,
                     lti: ControllerLTI | None = None, refs: References | None = None, plant: str = "nonlinear",
                     periods: int = 4, max_settle: float = 3000.0) -> MeasuredResponse:
    """Measure the response to a sinusoid on command ``inp`` around ``tp`` (module docstring).

    Parameters
    ----------
    tp : TrimPoint
        The trim (its state and controls are the run's start).
    inp : str
        The command excited, one of :data:`petrel_ctrl.signals.CONTROL_NAMES`.
    outputs : sequence of str
        States or ``<control>_actual`` to measure.
    omega : sequence of float
        Frequencies [rad/s], below the Nyquist frequency pi / h.
    amplitudes : sequence of float
        Excitation amplitudes [input unit, Table 3], > 0.
    h : float
        Sample time [s] (the controller's).
    controller, lti : optional
        Closed loop: the autopilot flown (started at the trim with ``refs``) and its LTI
        form, for the prediction.  Both or neither.
    refs : References, optional
        The autopilot's references (default: the trim's depth, heading and speed).
    plant : {'nonlinear', 'linear'}
    periods : int
        Whole periods fitted after the transient (>= 2).
    max_settle : float
        Longest transient allowed for [s].

    Raises
    ------
    InputError
        For an unknown channel, a frequency at or above Nyquist, a non-positive amplitude,
        or a controller without its LTI form.
    """
    h, w, a_all, periods, k_in = _checked(tp, inp, outputs, omega, amplitudes, h, controller, lti, plant, periods)
    lin = linearize(tp, drop=("x", "y"), actuators=True, dt=h)
    iy_lin = [list(lin.output_labels).index(o) for o in outputs]
    if lti is None:
        G = control.ss(lin.A, np.asarray(lin.B)[:, [k_in]], np.asarray(lin.C)[iy_lin], np.asarray(lin.D)[iy_lin][:, [k_in]],
                       h)
    else:
        full = disturbance_response(lin, lti, inp)
        G = control.ss(full.A, full.B, np.asarray(full.C)[iy_lin], np.asarray(full.D)[iy_lin], h)
    resp_lin = Response(G)
    H_lin = resp_lin(w)[:, :, 0]
    w_dense = np.geomspace(np.min(w) / 3, min(np.max(w) * 3, 0.999 * math.pi / h), 200)
    H_dense = resp_lin(w_dense)[:, :, 0]
    settle = _settle_steps(G, int(max_settle / h))
    x_trim = np.r_[tp.x, tp.u]
    iy = [_FULL.index(o) for o in outputs]
    step = _stepper(tp, lin, h, plant)
    if refs is None:
        refs = References(depth=float(tp.x[STATE_INDEX["z"]]), heading=float(tp.x[STATE_INDEX["psi"]]),
                          speed=float(tp.x[STATE_INDEX["u"]]))
    meas_out = np.full((len(a_all), len(w), len(outputs)), np.nan, dtype=complex)
    dist = np.full((len(a_all), len(w), len(outputs)), np.nan)
    failed = np.zeros((len(a_all), len(w)), dtype=bool)
    for ia, a in enumerate(a_all):
        for iw, wk in enumerate(w):
            n_fit = math.ceil(periods * 2 * math.pi / wk / h)
            n = settle + n_fit
            Y = _fly(step, x_trim, tp.u, controller, refs, k_in, a, wk, h, n, iy)
            if Y is None:
                failed[ia, iw] = True
                continue
            t = np.arange(n) * h
            sl = slice(settle, n)
            for j in range(len(outputs)):
                Yj, dj = _fit(t[sl], Y[sl, j], wk)
                meas_out[ia, iw, j] = Yj / a
                dist[ia, iw, j] = dj
    loop = "open" if lti is None else lti.kind
    return MeasuredResponse(inp, tuple(outputs), loop, plant, w, a_all, meas_out, dist, H_lin, failed, w_dense, H_dense)
