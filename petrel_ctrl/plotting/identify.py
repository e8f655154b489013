"""Identification figures: the estimates' correlation matrix, and each observation's
normalised residual at the start and at the fit."""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

__all__ = ["correlation_heatmap", "residual_bars"]


def correlation_heatmap(title: str, keys: Sequence[str], corr: np.ndarray) -> Figure:
    """The correlation matrix of the estimates (NaN, an unidentifiable parameter's: grey)."""
    k = len(keys)
    fig, ax = plt.subplots(figsize=(1.3 * k + 3.5, 1.1 * k + 2.2), layout="constrained")
    m = np.ma.masked_invalid(np.asarray(corr, dtype=float))
    cmap = plt.get_cmap("RdBu_r").with_extremes(bad="0.8")
    im = ax.imshow(m, vmin=-1, vmax=1, cmap=cmap)
    for i in range(k):
        for j in range(k):
            v = corr[i][j]
            ax.text(j, i, "—" if not np.isfinite(v) else f"{v:.2f}", ha="center", va="center", fontsize=9,
                    color="w" if np.isfinite(v) and abs(v) > 0.6 else "k")
    ax.set_xticks(range(k), keys, rotation=30, ha="right", fontsize=8)
    ax.set_yticks(range(k), keys, fontsize=8)
    fig.colorbar(im, ax=ax, shrink=0.8, label="correlation")
    ax.set_title(title, fontsize=10)
    return fig


def residual_bars(title: str, labels: Sequence[str], start: Sequence[float], fitted: Sequence[float]) -> Figure:
    """Normalised residuals (model - observed) / sigma of every observation, at the start
    and at the fit, with the +-2 sigma band."""
    n = len(labels)
    fig, ax = plt.subplots(figsize=(10, 0.32 * n + 1.6), layout="constrained")
    y = np.arange(n)
    ax.barh(y + 0.2, start, height=0.4, color="0.7", label="start")
    ax.barh(y - 0.2, fitted, height=0.4, color="C0", label="fitted")
    ax.axvspan(-2, 2, color="C2", alpha=0.12, label="+-2 sigma")
    ax.axvline(0, color="k", lw=0.8)
    ax.set_yticks(y, labels, fontsize=8)
    ax.invert_yaxis()
    ax.set_xlabel("(model - observed) / sigma")
    lim = max(3.0, float(np.nanmax(np.abs(np.r_[start, fitted]))) * 1.05)
    ax.set_xlim(-lim, lim)
    ax.set_xscale("symlog", linthresh=3.0)
    ax.legend(fontsize=8, loc="lower right")
    ax.set_title(title, fontsize=10)
    ax.grid(True, axis="x", alpha=0.3)
    return fig
