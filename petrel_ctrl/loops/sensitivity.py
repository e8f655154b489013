"""Loop analysis of a plant and controller pair: the closed loop's poles, the sensitivity S
and complementary sensitivity T at the plant inputs and outputs, loop-at-a-time classical
and disk margins at every input and output, and the multi-loop disk margin (simultaneous
perturbations of all inputs, or all outputs).

Conventions.  The controller's feedback part K_y maps the plant's measured outputs to its
commands (u = K_y y + K_r r, deviations); the loop broken at the plant input is
L_i = -K_y P, at the output L_o = -P K_y (negative feedback: the closed loop is
(I + L)^-1).  Discrete systems are evaluated on the unit circle z = exp(j w h) for
0 < w < pi / h [rad/s]; continuous ones at s = j w.

* Classical margins of a SISO loop l (one channel broken, the others closed) are defined
  as :func:`control.stability_margins` defines them: over every crossing of the negative
  real axis, the gain margin 1 / |l| nearest 1 in log (below 1 for a conditionally stable
  loop: a gain reduction); over every gain crossover, the phase margin of smallest
  magnitude.  They are found here independently, on a frequency grid refined by Brent's
  method on the exact state-space response.
* Disk margin (balanced, skew 0; Seiler, Packard and Gahinet 2020): the largest alpha such
  that the loop stays stable for every simultaneous perturbation of the broken channels
  by factors f in the disk D(alpha) = {(1 + d/2) / (1 - d/2) : |d| < alpha}.  With
  M = (S - T) / 2 = S - I / 2, alpha = 1 / max_w mu(M), mu over diagonal complex
  perturbations; one channel: alpha = 1 / max_w |S_jj - 1/2|.  mu is bounded above by
  min over diagonal D > 0 of sigma_max(D M D^-1), exact for up to three channels (Doyle
  1982); so the multi-loop margin reported is a guaranteed one, tight here.  alpha gives
  the disk's gain range [(2 - alpha) / (2 + alpha), (2 + alpha) / (2 - alpha)] and phase
  +-2 atan(alpha / 2).
* An unstable closed loop has no margin: its disk margins are 0 and its verdict says so.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import control
import numpy as np
import scipy.optimize

from ..analysis.channels import batched_response, disk_margin_of
from ..errors import InputError
from .lti import ControllerLTI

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
class DiskMargin:
    """A disk margin alpha and what it guarantees.

    Attributes
    ----------
    alpha : float
        Balanced disk margin (0: none; 2 or more: gain from 0 to infinity).
    frequency : float
        Where the smallest margin is found [rad/s].
    gain_range : (float, float)
        Simultaneous gain variations guaranteed [-] (lower < 1 < upper).
    phase_deg : float
        Simultaneous phase variations guaranteed, +- [deg].
    """

    alpha: float
    frequency: float
    gain_range: tuple[float, float]
    phase_deg: float

    @classmethod
    def of(cls, alpha: float, frequency: float) -> DiskMargin:
        a = float(alpha)
        lo = (2 - a) / (2 + a) if a < 2 else 0.0
        hi = (2 + a) / (2 - a) if a < 2 else math.inf
        return cls(a, float(frequency), (max(lo, 0.0), hi), math.degrees(2 * math.atan(a / 2)))

    @property
    def gain_margin_db(self) -> float:
        """The disk's gain increase [dB] (20 log10 of the upper gain)."""
        return 20 * math.log10(self.gain_range[1]) if math.isfinite(self.gain_range[1]) else math.inf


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


def frequency_grid(dt: float, n: int = 800, w_min: float = 1e-5) -> np.ndarray:
    """Log grid [rad/s] from ``w_min`` to just below the Nyquist frequency pi / dt (to 1e3
    rad/s for a continuous system, dt = 0)."""
    w_max = 0.999 * math.pi / dt if dt else 1e3
    return np.geomspace(w_min, w_max, n)


def evaluate(sys: control.StateSpace, omega: np.ndarray) -> np.ndarray:
    """Frequency response, shape (n_omega, n_outputs, n_inputs): C (xI - A)^-1 B + D at
    x = exp(j w dt) (discrete) or j w (continuous).  See :class:`Response`."""
    return Response(sys)(omega)


