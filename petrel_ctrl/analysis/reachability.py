"""Controllability and observability of a linearisation, from finite-horizon Gramians of
the scaled system (continuous or discrete)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg

from ..errors import InputError
from ..signals import CONTROL_NAMES, STATE_NAMES, STATE_UNITS
from ..trim import TrimPoint
from .modal import _sample_time

__all__ = ["STATE_SCALES", "Reachability", "controllability", "observability"]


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


def _check(what: str, tol: float, horizon: float) -> None:
    """InputError for a rank tolerance outside (0, 1) or a horizon that is not finite > 0."""
    if not (math.isfinite(tol) and 0.0 < tol < 1.0):
        raise InputError(f"{what}: tol = {tol!r}; expected a number in (0, 1) (relative to the "
                         "largest singular value)")
    if not (math.isfinite(horizon) and horizon > 0.0):
        raise InputError(f"{what}: horizon = {horizon!r} s; expected a finite number > 0")


def _state_scales(sys: control.StateSpace) -> np.ndarray:
    """State scales by unit, :data:`STATE_SCALES` (1 for a state that is not PETREL's)."""
    su = dict(zip(STATE_NAMES, STATE_UNITS))
    return np.array([STATE_SCALES[su[n]] if n in su else 1.0 for n in sys.state_labels])


def _input_scales(sys: control.StateSpace, tp: TrimPoint) -> np.ndarray:
    """Input scales: half their Table 3 range."""
    unknown = [n for n in sys.input_labels if n not in CONTROL_NAMES]
    if unknown:
        raise InputError(f"controllability: the model's inputs {unknown} are not PETREL controls "
                         f"{list(CONTROL_NAMES)}, whose Table 3 ranges scale the Gramian")
    lim = dict(zip(CONTROL_NAMES, zip(tp.vehicle.limits.lower, tp.vehicle.limits.upper)))
    return np.array([(lim[n][1] - lim[n][0]) / 2 for n in sys.input_labels])


def controllability(sys: control.StateSpace, tp: TrimPoint, *, tol: float = 1e-9,
                    horizon: float = 60.0) -> Reachability:
    """Controllability of ``sys`` (a linear model at ``tp``) from all its inputs.

    States are scaled by 1 m/s, 0.1 rad/s, 0.1 rad and 10 m, inputs by half their
    Table 3 range, so the Gramian compares a full-range input's reach across states.
    ``tol`` is relative to the largest singular value of the Kalman matrix.  A discrete
    model (``sys.dt`` > 0) gets the discrete Gramian sum_k A^k B B' A'^k / dt over
    ``horizon`` / dt samples (B ~ B_c dt for a zero-order hold: the continuous Gramian's units).
    ``tol`` must lie in (0, 1) and ``horizon`` [s] be finite and > 0 (else :class:`InputError`).
    """
    _check("controllability", tol, horizon)
    sx, si = _state_scales(sys), _input_scales(sys, tp)
    A = np.diag(1 / sx) @ np.asarray(sys.A) @ np.diag(sx)
    B = np.diag(1 / sx) @ np.asarray(sys.B) @ np.diag(si)
    return _reach(A, B, list(sys.state_labels), tol, horizon, _sample_time(sys))


def observability(sys: control.StateSpace, tp: TrimPoint, outputs: Sequence[str], *,
                  tol: float = 1e-9, horizon: float = 60.0) -> Reachability:
    """Observability of ``sys`` from the named outputs (duality: controllability of A', C').

    ``tol`` and ``horizon`` [s] as in :func:`controllability`.
    """
    _check("observability", tol, horizon)
    unknown = [o for o in outputs if o not in sys.output_labels]
    if unknown:
        raise InputError(f"observability: outputs {unknown} are not outputs of the model "
                         f"(it has {list(sys.output_labels)})")
    rows = [list(sys.output_labels).index(o) for o in outputs]
    sx = _state_scales(sys)
    A = np.diag(1 / sx) @ np.asarray(sys.A) @ np.diag(sx)
    C = np.asarray(sys.C)[rows] @ np.diag(sx)
    return _reach(A.T, C.T, list(sys.state_labels), tol, horizon, _sample_time(sys))
