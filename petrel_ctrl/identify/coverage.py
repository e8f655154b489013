"""Are the fit's intervals calibrated?  Coverage by simulation: a known vehicle flown through
the same manoeuvre under many noise seeds, each series fitted, and the fraction of fits
whose 95 % interval (estimate +- 1.96 standard errors) holds the true value, per parameter.

A calibrated fit covers its truth 95 % of the time; fewer says the standard errors are too
small (a Wilson interval on the fraction says whether the difference is more than the
seeds' own scatter).  :func:`coverage_trial` is one seed (plain data in and out, so it runs
on a Dask worker); :func:`coverage_summary` the fractions.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ..params import Vehicle
from .series import fit_series, simulate_series, steady_start

__all__ = ["Z95", "coverage_trial", "coverage_summary", "wilson_interval"]

#: the two-sided 95 % normal quantile
Z95 = 1.959963984540054


def coverage_trial(truth: Vehicle, start: Vehicle, keys: Sequence[str], truth_values: Mapping[str, float],
                   t: np.ndarray, controls: np.ndarray, sigma: Mapping[str, float], seed: int,
                   depth: float = 10.0) -> dict[str, Any]:
    """One seed: ``truth`` flown under ``controls`` (held per sample of ``t`` [s]) from its
    steady motion at the first controls, ``depth`` [m] deep, measured with ``sigma``'s noise
    of ``seed``, and ``keys`` fitted from ``start``.  Returns the estimates, standard errors,
    normalised errors (estimate - truth) / standard error, chi2 and degrees of freedom."""
    s = simulate_series(truth, steady_start(truth, controls[0], depth=depth), t, controls, sigma, seed=seed,
                        name=f"seed {seed}")
    fit = fit_series(start, (s,), keys)
    est, se = fit.estimate, fit.std_error
    return {"seed": int(seed), "converged": bool(fit.converged), "chi2": float(fit.chi2), "dof": int(fit.dof),
            "estimate": {k: float(est[i]) for i, k in enumerate(keys)},
            "std_error": {k: float(se[i]) for i, k in enumerate(keys)},
            "z": {k: float((est[i] - truth_values[k]) / se[i]) for i, k in enumerate(keys)}}


def wilson_interval(hits: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval of a binomial fraction ``hits / n`` (default 95 %)."""
    if n <= 0:
        return (math.nan, math.nan)
    p = hits / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (c - h, c + h)


def coverage_summary(trials: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Per parameter, of the converged trials: the fraction whose 95 % interval holds the
    truth, its Wilson interval, and the spread of the normalised errors (1 if calibrated);
    and the mean chi2 per degree of freedom (1 if the noise model is right)."""
    ok = [tr for tr in trials if tr["converged"]]
    out: dict[str, Any] = {"trials": len(trials), "converged": len(ok), "parameters": {}}
    if not ok:
        return out
    for k in ok[0]["z"]:
        z = np.array([tr["z"][k] for tr in ok])
        hits = int(np.count_nonzero(np.abs(z) <= Z95))
        lo, hi = wilson_interval(hits, len(ok))
        out["parameters"][k] = {"covered": hits, "fraction": hits / len(ok), "wilson_95": [lo, hi],
                                "z_std": float(np.std(z, ddof=1)) if len(z) > 1 else math.nan,
                                "z_mean": float(np.mean(z))}
    out["chi2_per_dof"] = float(np.mean([tr["chi2"] / tr["dof"] for tr in ok if tr["dof"] > 0]))
    return out