class Response:
    """The frequency response of a state-space model, from one eigendecomposition of A
    (a solve per frequency where A's eigenvectors are ill-conditioned)."""

    def __init__(self, sys: control.StateSpace) -> None:
        A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
        self.dt = float(sys.dt) if sys.isdtime(strict=True) else 0.0
        self.A, self.B, self.C, self.D = A, B, C, D
        self.modal = False
        if A.shape[0]:
            lam, V = np.linalg.eig(A)
            if np.linalg.cond(V) < 1e8:
                self.modal = True
                self.lam, self.Bt, self.Ct = lam, np.linalg.solve(V, B), C @ V

    def __call__(self, omega: np.ndarray) -> np.ndarray:
        w = np.atleast_1d(np.asarray(omega, dtype=float))
        x = np.exp(1j * w * self.dt) if self.dt else 1j * w
        if self.A.shape[0] == 0:
            return np.broadcast_to(self.D.astype(complex), (len(w), *self.D.shape)).copy()
        if self.modal:
            return np.einsum("ok,fk,ki->foi", self.Ct, 1.0 / (x[:, None] - self.lam[None, :]), self.Bt) + self.D
        # batched solves (a Python loop over the frequencies was most of a robust screen's time)
        return batched_response(self.A, self.B, self.C, self.D, x)

    def scalar(self, w: float) -> complex:
        """The (0, 0) entry at one frequency [rad/s]."""
        return complex(self(np.array([w]))[0, 0, 0])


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


def classical_margins(loop: control.StateSpace, omega: np.ndarray | None = None) -> tuple[float, float, float, float]:
    """(gain margin [-], phase margin [deg], phase-crossover and gain-crossover frequency
    [rad/s]) of a SISO loop, with :func:`control.stability_margins`' definitions (module
    docstring), from a grid refined by Brent's method.  inf / nan where there is no
    crossing."""
    w = frequency_grid(float(loop.dt or 0.0), 4000) if omega is None else np.asarray(omega, dtype=float)
    return _classical(*_siso_response(loop, w, "classical_margins"))


def phase_and_disk_margins(loop: control.StateSpace, omega: np.ndarray) -> tuple[float, float]:
    """(phase margin [deg], as :func:`classical_margins`; smallest balanced disk margin [-]
    on the grid ``omega`` [rad/s]) of a SISO loop, from one evaluation of its frequency
    response (a robust screen's per-sample cost)."""
    resp, w, L = _siso_response(loop, np.asarray(omega, dtype=float), "phase_and_disk_margins")
    return _classical(resp, w, L)[1], float(np.min(disk_margin_of(L)))


def _siso_response(loop: control.StateSpace, w: np.ndarray, who: str) -> tuple[Response, np.ndarray, np.ndarray]:
    """A SISO loop's Response, the grid and its values on it (``who`` names the caller in
    the error for a loop that is not SISO)."""
    if loop.ninputs != 1 or loop.noutputs != 1:
        raise InputError(f"{who}: a SISO loop is needed, got {loop.noutputs}x{loop.ninputs}")
    resp = Response(loop)
    return resp, w, resp(w)[:, 0, 0]


def _classical(resp: Response, w: np.ndarray, L: np.ndarray) -> tuple[float, float, float, float]:
    """classical_margins from the loop's response ``L`` on the grid ``w``."""
    at = resp.scalar

    def brackets(f: np.ndarray) -> list[int]:
        return [i for i in np.nonzero(np.diff(np.sign(f)))[0] if np.isfinite(f[i]) and np.isfinite(f[i + 1])]

    # phase crossovers: Im L = 0 with Re L < 0
    w180, g180 = [], []
    for i in brackets(L.imag):
        x = scipy.optimize.brentq(lambda v: at(v).imag, w[i], w[i + 1], xtol=1e-14, rtol=1e-12)
        if at(x).real < 0:
            w180.append(x)
            g180.append(1.0 / abs(at(x)))
    # gain crossovers: |L| = 1
    wc, pm = [], []
    with np.errstate(divide="ignore"):  # |L| = 0 at a zero on the grid: -inf, no crossing there
        lm = np.log(np.abs(L))
    for i in brackets(lm):
        x = scipy.optimize.brentq(lambda v: math.log(abs(at(v))), w[i], w[i + 1], xtol=1e-14, rtol=1e-12)
        wc.append(x)
        pm.append(float(np.remainder(np.degrees(np.angle(at(x))), 360.0) - 180.0))
    if g180:
        k = int(np.argmin(np.abs(np.log(g180))))
        gm, wpc = g180[k], w180[k]
    else:
        gm, wpc = math.inf, math.nan
    if pm:
        k = int(np.argmin(np.abs(pm)))
        pmv, wgc = pm[k], wc[k]
    else:
        pmv, wgc = math.inf, math.nan
    return float(gm), float(pmv), float(wpc), float(wgc)


