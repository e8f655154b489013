"""SISO design channels of a linearisation: transfer functions (pole-zero cancelled),
frequency responses and stability margins."""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np

from ..errors import InputError
from ..linearization import linearize
from ..trim import TrimPoint
from .modal import _sample_time

__all__ = ["Channel", "CHANNELS", "channels", "siso", "frequency_response", "Margins", "margins", "disk_margin_curve",
           "batched_response", "disk_margin_of"]


#: Design channels (input, output) per operating mode (issue 4).
CHANNELS: dict[str, tuple[tuple[str, str], ...]] = {
    "cruise": (("delta_h", "theta"), ("delta_h", "z"), ("delta_v", "r"), ("delta_v", "psi"),
               ("n", "u")),
    "glide": (("lp", "theta"), ("m0", "path_angle"), ("m0", "depth_rate"), ("gamma_r", "r"),
              ("gamma_r", "psi")),
}


@dataclass(frozen=True)
class Channel:
    """A single-input single-output design channel at a trim point.

    ``tf`` is the transfer function (SI units, radians) with its uncontrollable and
    unobservable modes cancelled, and pole-zero pairs closer than 0.1 % cancelled where
    that changes the frequency response by less than 0.1 % over 1e-3..1e2 rad/s;
    ``dc_gain`` is None when the channel integrates (a pole at 0).
    """

    input: str
    output: str
    tf: control.TransferFunction
    poles: np.ndarray
    zeros: np.ndarray
    dc_gain: float | None

    @property
    def name(self) -> str:
        return f"{self.input} -> {self.output}"


def _invariant_zeros(A: np.ndarray, b: np.ndarray, c: np.ndarray, d: float) -> np.ndarray:
    """Finite invariant zeros of (A, b, c, d), by python-control (the Rosenbrock pencil's
    generalised eigenvalues; an infinite zero's large finite round-off, |z| >= 1e8, dropped)."""
    z = control.ss(A, b, c, [[d]]).zeros()
    return z[np.isfinite(z) & (np.abs(z) < 1e8)]


