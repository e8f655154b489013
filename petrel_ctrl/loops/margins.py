"""Frequency responses of the loops and the margins read off them: classical margins of a
SISO loop, disk margins (loop-at-a-time and multi-loop, with the mu upper bound), on a
frequency grid refined where it matters.  :mod:`.sensitivity` applies them to a plant and
controller pair.

Discrete systems are evaluated on the unit circle z = exp(j w h) for 0 < w < pi / h
[rad/s]; continuous ones at s = j w.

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
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np
import scipy.optimize

from ..analysis.channels import batched_response, disk_margin_of
from ..errors import InputError

__all__ = ["DiskMargin", "Response", "classical_margins", "disk_margin", "evaluate", "frequency_grid", "mu_upper",
           "phase_and_disk_margins"]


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
    is at most the Perron root of |M|; a good start for the optimisation.  ``M`` may be a
    stack (..., n, n): one scaling per matrix."""
    Am = np.abs(M)
    Am = Am + 1e-14 * np.maximum(np.max(Am, axis=(-2, -1), keepdims=True), 1.0)
    lam, X = np.linalg.eig(Am)
    lamT, Y = np.linalg.eig(np.swapaxes(Am, -1, -2))
    k = np.argmax(lam.real, axis=-1)[..., None, None]
    kT = np.argmax(lamT.real, axis=-1)[..., None, None]
    x = np.abs(np.take_along_axis(X, k, axis=-1))[..., 0]
    y = np.abs(np.take_along_axis(Y, kT, axis=-1))[..., 0]
    ld = 0.5 * (np.log(np.maximum(y, 1e-300)) - np.log(np.maximum(x, 1e-300)))
    return (ld - ld[..., :1])[..., 1:]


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
        d_all = np.exp(np.concatenate([np.zeros((len(M), 1)), _perron_scaling(M)], axis=1))
        cheap = np.linalg.svd(d_all[:, :, None] * M / d_all[:, None, :], compute_uv=False)[:, 0]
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