def _perron_scaling(M: np.ndarray) -> np.ndarray:
    """Log-scalings log d (first at 0) from the Perron vectors of |M| (Safonov 1982): with
    D = diag(sqrt(y / x)), x and y |M|'s right and left Perron vectors, sigma_max(D M D^-1)
    is at most the Perron root of |M|; a good start for the optimisation."""
    Am = np.abs(M) + 1e-14 * np.max(np.abs(M), initial=1.0)
    lam, X = np.linalg.eig(Am)
    lamT, Y = np.linalg.eig(Am.T)
    x = np.abs(X[:, int(np.argmax(lam.real))])
    y = np.abs(Y[:, int(np.argmax(lamT.real))])
    ld = 0.5 * (np.log(np.maximum(y, 1e-300)) - np.log(np.maximum(x, 1e-300)))
    return (ld - ld[0])[1:]


def _scaled_norm(M: np.ndarray, ld: np.ndarray) -> tuple[float, np.ndarray]:
    """sigma_max(D M D^-1) with D = diag(exp([0, ld])), and its gradient in ld:
    sigma (|u_i|^2 - |v_i|^2) for the top singular pair (u, v)."""
    d = np.exp(np.r_[0.0, ld])
    U, s, Vh = np.linalg.svd(d[:, None] * M / d[None, :])
    g = s[0] * (np.abs(U[:, 0]) ** 2 - np.abs(Vh[0]) ** 2)
    return float(s[0]), g[1:]


def mu_upper(M: np.ndarray, d0: np.ndarray | None = None) -> tuple[float, np.ndarray]:
    """Upper bound of the structured singular value of M for a diagonal complex
    perturbation: min over positive diagonal D of sigma_max(D M D^-1) (convex in log D;
    Perron start, BFGS with the singular-vector gradient), with the log-scalings found
    (first fixed at 0).  Exact for n <= 3."""
    n = M.shape[0]
    if n == 1:
        return float(abs(M[0, 0])), np.zeros(0)
    starts = [_perron_scaling(M), np.zeros(n - 1)] + ([np.asarray(d0)] if d0 is not None else [])
    x0 = min(starts, key=lambda ld: _scaled_norm(M, ld)[0])
    res = scipy.optimize.minimize(lambda ld: _scaled_norm(M, ld), x0, jac=True, method="BFGS",
                                  options={"gtol": 1e-9, "maxiter": 200})
    f0 = _scaled_norm(M, x0)[0]
    if not res.fun < f0:
        return f0, x0
    return float(res.fun), np.asarray(res.x)


def disk_margin(S: np.ndarray, omega: np.ndarray, S_at=None) -> DiskMargin:
    """Balanced multi-loop disk margin from the sensitivity S on a grid, shape
    (n_omega, n, n): alpha = 1 / max_w mu(S - I/2) (diagonal complex perturbations; the mu
    upper bound).  ``S_at(w)``, if given, evaluates S at any frequency [rad/s]: the peak is
    then refined between the grid's neighbours of the worst grid point (Brent's method)."""
    n = S.shape[1]
    M = S - 0.5 * np.eye(n)[None]
    if n == 1:
        mags = np.abs(M[:, 0, 0])

        def mu_of(Mk: np.ndarray, d=None) -> tuple[float, None]:
            return float(abs(Mk[0, 0])), None
        k_best = int(np.argmax(mags))
        best, w_best, d = float(mags[k_best]), float(omega[k_best]), None
    else:
        mu_of = mu_upper
        # a cheap upper bound at every frequency (the Perron scaling's sigma_max), then the
        # optimised bound where the cheap one could still beat the best found so far
        cheap = np.array([_scaled_norm(Mk, _perron_scaling(Mk))[0] for Mk in M])
        best, w_best, d, k_best = 0.0, math.nan, None, 0
        for k in np.argsort(-cheap):
            if cheap[k] <= best:
                break  # mu <= the cheap bound: no later frequency can beat the bound found
            mu, d = mu_upper(M[k], d)
            if mu > best:
                best, w_best, k_best = mu, float(omega[k]), int(k)
    if S_at is not None and best > 0 and 0 < k_best < len(omega) - 1:
        def neg(logw: float) -> float:
            Mw = np.atleast_2d(S_at(math.exp(logw))) - 0.5 * np.eye(n)
            return -mu_of(Mw, d)[0]
        r = scipy.optimize.minimize_scalar(neg, bounds=(math.log(omega[k_best - 1]), math.log(omega[k_best + 1])),
                                           method="bounded", options={"xatol": 1e-10})
        if -r.fun > best:
            best, w_best = float(-r.fun), math.exp(float(r.x))
    return DiskMargin.of(1.0 / best if best > 0 else math.inf, w_best)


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