def _cancel(poles: np.ndarray, zeros: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """Remove pole-zero pairs closer than tol * max(1, |p|) (uncontrollable/unobservable modes)."""
    p, z = list(poles), list(zeros)
    for zz in list(z):
        if not p:
            break
        d = [abs(pp - zz) for pp in p]
        k = int(np.argmin(d))
        if d[k] < tol * max(1.0, abs(p[k])):
            p.pop(k)
            z.remove(zz)
    return np.array(p), np.array(z)


def siso(sys: control.StateSpace, inp: str, out: str) -> control.TransferFunction:
    """Minimal SISO transfer function from poles, invariant zeros and the gain at a test point.

    Decoupling zeros of uncontrollable or unobservable modes coincide with their poles to
    round-off (both come from the same matrices) and cancel; this avoids both ss2tf's
    ill-conditioned polynomials and a slycot-only state-space minreal.  Continuous models
    only (the poles and zeros are s-plane values); a discrete model is an :class:`InputError`.
    """
    if _sample_time(sys):
        raise InputError(f"siso: the model is discrete (dt = {sys.dt} s); design channels are "
                         "built from the continuous linearisation (linearize(tp) without dt)")
    for what, name, have in (("input", inp, sys.input_labels), ("output", out, sys.output_labels)):
        if name not in have:
            raise InputError(f"siso: {what} {name!r} is not in the model; expected one of {list(have)}")
    i = list(sys.input_labels).index(inp)
    o = list(sys.output_labels).index(out)
    A, b = np.asarray(sys.A), np.asarray(sys.B)[:, [i]]
    c, d = np.asarray(sys.C)[[o], :], float(np.asarray(sys.D)[o, i])
    n = A.shape[0]

    def G(s: complex) -> complex:
        return complex((c @ np.linalg.solve(s * np.eye(n) - A, b))[0, 0] + d)

    def build(poles: np.ndarray, zeros: np.ndarray) -> control.TransferFunction:
        s0 = 0.37 + 0.61j  # a point away from the poles and zeros of these models
        k = G(s0) * np.prod(s0 - poles) / (np.prod(s0 - zeros) if len(zeros) else 1.0)
        num = k * np.poly(zeros) if len(zeros) else np.array([k])
        return control.tf(np.real(num), np.real(np.poly(poles)), inputs=inp, outputs=out,
                          name=f"{inp}_to_{out}")

    p_all, z_all = np.linalg.eigvals(A), _invariant_zeros(A, b, c, d)
    exact = build(*_cancel(p_all, z_all, 1e-6))
    # Near-cancelling pairs (e.g. lateral modes seen weakly through the propeller-torque
    # roll in n -> u) are cancelled too when that moves the response by < 0.1 %.
    reduced = build(*_cancel(p_all, z_all, 1e-3))
    w = np.geomspace(1e-3, 1e2, 200)
    ref = np.array([G(1j * x) for x in w])
    if np.max(np.abs(frequency_response(reduced, w) - ref) / np.maximum(np.abs(ref), 1e-300)) < 1e-3:
        return reduced
    return exact


def channels(tp: TrimPoint, mode: str | None = None) -> list[Channel]:
    """The design channels of :data:`CHANNELS` at a trim point.

    ``mode`` is 'cruise' or 'glide'; default: 'cruise' when the propeller turns.
    """
    if mode is None:
        mode = "cruise" if tp.u[3] != 0.0 else "glide"
    if mode not in CHANNELS:
        raise InputError(f"mode = {mode!r}; expected one of {sorted(CHANNELS)}")
    sys = linearize(tp, drop=("x", "y"))
    out = []
    for inp, o in CHANNELS[mode]:
        tf = siso(sys, inp, o)
        p, z = tf.poles(), tf.zeros()
        integrating = np.any(np.abs(p) < 1e-7)
        dc = None if integrating else float(np.real(tf(0)))
        out.append(Channel(inp, o, tf, p, z, dc))
    return out


def _check_siso(what: str, sys: control.LTI) -> None:
    if (sys.ninputs, sys.noutputs) != (1, 1):
        raise InputError(f"{what}: the system has {sys.ninputs} inputs and {sys.noutputs} outputs; "
                         "expected a single-input single-output loop")


def _checked_omega(what: str, omega: np.ndarray) -> np.ndarray:
    expected = "expected a frequency or a 1-D array of finite frequencies >= 0 [rad/s]"
    try:
        w = np.atleast_1d(np.asarray(omega))  # a scalar frequency too
    except (TypeError, ValueError):  # a ragged nesting
        raise InputError(f"{what}: omega = {omega!r}; {expected}") from None
    # integers or floats only: a float conversion would read '1.5' and True as numbers
    real = np.issubdtype(w.dtype, np.integer) or np.issubdtype(w.dtype, np.floating)
    if not real or w.ndim != 1 or not np.all(np.isfinite(w)) or np.any(w < 0):
        raise InputError(f"{what}: omega = {np.array2string(w, threshold=8)}; {expected}")
    return w


def frequency_response(sys: control.LTI, omega: np.ndarray) -> np.ndarray:
    """Complex response of a SISO system at omega [rad/s], shape (len(omega),).

    G(j omega) for a continuous system, G(exp(j omega dt)) for a discrete one (whose
    response is defined up to the Nyquist frequency pi / dt; beyond it is an error).
    A system that is not SISO, or an omega that is not finite and >= 0, is an :class:`InputError`.
    """
    _check_siso("frequency_response", sys)
    w = _checked_omega("frequency_response", omega)
    dt = _sample_time(sys)
    if dt:
        if np.any(w > math.pi / dt * (1 + 1e-12)):
            raise InputError(f"frequency_response: omega up to {w.max():.4g} rad/s is past the Nyquist "
                             f"frequency pi/dt = {math.pi / dt:.4g} rad/s of the discrete model")
        return np.asarray(sys(np.exp(1j * w * dt))).reshape(-1)
    return np.asarray(sys(1j * w)).reshape(-1)


@dataclass(frozen=True)
class Margins:
    """Stability margins of a loop transfer function L (negative feedback).

    gain_margin [-] (inf if the phase never crosses -180 deg), phase_margin [deg],
    delay_margin [s] (0 when the phase margin is not positive, inf without a gain
    crossover), and the disk margin alpha_max [-] with its gain range [-].
    Crossover frequencies in rad/s (nan where there is none).
    """

    gain_margin: float
    phase_margin: float
    delay_margin: float
    w_gain_crossover: float
    w_phase_crossover: float
    disk_margin: float
    disk_gain_range: tuple[float, float]

    @property
    def gain_margin_db(self) -> float:
        return 20 * math.log10(self.gain_margin) if self.gain_margin > 0 else -math.inf


def batched_response(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, x: np.ndarray) -> np.ndarray:
    """C (x I - A)^-1 B + D at each complex point of ``x`` (s = j w, or z = exp(j w dt)),
    shape (len(x), n_outputs, n_inputs): batched solves, 256 points at a time (the stack of
    (n, n) systems stays small)."""
    out = np.empty((len(x), C.shape[0], B.shape[1]), dtype=complex)
    out[:] = D
    if A.shape[0]:
        eye = np.eye(A.shape[0])
        for k in range(0, len(x), 256):
            xs = x[k:k + 256]
            out[k:k + 256] += C @ np.linalg.solve(xs[:, None, None] * eye - A, B)
    return out


def disk_margin_curve(loop: control.LTI, omega: np.ndarray) -> np.ndarray:
    """Balanced (skew 0) disk margin of a SISO loop at each frequency [rad/s]:
    alpha(w) = 1 / |S - 1/2| = 2 |1 + L| / |1 - L|, as :func:`control.disk_margins` gives.

    L is evaluated with one batched solve over the grid (python-control evaluates the closed
    loop point by point in Python: 0.2 s for 4000 points, 90 % of a robust screen's time).
    A loop that is not SISO, an omega that is not finite and >= 0, or a pole of L on the
    grid is an :class:`InputError`.
    """
    _check_siso("disk_margin_curve", loop)
    w = _checked_omega("disk_margin_curve", omega)
    sys = control.ss(loop)
    A, B, C, D = sys.A, sys.B, sys.C, sys.D  # control.ss holds them as float64 arrays
    dt = _sample_time(loop)
    try:
        L = batched_response(A, B, C, D, np.exp(1j * w * dt) if dt else 1j * w)[:, 0, 0]
    except np.linalg.LinAlgError:
        raise InputError("disk_margin_curve: the loop has a pole on the frequency grid (an integrator "
                         "at omega = 0, or an undamped mode); evaluate it at frequencies away from "
                         "its poles") from None
    return disk_margin_of(L)


def disk_margin_of(L: np.ndarray) -> np.ndarray:
    """Balanced disk margin 2 |1 + L| / |1 - L| [-] of a SISO loop's frequency response
    values ``L`` (inf where L = 1)."""
    with np.errstate(divide="ignore"):
        return 2 * np.abs(1 + L) / np.abs(1 - L)


def margins(loop: control.LTI) -> Margins:
    """Gain, phase, delay and disk margins of a SISO loop transfer function L (continuous, or
    discrete with its sample time: then judged on the unit circle, up to pi / dt)."""
    _check_siso("margins", loop)
    gm, pm, _, wpc, wgc, _ = control.stability_margins(loop)
    wgc = float(wgc) if np.isfinite(wgc) else math.nan
    pm = float(pm)
    # the delay that closes the phase margin at the crossover: 0 when there is none to close
    # (pm <= 0: the loop tolerates no delay; it had been reported as infinite), infinite
    # only without a gain crossover
    delay = math.radians(max(pm, 0.0)) / wgc if np.isfinite(wgc) and wgc > 0 else math.inf
    dt = _sample_time(loop)
    omega = np.geomspace(1e-4, math.pi / dt if dt else 1e3, 4000)
    dm = float(np.min(disk_margin_curve(loop, omega)))
    lo, hi = (1 - dm / 2) / (1 + dm / 2), (1 + dm / 2) / (1 - dm / 2) if dm < 2 else math.inf
    return Margins(float(gm), pm, float(delay), wgc,
                   float(wpc) if np.isfinite(wpc) else math.nan, dm, (float(lo), float(hi)))
