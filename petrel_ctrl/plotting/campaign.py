"""A robustness campaign's figures: metric distributions by controller and plant family,
rank correlations with the sampled parameters, Sobol' indices (from the records and the
summary of :mod:`petrel_ctrl.campaign.report`; units as the summary's labels say)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from .. import kinds

__all__ = ["campaign_ecdf", "campaign_sensitivity", "campaign_sobol"]


def _finite(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def campaign_ecdf(runs: list[dict[str, Any]], dists: dict[str, Any]) -> Figure:
    """Each metric's distribution (ECDF) by controller (its kind's colour) and plant
    family (line style), from a campaign's flat records and its summary's
    ``distributions``; diverged runs have no metrics."""
    cols = list(dists)
    n = len(cols)
    ncol = min(3, max(n, 1))
    nrow = max(1, math.ceil(n / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(5.2 * ncol, 3.4 * nrow), layout="constrained", squeeze=False)
    styles = {name: k.color for name, k in kinds.KINDS.items()}
    plants = sorted({r["plant"] for r in runs})
    dashes = ["-", "--", ":", "-."]
    for ax, col in zip(axes.flat, cols):
        d = dists[col]
        for ctrl in d["by_controller"]:
            for k, plant in enumerate(plants):
                v = np.sort([r[col] for r in runs if r["controller"] == ctrl and r["plant"] == plant
                             and _finite(r.get(col))])
                if len(v):
                    ax.ecdf(v, color=styles.get(ctrl, "k"), ls=dashes[k % 4],
                            label=f"{ctrl}, {Path(plant).stem} ({len(v)})")
        ax.set_xlabel(f"{d['label']} [{d['unit']}]")
        ax.set_ylabel("fraction of runs <= x")
        ax.set_ylim(0.0, 1.02)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    fig.suptitle("Metric distributions (ECDF) by controller and plant family; diverged runs have no metrics")
    return fig


def campaign_sensitivity(sens: dict[str, Any]) -> Figure:
    """The rank correlation (Spearman rho) of each metric with each sampled parameter, one
    panel per controller, significant ones (p < 0.01) starred; from a summary's
    ``sensitivity``."""
    ctrls = list(sens["by_controller"])
    params = sens["parameters"]
    fig, axes = plt.subplots(1, len(ctrls), figsize=(max(6.0, 0.42 * len(params) + 3) * len(ctrls) / 1.3, 4.8),
                             layout="constrained", squeeze=False)
    for ax, ctrl in zip(axes.flat, ctrls):
        table = sens["by_controller"][ctrl]
        rows = list(table)
        M = np.full((len(rows), len(params)), np.nan)
        for i, col in enumerate(rows):
            for j, p in enumerate(params):
                if p in table[col]:
                    M[i, j] = table[col][p]["rho"]
        im = ax.imshow(M, cmap="RdBu_r", vmin=-1, vmax=1, aspect="auto")
        for i, col in enumerate(rows):
            for j, p in enumerate(params):
                if p in table[col] and table[col][p]["significant"]:
                    ax.text(j, i, "*", ha="center", va="center", fontsize=9)
        ax.set_xticks(range(len(params)), [p.split(".", 1)[1] for p in params], rotation=70, fontsize=7)
        ax.set_yticks(range(len(rows)), [c.removeprefix("m.") for c in rows], fontsize=7)
        ax.set_title(f"{ctrl}: Spearman rho (* p < 0.01)")
    fig.colorbar(im, ax=list(axes.flat), shrink=0.8)
    return fig


def campaign_sobol(sobol: dict[str, Any]) -> Figure:
    """Total Sobol' index of each output to each dimension, one panel per scenario and
    controller (blank: an output without indices)."""
    panels = [(sc, ctrl, t) for sc in sobol["scenarios"] for ctrl, t in sc["by_controller"].items() if t["outputs"]]
    width = max(6.0, 0.42 * max(len(sc["dimensions"]) for sc, _, _ in panels) + 3)
    fig, axes = plt.subplots(1, len(panels), figsize=(width * len(panels) / 1.3, 4.8), layout="constrained",
                             squeeze=False)
    for ax, (sc, ctrl, t) in zip(axes.flat, panels):
        rows, dims = list(t["outputs"]), sc["dimensions"]
        M = np.array([[t["outputs"][o]["indices"][d]["total"] for d in dims] for o in rows])
        im = ax.imshow(np.clip(M, 0.0, 1.0), cmap="viridis", vmin=0, vmax=1, aspect="auto")
        ax.set_xticks(range(len(dims)), [d.split(".", 1)[1] for d in dims], rotation=70, fontsize=7)
        ax.set_yticks(range(len(rows)), [t["outputs"][o]["label"] for o in rows], fontsize=7)
        ax.set_title(f"{sc['scenario']}, {ctrl}: total Sobol' index ST (shown clipped to 0..1)", fontsize=9)
    fig.colorbar(im, ax=list(axes.flat), shrink=0.8)
    return fig
