"""Linear analysis at trim points: modes, controllability, design channels, margins and the
validity of the linearisation.  Results are dataclasses; nothing here plots.

Conventions: eigenvalues in 1/s, natural frequency in rad/s, damping ratio dimensionless,
time constants and periods in s; frequency responses over omega in rad/s.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg

from .errors import InputError, SimulationError
from .linearization import linearize
from .signals import CONTROL_NAMES, STATE_NAMES, STATE_UNITS
from .simulate import Segment, simulate
from .trim import TrimPoint

__all__ = [
    "MODE_GROUPS",
    "STATE_SCALES",
    "Mode",
    "modes",
    "Reachability",
    "controllability",
    "observability",
    "Channel",
    "CHANNELS",
    "channels",
    "siso",
    "frequency_response",
    "Margins",
    "margins",
    "Validity",
    "linear_validity",
]

#: States each mode label is built from (participation summed over the group).
MODE_GROUPS: dict[str, tuple[str, ...]] = {
    "surge": ("u",),
    "heave": ("w",),
    "pitch": ("q", "theta"),
    "roll": ("p", "phi"),
    "sway": ("v",),
    "yaw": ("r",),
    "heading": ("psi",),
    "depth": ("z",),
}
_ZERO = 1e-8  # |lambda| below this [1/s] is a pure integrator (heading, depth, position)


@dataclass(frozen=True)
class Mode:
    """One eigenvalue of a linear model (a conjugate pair is reported once, im > 0).

    For a discrete-time model (sample time ``dt`` > 0) the z-plane eigenvalue is ``z`` and
    ``eigenvalue`` is its continuous-time equivalent ln(z) / dt, from which the frequency,
    damping and time constant are taken; stability is judged in the z-plane, |z| < 1.

    Attributes
    ----------
    eigenvalue : complex
        [1/s] (continuous equivalent for a discrete model; -inf for z = 0).
    wn : float
        Natural frequency |lambda| [rad/s].
    zeta : float
        Damping ratio -re / |lambda| (1 for a stable real mode, -1 unstable real).
    time_constant : float
        1 / |re| [s] (inf for an integrator).
    period : float or None
        2 pi / im [s] for an oscillatory mode.
    label : str
        What the mode moves (see :func:`modes`); 'UNSTABLE ...' when re > 0.
    participation : dict of str -> float
        Participation factor of each state, summing to 1.
    """

    eigenvalue: complex
    wn: float
    zeta: float
    time_constant: float
    period: float | None
    label: str
    participation: dict[str, float]
    z: complex | None = None
    dt: float = 0.0

    @property
    def stable(self) -> bool:
        """Asymptotically stable: re < 0 [1/s], or |z| < 1 for a discrete model."""
        if self.z is not None:
            return abs(self.z) < 1.0
        return self.eigenvalue.real < 0.0

    @property
    def integrator(self) -> bool:
        """A pure integrator (|lambda| < 1e-8 1/s; for a discrete model |ln z| / dt < 1e-8)."""
        return abs(self.eigenvalue) < _ZERO


def _label(lam: complex, group: Mapping[str, float], unstable: bool | None = None) -> str:
    """Name a mode by what its eigenvector moves (participation per state group).

    ``unstable`` overrides the sign test on ``lam`` (a discrete mode is judged by |z|).
    """
    g = dict(group)
    if abs(lam) < _ZERO:
        top = max(("heading", "depth"), key=lambda k: g.get(k, 0.0))
        name = f"{top} (integrator)" if g.get(top, 0.0) > 0.5 else "neutral (integrator)"
        return name
    lon = g.get("surge", 0) + g.get("heave", 0) + g.get("pitch", 0)
    lat = g.get("roll", 0) + g.get("sway", 0) + g.get("yaw", 0) + g.get("heading", 0)
    osc = abs(lam.imag) > 1e-9
    if lon >= lat:
        if osc:
            if g.get("surge", 0) > 0.15 and g.get("pitch", 0) > 0.15:
                name = "pitch-surge (phugoid-like)"
            elif g.get("heave", 0) > 0.3:
                name = "heave-pitch oscillation"
            else:
                name = "pitch pendulum"
        else:
            if g.get("surge", 0) >= max(g.get("heave", 0), g.get("pitch", 0)):
                name = "surge"
            else:
                name = "heave-pitch"
    else:
        roll = g.get("roll", 0)
        swy = g.get("sway", 0) + g.get("yaw", 0)
        if osc:
            name = "roll pendulum" if roll > swy else "sway-yaw (Dutch-roll-like)"
        else:
            if roll > 0.6:
                name = "roll"
            elif abs(lam.real) < 0.15 and roll > 0.15:
                name = "spiral"
            else:
                name = "sway-yaw"
    if lon > 0.25 and lat > 0.25:
        name += ", coupled"
    if unstable is None:
        unstable = lam.real > 0
    return ("UNSTABLE " + name) if unstable else name


def _continuous_equivalent(z: complex, dt: float) -> complex:
    """ln(z) / dt [1/s]; z = 0 (a deadbeat mode) maps to -inf."""
    if z == 0:
        return complex(-math.inf, 0.0)
    return complex(np.log(complex(z)) / dt)


def modes(sys: control.StateSpace | TrimPoint) -> list[Mode]:
    """Modes of a linear model, or of the linearisation at a trim point, slowest first.

    A :class:`TrimPoint` is linearised with the ignorable states x, y, z and psi dropped
    (pure integrators that do not feed back).

    Continuous models (``sys.dt`` 0) are judged in the s-plane; discrete ones
    (``sys.dt`` > 0) in the z-plane: each z-plane eigenvalue z is reported with its
    continuous-time equivalent ln(z) / dt, from which the frequency, damping and time
    constant come, and is stable when |z| < 1.  Participation factors p_ki = |v_ki w_ik| / sum_k |v_ki w_ik| (right eigenvector v,
    left eigenvector w, normalised so w_i' v_i = 1) say how much state k takes part in
    mode i; labels come from their sums over :data:`MODE_GROUPS`.  Only the state names
    present in ``sys`` count.
    """
    if isinstance(sys, TrimPoint):
        sys = linearize(sys, drop=("x", "y", "z", "psi"))
    A = np.asarray(sys.A)
    names = list(sys.state_labels)
    dt = _sample_time(sys)
    ev, W, V = scipy.linalg.eig(A, left=True, right=True)
    out = []
    for i, e in enumerate(ev):
        if e.imag < -1e-12:
            continue  # each conjugate pair once
        l = _continuous_equivalent(complex(e), dt) if dt else complex(e)
        v, w = V[:, i], W[:, i]
        wv = np.vdot(w, v)
        p = np.abs(v * np.conj(w) / (wv if abs(wv) > 1e-300 else 1.0))
        p = p / p.sum() if p.sum() > 0 else np.full(len(p), 1 / len(p))
        part = {n: float(x) for n, x in zip(names, p)}
        group = {g: sum(part.get(s, 0.0) for s in states) for g, states in MODE_GROUPS.items()}
        wn = float(abs(l))
        zeta = 1.0 if math.isinf(wn) else (float(-l.real / wn) if wn > 0 else 0.0)
        tc = float(1 / abs(l.real)) if abs(l.real) > 1e-14 else math.inf
        period = float(2 * math.pi / l.imag) if l.imag > 1e-9 else None
        stable = abs(e) < 1.0 if dt else l.real < 0.0
        out.append(Mode(complex(l), wn, zeta, tc, period,
                        _label(complex(l), group, unstable=not stable and abs(l) >= _ZERO), part,
                        complex(e) if dt else None, dt))
    return sorted(out, key=lambda m: (abs(m.eigenvalue.real), m.wn))


def _sample_time(sys: control.LTI) -> float:
    """0.0 for a continuous model, the sample time [s] for a discrete one.

    python-control's ``dt = True`` (discrete, unspecified period) has no time scale, so
    frequencies and damping cannot be given: it is rejected.
    """
    dt = sys.dt
    if dt is None or dt is False or dt == 0:
        return 0.0
    if dt is True:
        raise InputError("the model is discrete with an unspecified sample time (dt=True); "
                         "give its sample time [s]")
    return float(dt)


@dataclass(frozen=True)
class Reachability:
    """Rank test and Gramian measure of controllability (or observability).

    Attributes
    ----------
    rank, n : int
        Numerical rank of the Kalman matrix and the number of states.
    tol : float
        Singular values below tol * largest count as zero.
    gramian_min, gramian_max : float
        Extreme eigenvalues of the finite-horizon Gramian of the scaled model.
    weakest : dict of str -> float
        The least controllable (observable) state direction, as state weights.
    horizon : float
        Gramian horizon [s].
    """

    rank: int
    n: int
    tol: float
    gramian_min: float
    gramian_max: float
    weakest: dict[str, float]
    horizon: float

    @property
    def full(self) -> bool:
        return self.rank == self.n

    @property
    def weakness(self) -> float:
        """gramian_min / gramian_max: 1 for equally reachable directions, 0 for a lost one."""
        return self.gramian_min / self.gramian_max if self.gramian_max > 0 else 0.0


def _finite_gramian(A: np.ndarray, BBt: np.ndarray, T: float, doublings: int = 12) -> np.ndarray:
    """W(T) = int_0^T exp(A t) B B' exp(A' t) dt.

    Van Loan's block exponential over a short step h = T / 2^k (where exp(-A h) is
    harmless), then doubling W(2t) = W(t) + Phi(t) W(t) Phi(t)', Phi(2t) = Phi(t)^2, so no
    exp(-A T) is ever formed (it overflows for fast stable modes over long horizons).
    """
    n = A.shape[0]
    h = T / 2**doublings
    E = scipy.linalg.expm(np.block([[-A, BBt], [np.zeros((n, n)), A.T]]) * h)
    Phi = E[n:, n:].T
    W = Phi @ E[:n, n:]
    for _ in range(doublings):
        W = W + Phi @ W @ Phi.T
        Phi = Phi @ Phi
    return 0.5 * (W + W.T)


def _finite_gramian_discrete(A: np.ndarray, BBt: np.ndarray, steps: int) -> np.ndarray:
    """W_k = sum_{j<k} A^j B B' A'^j over ``steps`` samples, by doubling (k -> 2k)."""
    n = A.shape[0]
    W, Phi = np.zeros((n, n)), np.eye(n)
    Wb, Pb = BBt.copy(), A.copy()  # a block of length 1, and A^(its length)
    while steps:
        if steps & 1:  # append the current block: W += Phi Wb Phi'
            W = W + Phi @ Wb @ Phi.T
            Phi = Phi @ Pb
        steps >>= 1
        if steps:
            Wb = Wb + Pb @ Wb @ Pb.T
            Pb = Pb @ Pb
    return 0.5 * (W + W.T)


def _reach(A: np.ndarray, B: np.ndarray, names: Sequence[str], tol: float, horizon: float,
           dt: float = 0.0) -> Reachability:
    n = A.shape[0]
    K = control.ctrb(A, B)
    s = np.linalg.svd(K, compute_uv=False)
    rank = int(np.sum(s > tol * s[0])) if s[0] > 0 else 0
    if dt:
        W = _finite_gramian_discrete(A, B @ B.T, max(1, int(round(horizon / dt)))) / dt
    else:
        W = _finite_gramian(A, B @ B.T, horizon)
    ev, vec = np.linalg.eigh(W)
    weakest = vec[:, 0] / np.max(np.abs(vec[:, 0]))
    return Reachability(rank, n, tol, float(max(ev[0], 0.0)), float(ev[-1]),
                        {nm: float(x) for nm, x in zip(names, weakest)}, horizon)


#: State scales by unit for the Gramian measures (a typical excursion of each kind).
STATE_SCALES = {"m/s": 1.0, "rad/s": 0.1, "rad": 0.1, "m": 10.0}


def _scales(sys: control.StateSpace, tp: TrimPoint) -> tuple[np.ndarray, np.ndarray]:
    """State scales by :data:`STATE_SCALES`; inputs by half their Table 3 range."""
    su = dict(zip(STATE_NAMES, STATE_UNITS))
    sx = np.array([STATE_SCALES[su[n]] if n in su else 1.0 for n in sys.state_labels])
    lim = dict(zip(CONTROL_NAMES, zip(tp.vehicle.limits.lower, tp.vehicle.limits.upper)))
    si = np.array([(lim[n][1] - lim[n][0]) / 2 for n in sys.input_labels])
    return sx, si


def controllability(sys: control.StateSpace, tp: TrimPoint, *, tol: float = 1e-9,
                    horizon: float = 60.0) -> Reachability:
    """Controllability of ``sys`` (a linear model at ``tp``) from all its inputs.

    States are scaled by 1 m/s, 0.1 rad/s, 0.1 rad and 10 m, inputs by half their
    Table 3 range, so the Gramian compares a full-range input's reach across states.
    ``tol`` is relative to the largest singular value of the Kalman matrix.  A discrete
    model (``sys.dt`` > 0) gets the discrete Gramian sum_k A^k B B' A'^k / dt over
    ``horizon`` / dt samples (B ~ B_c dt for a zero-order hold: the continuous Gramian's units).
    """
    sx, si = _scales(sys, tp)
    A = np.diag(1 / sx) @ np.asarray(sys.A) @ np.diag(sx)
    B = np.diag(1 / sx) @ np.asarray(sys.B) @ np.diag(si)
    return _reach(A, B, list(sys.state_labels), tol, horizon, _sample_time(sys))


def observability(sys: control.StateSpace, tp: TrimPoint, outputs: Sequence[str], *,
                  tol: float = 1e-9, horizon: float = 60.0) -> Reachability:
    """Observability of ``sys`` from the named outputs (duality: controllability of A', C')."""
    unknown = [o for o in outputs if o not in sys.output_labels]
    if unknown:
        raise InputError(f"observability: outputs {unknown} are not outputs of the model "
                         f"(it has {list(sys.output_labels)})")
    rows = [list(sys.output_labels).index(o) for o in outputs]
    sx, _ = _scales(sys, tp)
    A = np.diag(1 / sx) @ np.asarray(sys.A) @ np.diag(sx)
    C = np.asarray(sys.C)[rows] @ np.diag(sx)
    return _reach(A.T, C.T, list(sys.state_labels), tol, horizon, _sample_time(sys))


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


def _cancel(poles: np.ndarray, zeros: np.ndarray, tol: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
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


def frequency_response(sys: control.LTI, omega: np.ndarray) -> np.ndarray:
    """Complex response of a SISO system at omega [rad/s], shape (len(omega),).

    G(j omega) for a continuous system, G(exp(j omega dt)) for a discrete one (whose
    response is defined up to the Nyquist frequency pi / dt; beyond it is an error).
    """
    w = np.asarray(omega, dtype=float)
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
    delay_margin [s], and the disk margin alpha_max [-] with its gain range [-].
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


def margins(loop: control.LTI) -> Margins:
    """Gain, phase, delay and disk margins of a SISO loop transfer function L (continuous, or
    discrete with its sample time: then judged on the unit circle, up to pi / dt)."""
    gm, pm, _, wpc, wgc, _ = control.stability_margins(loop)
    wgc = float(wgc) if np.isfinite(wgc) else math.nan
    pm = float(pm)
    delay = math.radians(pm) / wgc if np.isfinite(wgc) and wgc > 0 and pm > 0 else math.inf
    dt = _sample_time(loop)
    omega = np.geomspace(1e-4, math.pi / dt if dt else 1e3, 4000)
    dm, _, _ = control.disk_margins(loop, omega)
    dm = float(np.min(dm))
    lo, hi = (1 - dm / 2) / (1 + dm / 2), (1 + dm / 2) / (1 - dm / 2) if dm < 2 else math.inf
    return Margins(float(gm), pm, float(delay), wgc,
                   float(wpc) if np.isfinite(wpc) else math.nan, dm, (float(lo), float(hi)))


@dataclass(frozen=True)
class Validity:
    """How far the linearisation predicts the nonlinear response to steps of one input.

    ``errors[k]`` is the relative error of the linear prediction for a step of
    ``amplitudes[k]`` [input unit]; ``limit`` is the amplitude where it passes
    ``threshold`` (linearly interpolated; None if it never does within the amplitudes).
    ``t`` [s] and ``responses[k] = (y_nl, y_lin)`` (deviations from the trim, shape
    (len(outputs), len(t)); None for a skipped step) keep the time histories.
    """

    input: str
    outputs: tuple[str, ...]
    amplitudes: np.ndarray
    errors: np.ndarray
    threshold: float
    limit: float | None
    duration: float
    t: np.ndarray
    responses: tuple[tuple[np.ndarray, np.ndarray] | None, ...]


def _sim_channels(res, outputs: Sequence[str]) -> np.ndarray:
    """Named channels of a simulation, shape (len(outputs), N); depth_rate = -V sin(gamma)."""
    return np.array([-res["speed"] * np.sin(res["path_angle"]) if o == "depth_rate" else res[o]
                     for o in outputs])


def linear_validity(
    tp: TrimPoint,
    inp: str,
    outputs: Sequence[str],
    amplitudes: Sequence[float],
    *,
    duration: float = 60.0,
    dt: float = 0.5,
    threshold: float = 0.10,
) -> Validity:
    """Nonlinear step responses of ``inp`` against the linear prediction.

    For each amplitude a (signed, in the input's unit) the nonlinear model and its
    linearisation at ``tp`` are stepped by a for ``duration`` s from the trim.  With each
    output scaled by its largest nonlinear excursion s_k, the error is
    max_t ||(y_nl - y_lin) / s|| / max_t ||y_nl / s|| (deviations from the trim).  A step
    that would leave Table 3 is skipped (error nan); one that drives the vehicle out of the
    model's domain (pitch past 85 deg) has error inf.
    """
    sys = linearize(tp, drop=("x", "y"))
    rows = [list(sys.output_labels).index(o) for o in outputs]
    i = list(sys.input_labels).index(inp)
    T = np.arange(0.0, duration + dt / 2, dt)
    unit = control.ss(sys.A, sys.B[:, [i]], sys.C[rows], sys.D[rows][:, [i]])
    y_unit = np.atleast_2d(control.forced_response(unit, T, np.ones_like(T)).outputs)
    lo, hi = tp.vehicle.limits.bounds(inp)
    k_in = CONTROL_NAMES.index(inp)
    errs: list[float] = []
    responses: list[tuple[np.ndarray, np.ndarray] | None] = []
    for a in amplitudes:
        u = tp.u.copy()
        u[k_in] += a
        if not lo <= u[k_in] <= hi:
            errs.append(math.nan)
            responses.append(None)
            continue
        try:
            res = simulate(tp.vehicle, [Segment(duration=duration, controls=u)], tp.x, dt=dt)
        except SimulationError:
            errs.append(math.inf)  # the step drives the vehicle out of the model's domain
            responses.append(None)
            continue
        y = _sim_channels(res, outputs)
        y_nl = y - y[:, :1]  # the run starts at the trim: y(0) = y*
        s = np.maximum(np.max(np.abs(y_nl), axis=1, keepdims=True), 1e-12)
        num = np.max(np.linalg.norm((y_nl - a * y_unit) / s, axis=0))
        den = max(float(np.max(np.linalg.norm(y_nl / s, axis=0))), 1e-12)
        errs.append(float(num / den))
        responses.append((y_nl, a * y_unit))
    e = np.array(errs)
    amps = np.asarray(amplitudes, dtype=float)
    ok = np.isfinite(e)
    order = np.argsort(np.abs(amps[ok]))
    a_ok, e_ok = np.abs(amps[ok])[order], e[ok][order]
    limit = None
    above = np.nonzero(e_ok > threshold)[0]
    if len(above):
        k = above[0]
        if k == 0:
            limit = float(a_ok[0])
        else:  # interpolate between the last amplitude below and the first above
            a0, a1, e0, e1 = a_ok[k - 1], a_ok[k], e_ok[k - 1], e_ok[k]
            limit = float(a0 + (threshold - e0) * (a1 - a0) / (e1 - e0))
    return Validity(inp, tuple(outputs), amps, e, threshold, limit, duration, T, tuple(responses))
