"""Helpers shared by the figures: closing, segment marks, a minimum axis span."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from ..simulate import SimResult

__all__ = ["close"]


_DEG = 180.0 / np.pi


def close(fig: Figure) -> None:
    """Release a figure's memory (pyplot keeps a reference until closed)."""
    plt.close(fig)


def _segment_marks(ax: plt.Axes, res: SimResult) -> None:
    for _, t0, _ in res.segments[1:]:
        ax.axvline(t0, color="0.6", lw=0.8, ls=":")


def _label_segments(ax: plt.Axes, res: SimResult) -> None:
    # Names of the segments along the top of one panel, at each segment's middle.
    for label, t0, t1 in res.segments:
        if label:
            ax.text((t0 + t1) / 2, 1.02, label, transform=ax.get_xaxis_transform(),
                    ha="center", va="bottom", fontsize=8, color="0.35")


def _min_span(ax, span: float) -> None:
    """Widen a y-axis to at least ``span`` about its centre, so a held signal reads as flat
    rather than as round-off magnified to fill the panel."""
    lo, hi = ax.get_ylim()
    if abs(hi - lo) < span:
        c, inverted = 0.5 * (lo + hi), hi < lo
        lo, hi = c - span / 2, c + span / 2
        ax.set_ylim((hi, lo) if inverted else (lo, hi))
    ax.ticklabel_format(axis="y", useOffset=False)
