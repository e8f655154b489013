"""Fit free parameters to steady observations: one NLP in CasADi, solved by IPOPT.

Unknowns: the free parameters in relative units, p = p0 (1 + theta) (p0 the starting set's
values; an additive unit where p0 = 0), and every case's steady state s_c.  Constraints:
each case's eight steady-state equations F(s_c, u_c, p) = 0.  Objective: half the sum of
squared weighted residuals (|y(s_c)| - y_obs) / sigma, plus, for a parameter with a
Gaussian prior, ((p - mu) / sigma_p)^2 / 2 (a MAP estimate).  Exact derivatives throughout.

At the optimum the residuals' Jacobian in the parameters is taken through the steady
states (implicit differentiation: ds/dp = -F_s^-1 F_p), so J is the sensitivity of what was
observed to the parameters with each case kept in steady motion.  The covariance is the
Gauss-Newton inverse (J'J + prior)^-1 (the sigmas taken as stated); the standard errors,
the correlation matrix and J's singular values follow.  A singular value below 1e-6 of
the largest means a combination of parameters the data cannot see: its direction is
named, those parameters are marked unidentifiable, and their standard errors are inf
rather than a confident number.  AIC = chi2 + 2k, BIC = chi2 + k ln n compare model
readings on the same data.

Goodness of fit: chi2 against its n - k degrees of freedom.  Where P(chi2 or more) is below
:data:`REJECT_BELOW` the model does not explain the data to their stated sigmas (model
inadequacy, or sigmas stated too small), and the standard errors taken as stated are too
small: they are then also given inflated by the Birge ratio sqrt(chi2 / dof), the factor
by which the sigmas would have to grow for the fit to be acceptable on average.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import casadi as ca
import numpy as np
from scipy import stats

from ..errors import InputError, TrimError
from ..params import Vehicle
from .observations import QUANTITIES, Observations
from .steady import parameter_value, solve_steady, steady_functions

__all__ = ["FitResult", "fit_steady", "predict", "leave_one_out", "UNIDENTIFIABLE_RATIO", "REJECT_BELOW", "uncertainty",
           "bounds_of"]

#: singular value ratio below which a parameter direction is unidentifiable
UNIDENTIFIABLE_RATIO = 1e-6
#: the chi2 tail probability below which a fit is rejected (the model does not explain the data)
REJECT_BELOW = 0.01
_QKEYS = list(QUANTITIES)


@dataclass(frozen=True)
class FitResult:
    """Estimates and what the data say about them (units: the parameters' own).

    Attributes
    ----------
    keys : tuple of str
    start, estimate, std_error : ndarray
        Starting values, estimates, standard errors (inf where unidentifiable).
    correlation : ndarray, shape (k, k)
    singular_values : ndarray
        Of the weighted Jacobian in relative parameter units.
    unidentifiable : tuple of str
        The poorly determined directions, as 'a*key1 + b*key2' (empty: all determined).
    residuals : list of dict
        Per observation: case, quantity, observed, sigma, model, normalised residual.
    chi2, aic, bic : float
    n_observations : int
    converged : bool
    solver_status : str
    states : dict of case name -> ndarray (8,)
    at_bound : tuple of str
        Keys whose estimate sits on its bound: the data pull past it, and the standard
        error there is not a confidence interval.
    """

    keys: tuple[str, ...]
    start: np.ndarray
    estimate: np.ndarray
    std_error: np.ndarray
    correlation: np.ndarray
    singular_values: np.ndarray
    unidentifiable: tuple[str, ...]
    residuals: list[dict[str, object]]
    chi2: float
    aic: float
    bic: float
    n_observations: int
    converged: bool
    solver_status: str
    states: dict[str, np.ndarray] = field(repr=False, default_factory=dict)
    at_bound: tuple[str, ...] = ()

    @property
    def dof(self) -> int:
        """Degrees of freedom of chi2: observations less free parameters."""
        return self.n_observations - len(self.keys)

    @property
    def p_value(self) -> float:
        """P(chi2 >= the fit's) for a model that explains the data to their sigmas (NaN
        without degrees of freedom)."""
        return float(stats.chi2.sf(self.chi2, self.dof)) if self.dof > 0 else math.nan

    @property
    def rejected(self) -> bool:
        """The fit fails its goodness-of-fit test (p below :data:`REJECT_BELOW`)."""
        return self.dof > 0 and self.p_value < REJECT_BELOW

    @property
    def birge_ratio(self) -> float:
        """sqrt(chi2 / dof) (NaN without degrees of freedom)."""
        return math.sqrt(self.chi2 / self.dof) if self.dof > 0 else math.nan

    @property
    def std_error_inflated(self) -> np.ndarray:
        """The standard errors to quote: inflated by the Birge ratio when the fit is
        rejected, as stated otherwise (the ratio is then never below 1: a good fit is not
        credited with more precision than its sigmas)."""
        return self.std_error * max(1.0, self.birge_ratio) if self.rejected else self.std_error

    def summary(self) -> dict[str, object]:
        return {"parameters": [{"key": k, "start": float(s), "estimate": float(e), "std_error": float(se),
                                "std_error_inflated": float(si)}
                               for k, s, e, se, si in zip(self.keys, self.start, self.estimate, self.std_error,
                                                          self.std_error_inflated)],
                "goodness_of_fit": {"chi2": self.chi2, "dof": self.dof, "p_value": self.p_value,
                                    "rejected": self.rejected, "reject_below": REJECT_BELOW,
                                    "birge_ratio": self.birge_ratio},
                "correlation": self.correlation.tolist(), "singular_values": self.singular_values.tolist(),
                "unidentifiable": list(self.unidentifiable), "residuals": self.residuals, "chi2": self.chi2,
                "aic": self.aic, "bic": self.bic, "n_observations": self.n_observations,
                "converged": self.converged, "solver_status": self.solver_status, "at_bound": list(self.at_bound)}


def uncertainty(A: np.ndarray, keys: Sequence[str], sc: np.ndarray,
                n_nuisance: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple[str, ...]]:
    """(standard errors [parameter units], correlation, singular values, unidentifiable
    directions) from the weighted Jacobian ``A`` of the residuals in relative parameter
    units (its columns: the k parameters, then ``n_nuisance`` other unknowns, such as a time
    series' initial state, whose uncertainty is taken into account and then left out: the
    parameters' information is the Schur complement)."""
    k = len(keys)
    info = A.T @ A
    if n_nuisance:
        Inn = info[k:, k:]
        info_p = info[:k, :k] - info[:k, k:] @ np.linalg.pinv(Inn, rcond=1e-14) @ info[k:, :k]
    else:
        info_p = info[:k, :k]
    ev, V = np.linalg.eigh(0.5 * (info_p + info_p.T))
    order = np.argsort(-ev)
    svals = np.sqrt(np.maximum(ev[order], 0.0))
    Vt = V[:, order].T
    weak = [i for i, sig in enumerate(svals) if not sig > UNIDENTIFIABLE_RATIO * svals[0]]
    unid = []
    flagged = np.zeros(k, dtype=bool)
    for i in weak:
        v = Vt[i] / np.max(np.abs(Vt[i]))
        parts = [f"{v[j]:+.3g}*{keys[j]}" for j in np.argsort(-np.abs(v)) if abs(v[j]) > 0.05]
        unid.append(" ".join(parts))
        flagged |= np.abs(v) > 0.05
    if len(weak) < k:
        cov_th = np.linalg.pinv(info_p, rcond=UNIDENTIFIABLE_RATIO**2, hermitian=True)
    else:
        cov_th = np.full((k, k), np.nan)
    se = sc * np.sqrt(np.maximum(np.diag(cov_th), 0.0))
    se = np.where(flagged, math.inf, se)
    d = np.sqrt(np.maximum(np.diag(cov_th), 1e-300))
    corr = cov_th / np.outer(d, d)
    corr = np.where(np.outer(flagged, flagged) | np.outer(flagged, ~flagged) | np.outer(~flagged, flagged),
                    np.nan, corr)
    np.fill_diagonal(corr, 1.0)
    return se, corr, svals, tuple(unid)


def _scale(p0: np.ndarray) -> np.ndarray:
    return np.where(np.abs(p0) > 0, np.abs(p0), 1.0)


def bounds_of(keys: Sequence[str], p0: np.ndarray, sc: np.ndarray,
              bounds: Mapping[str, tuple[float, float]] | None) -> tuple[np.ndarray, np.ndarray]:
    """Bounds in relative units (default: 0.2x to 5x the start, its sign kept), checked."""
    lo, hi = np.empty(len(keys)), np.empty(len(keys))
    for i, k in enumerate(keys):
        b = (bounds or {}).get(k)
        if b is None:
            b = (0.2 * p0[i], 5.0 * p0[i]) if p0[i] > 0 else (5.0 * p0[i], 0.2 * p0[i]) if p0[i] < 0 else (-1.0, 1.0)
        if not b[0] < b[1] or not b[0] <= p0[i] <= b[1]:
            raise InputError(f"bounds of {k} = {tuple(b)}: expected low < high around the start {p0[i]:g}")
        lo[i], hi[i] = (b[0] - p0[i]) / sc[i], (b[1] - p0[i]) / sc[i]
    return lo, hi


def fit_steady(vehicle: Vehicle, obs: Observations, keys: Sequence[str], *,
               bounds: Mapping[str, tuple[float, float]] | None = None,
               priors: Mapping[str, tuple[float, float]] | None = None,
               guesses: Mapping[str, np.ndarray] | None = None) -> FitResult:
    """Fit ``keys`` (dotted parameter keys) of ``vehicle`` to the steady ``obs``.

    ``bounds``: per key (low, high) [its unit] (default: 0.2x to 5x the start, sign kept);
    ``priors``: per key (mean, sigma) for a MAP estimate; ``guesses``: per case name, a
    steady state to start from (default: a long run of the starting model, see
    :func:`petrel_ctrl.identify.steady.solve_steady`).  Raises :class:`InputError` for an
    unknown key or bounds excluding the start, :class:`TrimError` when a case has no steady
    motion at the start.
    """
    keys = tuple(keys)
    if not keys:
        raise InputError("fit_steady: no free parameters given")
    if not obs.cases:
        raise InputError(f"fit_steady: the observations '{obs.name}' have no steady case")
    F, Y = steady_functions(vehicle, keys)
    p0 = np.array([parameter_value(vehicle, k) for k in keys])
    sc = _scale(p0)
    lo, hi = bounds_of(keys, p0, sc, bounds)
    # every case's steady state at the start, for the initial point and the residual signs
    s0 = {}
    for c in obs.cases:
        s0[c.name] = solve_steady(vehicle, c, F, p0, None if guesses is None else guesses.get(c.name))
    th = ca.SX.sym("theta", len(keys))
    p = ca.DM(p0) + ca.DM(sc) * th
    w, w0, g, r_all, rows = [th], [np.zeros(len(keys))], [], [], []
    for c in obs.cases:
        s = ca.SX.sym(f"s[{c.name}]", 8)
        w.append(s)
        w0.append(s0[c.name])
        g.append(F(s, list(c.controls), p))
        y = Y(s)
        y_start = np.array(Y(s0[c.name])).ravel()
        for q, val, sig in c.observed:
            j = _QKEYS.index(q)
            sign = 1.0 if y_start[j] >= 0 else -1.0  # observations are magnitudes
            r_all.append((sign * y[j] - val) / sig)
            rows.append((c.name, q, val, sig, sign, j))
    r = ca.vertcat(*r_all)
    prior_terms = _prior_terms(keys, p, priors)
    rp = ca.vertcat(*prior_terms) if prior_terms else ca.SX(0, 1)
    W = ca.vertcat(*w)
    nlp = {"x": W, "f": 0.5 * (ca.sumsqr(r) + ca.sumsqr(rp)), "g": ca.vertcat(*g)}
    solver = ca.nlpsol("fit", "ipopt", nlp, {"ipopt.print_level": 0, "print_time": False, "ipopt.tol": 1e-12,
                                             "ipopt.max_iter": 500, "ipopt.sb": "yes"})
    ns = 8 * len(obs.cases)
    lbx = np.r_[lo, -np.inf * np.ones(ns)]
    ubx = np.r_[hi, np.inf * np.ones(ns)]
    sol = solver(x0=np.concatenate(w0), lbx=lbx, ubx=ubx, lbg=0.0, ubg=0.0)
    stats = solver.stats()
    wopt = np.array(sol["x"]).ravel()
    theta = wopt[: len(keys)]
    est = p0 + sc * theta
    # Jacobian of the residuals in theta, each case held steady (implicit differentiation)
    Jr_w = ca.Function("Jr", [W], [ca.jacobian(r, W)])(wopt).full()
    Jg_w = ca.Function("Jg", [W], [ca.jacobian(ca.vertcat(*g), W)])(wopt).full()
    k = len(keys)
    Gs, Gt = Jg_w[:, k:], Jg_w[:, :k]
    ds_dth = -np.linalg.solve(Gs, Gt)
    J = Jr_w[:, :k] + Jr_w[:, k:] @ ds_dth
    Jp = ca.Function("Jp", [th], [ca.jacobian(rp, th)])(theta).full() if prior_terms else np.zeros((0, k))
    A = np.vstack([J, Jp])
    se, corr, sv, unid = uncertainty(A, keys, sc)
    resid_val = np.array(ca.Function("r", [W], [r])(wopt)).ravel()
    states = {c.name: wopt[k + 8 * i: k + 8 * (i + 1)] for i, c in enumerate(obs.cases)}
    out_rows = _residual_rows(states, Y, rows, resid_val)
    chi2 = float(np.sum(resid_val**2))
    n = len(resid_val)
    status = str(stats.get("return_status", ""))
    tol = 1e-6 * np.maximum(hi - lo, 1e-12)
    at_bound = tuple(key for key, t, a, b, tl in zip(keys, theta, lo, hi, tol) if t - a < tl or b - t < tl)
    return FitResult(keys, p0, est, se, corr, sv, unid, out_rows, chi2, chi2 + 2 * k, chi2 + k * math.log(n),
                     n, bool(stats.get("success", False)), status, states, at_bound)


def _prior_terms(keys: Sequence[str], p: ca.SX, priors: Mapping[str, tuple[float, float]] | None) -> list:
    """The normalised prior residuals (p - mean) / sigma of the keys that have a prior."""
    terms = []
    for i, k in enumerate(keys):
        if priors and k in priors:
            mu, sp = priors[k]
            if not sp > 0:
                raise InputError(f"prior of {k}: sigma = {sp}: expected > 0")
            terms.append((p[i] - mu) / sp)
    return terms


def _residual_rows(states: Mapping[str, np.ndarray], Y: ca.Function, rows: Sequence[tuple],
                   resid_val: np.ndarray) -> list[dict[str, object]]:
    """Per observation at the optimum: case, quantity, unit, observed, sigma, model value and
    normalised residual."""
    yv = {name: np.array(Y(x)).ravel() for name, x in states.items()}
    return [{"case": name, "quantity": q, "unit": QUANTITIES[q], "observed": val, "sigma": sig,
             "model": float(sign * yv[name][j]), "normalised_residual": float(rv)}
            for (name, q, val, sig, sign, j), rv in zip(rows, resid_val)]


def predict(vehicle: Vehicle, obs: Observations, keys: Sequence[str], values: np.ndarray,
            guesses: Mapping[str, np.ndarray] | None = None) -> list[dict[str, object]]:
    """The model's value of every observed quantity of ``obs`` with ``keys`` set to
    ``values`` (magnitudes, as observed), and the normalised residual."""
    F, Y = steady_functions(vehicle, tuple(keys))
    out = []
    for c in obs.cases:
        s = solve_steady(vehicle, c, F, np.asarray(values, dtype=float), None if guesses is None else guesses.get(c.name))
        y = np.array(Y(s)).ravel()
        for q, val, sig in c.observed:
            m = abs(float(y[_QKEYS.index(q)]))
            out.append({"case": c.name, "quantity": q, "observed": val, "sigma": sig, "model": m,
                        "normalised_residual": (m - val) / sig})
    return out


def leave_one_out(vehicle: Vehicle, obs: Observations, keys: Sequence[str], **kw) -> list[dict[str, object]]:
    """Refit without each case and predict it: per left-out case and quantity, the
    prediction, its error and normalised residual, and the refit's estimates."""
    full = fit_steady(vehicle, obs, keys, **kw)
    out = []
    for c in obs.cases:
        rest = obs.without(c.name)
        try:
            f = fit_steady(vehicle, rest, keys, guesses=full.states, **{k: v for k, v in kw.items() if k != "guesses"})
            pred = predict(vehicle, Observations(obs.name, "", (c,)), keys, f.estimate, {c.name: full.states[c.name]})
        except (TrimError, InputError) as exc:
            out.append({"left_out": c.name, "error": str(exc)})
            continue
        for row in pred:
            out.append({"left_out": c.name, **row, "error_pct": 100 * (row["model"] - row["observed"]) / row["observed"]
                        if row["observed"] else math.nan,
                        "estimates": dict(zip(keys, map(float, f.estimate)))})
    return out
