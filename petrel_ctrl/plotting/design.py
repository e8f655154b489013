"""Design figures: Bode plots of the design channels, linear-validity steps, the MPC
tuning trade-off."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from ..analysis import Validity
from .common import _DEG

__all__ = ["bode_channels", "validity_steps", "mpc_tradeoff"]


def bode_channels(title: str, curves: dict[str, list[tuple[str, np.ndarray, np.ndarray]]],
                  units: dict[str, str] | None = None) -> Figure:
    """Bode plots: one row per channel, ``curves[channel] = [(label, omega [rad/s], G(j omega))]``.

    A channel is named ``"input -> output"``; ``units`` maps signal names to units, so each
    row says what its gain is per what (e.g. theta / lp [rad/m]).  Phases are unwrapped
    along each curve and shifted by whole turns: the first curve starts in (-270, 90] deg
    and every other within 180 deg of it, so the same channel at another trim is not drawn
    a full turn away.
    """
    units = units or {}
    n = len(curves)
    fig, axes = plt.subplots(n, 2, figsize=(12, 2.4 * n + 0.8), layout="constrained", squeeze=False)
    for row, (name, lines) in enumerate(curves.items()):
        ref = None
        for k, (label, w, G) in enumerate(lines):
            ph = np.degrees(np.unwrap(np.angle(G)))
            if ref is None:
                # the first curve starts in (-270, 90] deg: a negative DC gain reads -180 deg,
                # an integrator -90, in every figure
                ph -= 360.0 * np.ceil((ph[0] - 90.0) / 360.0)
                ref = ph[0]
            else:
                ph -= 360.0 * np.round((ph[0] - ref) / 360.0)
            axes[row, 0].semilogx(w, 20 * np.log10(np.abs(G)), color=f"C{k}", label=label)
            axes[row, 1].semilogx(w, ph, color=f"C{k}", label=label)
        inp, _, out = name.partition(" -> ")
        per = f" re 1 {units.get(out, '?')}/{units.get(inp, '?')}" if units else ""
        axes[row, 0].set_ylabel(f"{out} / {inp}\n|G| [dB{per}]", fontsize=9)
        axes[row, 1].set_ylabel(f"{out} / {inp}\nphase [deg]", fontsize=9)
        for ax in axes[row]:
            ax.grid(True, which="both", alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("frequency omega [rad/s]")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(title, fontsize=10)
    return fig


def validity_steps(title: str, validities: Sequence[Validity], units: Mapping[str, tuple[str, float]]) -> Figure:
    """Linear against nonlinear step responses, one row per input (:class:`Validity`
    results; ``units[input] = (unit label, scale from SI)``, e.g. ('deg', 180 / pi)).

    Left columns: the responses of the step whose error is nearest the threshold (solid
    nonlinear, dashed linear); right: the prediction error against the step amplitude,
    with the threshold (dashed), the limit (solid) and, as red crosses along the top, the
    steps that left the model's domain.  Inputs whose every step was skipped are left out.
    """
    rows = []
    for v in validities:
        shown = [k for k, r in enumerate(v.responses) if r is not None]
        if not shown:
            continue
        j = min(shown, key=lambda k: abs(v.errors[k] - v.threshold) if np.isfinite(v.errors[k]) else np.inf)
        unit, s = units[v.input]
        rows.append((v.input, list(v.outputs), v.t, v.responses[j][0], v.responses[j][1], v.amplitudes[j] * s,
                     np.abs(v.amplitudes) * s, v.errors, None if v.limit is None else v.limit * s, unit,
                     v.threshold))
    n = max(len(rows), 1)
    fig, axes = plt.subplots(n, 3, figsize=(14, 2.6 * n + 0.8), layout="constrained", squeeze=False)
    for row, (inp, outs, t, y_nl, y_lin, amp, amps, errs, limit, unit, threshold) in enumerate(rows):
        for j, o in enumerate(outs[:2]):
            scale, u = (_DEG, "deg") if o in ("theta", "phi", "psi", "alpha", "beta", "path_angle") else \
                ((_DEG, "deg/s") if o in ("p", "q", "r") else (1.0, "m/s" if o in ("u", "v", "w", "depth_rate") else "m"))
            ax = axes[row, j]
            ax.plot(t, y_nl[j] * scale, color="C0", label="nonlinear")
            ax.plot(t, y_lin[j] * scale, "--", color="C1", label="linear")
            ax.set_ylabel(f"d{o} [{u}]")
            ax.set_title(f"step {inp} {amp:+.3g} {unit}", fontsize=9)
            ax.grid(True, alpha=0.3)
            ax.set_xlabel("time [s]")
        axes[row, 0].legend(fontsize=7)
        ax = axes[row, 2]
        ok = np.isfinite(errs)
        ax.loglog(np.abs(amps[ok]), np.maximum(errs[ok], 1e-6), "o-")
        ax.axhline(threshold, color="r", lw=0.8, ls="--")
        out = np.isinf(errs)
        if out.any():  # no error to plot: marked at the top, at their amplitudes
            ax.plot(np.abs(amps[out]), np.full(int(out.sum()), 0.95), "x", color="r", ms=7,
                    transform=ax.get_xaxis_transform(), label="left the model's domain")
            ax.legend(fontsize=7, loc="lower right")
        if limit is not None:
            ax.axvline(limit, color="r", lw=0.8)
            x0, x1 = np.log(np.abs(amps[ok]).min()), np.log(np.abs(amps[ok]).max())
            right = x1 > x0 and (np.log(limit) - x0) / (x1 - x0) > 0.6
            ax.text(limit, 1.4 * threshold, f" {limit:.3g} {unit} ", color="r", fontsize=8,
                    ha="right" if right else "left", va="bottom",
                    bbox={"facecolor": "white", "edgecolor": "none", "pad": 1})
        ax.set_xlabel(f"|step of {inp}| [{unit}]")
        ax.set_ylabel("linear prediction error [-]")
        ax.grid(True, which="both", alpha=0.3)
    fig.suptitle(title, fontsize=10)
    return fig


def mpc_tradeoff(rows: list[dict], title: str, best: dict | None = None) -> Figure:
    """Tracking against effort for each horizon (left) and solve time against horizon
    (right); ``best`` (:func:`petrel_ctrl.mpc_sweep.recommend`) ringed and named."""
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 4.6), layout="constrained")
    horizons = sorted({r["horizon"] for r in rows})
    # the tracking measure the recommendation used: settling if every run settled, else RMSE
    settled_all = all(r["depth_settling_s"] is not None and np.isfinite(r["depth_settling_s"]) for r in rows)
    key = "depth_settling_s" if settled_all else "depth_rmse_m"
    for i, N in enumerate(horizons):
        rr = sorted((r for r in rows if r["horizon"] == N), key=lambda r: r["effort_scale"])
        x = [r["rudder_travel_rad"] for r in rr]
        y = [r[key] if r[key] is not None else np.nan for r in rr]
        a1.plot(x, y, "o-", color=f"C{i}", label=f"horizon {N}")
        for r, xi, yi in zip(rr, x, y):
            a1.annotate(f"x{r['effort_scale']:g}", (xi, yi), textcoords="offset points", xytext=(4, 4), fontsize=7)
    a1.set_xlabel("rudder travel [rad] (effort)")
    a1.set_ylabel("depth-step settling time [s] (tracking)" if settled_all else
                  "depth RMSE [m] (tracking; not every run's step settled)")
    # from zero, so that differences read in proportion (a bound-limited step barely moves)
    vals = [r[key] for r in rows if r[key] is not None and np.isfinite(r[key])]
    a1.set_ylim(0.0, 1.15 * max(vals) if vals and max(vals) > 0 else 1.0)
    if best is not None:
        a1.plot(best["rudder_travel_rad"], best[key], "o", ms=14, mfc="none", mec="k",
                label=f"recommended: N {best['horizon']}, x{best['effort_scale']:g}")
    a1.set_title("effort weight scale (labels) against tracking", fontsize=9)
    a1.legend(fontsize=8, loc="lower left")
    # every run's own figures (the table's), and a line through each horizon's worst run
    for k, (col, mark, what) in enumerate((("median_solve_ms", "o", "median step (most: the unconstrained "
                                                                  "optimum, no OSQP)"),
                                           ("p95_solve_ms", "s", "95th percentile (OSQP, bounds active)"))):
        a2.plot([r["horizon"] for r in rows], [r[col] for r in rows], mark, color=f"C{k}", ms=4, alpha=0.6)
        a2.plot(horizons, [max(r[col] for r in rows if r["horizon"] == N) for N in horizons], mark + "-",
                color=f"C{k}", label=f"{what}: each run, the line its worst")
    a2.set_xlabel("horizon [samples]")
    a2.set_ylabel("QP solve time per step [ms]")
    a2.set_yscale("log")  # the median step skips OSQP (unconstrained optimum); p95 is OSQP's
    a2.set_title("solver cost of the horizon", fontsize=9)
    a2.legend(fontsize=8)
    for a in (a1, a2):
        a.grid(True, alpha=0.3)
    fig.suptitle(title, fontsize=10)
    return fig
