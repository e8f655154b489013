"""Trim and eigenvalue maps across the envelope's families."""

from __future__ import annotations

import textwrap

import matplotlib.pyplot as plt
import numpy as np
from matplotlib import colors
from matplotlib.figure import Figure
from matplotlib.ticker import FixedLocator, NullFormatter, ScalarFormatter

from ..signals import CONTROL_NAMES, CONTROL_UNITS
from ..trim import Family, TrimPoint
from .common import _DEG

__all__ = ["TRIM_QUANTITIES", "trim_map", "eigen_map"]


def _q_state(name: str, deg: bool = True):
    i = ("u", "v", "w", "p", "q", "r", "phi", "theta").index(name)
    return lambda tp: tp.x[i] * (_DEG if deg else 1.0)


#: Quantities a trim map can show: name -> (axis label, function of a TrimPoint).
TRIM_QUANTITIES = {
    "speed": ("speed V [m/s]", lambda tp: tp.outputs["speed"]),
    "path_angle": ("glide path angle [deg] (+ climb)", lambda tp: tp.outputs["path_angle"] * _DEG),
    "alpha": ("attack angle alpha [deg]", lambda tp: tp.outputs["alpha"] * _DEG),
    "beta": ("sideslip beta [deg]", lambda tp: tp.outputs["beta"] * _DEG),
    "theta": ("pitch theta [deg]", _q_state("theta")),
    "phi": ("roll phi [deg]", _q_state("phi")),
    "radius": ("turning radius [m]", lambda tp: tp.outputs["radius"]),
    "turn_rate": ("turn rate [deg/s]", lambda tp: tp.psi_dot * _DEG),
    "sink_rate": ("vertical speed [m/s] (+ down)",
                  lambda tp: -tp.outputs["speed"] * np.sin(tp.outputs["path_angle"])),
    **{n: (f"{n} [{'deg' if u == 'rad' else u}]",
           (lambda i, d: (lambda tp: tp.u[i] * (_DEG if d else 1.0)))(i, u == "rad"))
       for i, (n, u) in enumerate(zip(CONTROL_NAMES, CONTROL_UNITS))},
}


def trim_map(title: str, families: dict[str, Family], x: str, panels: list[str],
             log_x: bool = False) -> Figure:
    """Trim quantities against one swept quantity, one line per family.

    ``x`` and ``panels`` are keys of :data:`TRIM_QUANTITIES`.  The end of a family that
    stopped at the envelope edge is marked with an x and the reason's first words.
    """
    ncol = 2
    nrow = int(np.ceil(len(panels) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(11, 2.9 * nrow + 0.6), layout="constrained",
                             squeeze=False)
    xlabel, xf = TRIM_QUANTITIES[x]
    for ax, name in zip(axes.flat, panels):
        ylabel, yf = TRIM_QUANTITIES[name]
        for k, (label, fam) in enumerate(families.items()):
            pts: list[TrimPoint] = list(fam.points)
            xs = np.array([xf(p) for p in pts])
            ys = np.array([yf(p) for p in pts])
            ys = np.where(np.abs(ys) < 1e-10, 0.0, ys)  # round-off of symmetric trims
            ax.plot(xs, ys, ".-", color=f"C{k}", ms=4, label=label)
            if fam.stop_reason and pts:
                ax.plot(xs[-1], ys[-1], "x", color=f"C{k}", ms=9, mew=2)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        if log_x:
            ax.set_xscale("log")
            ax.xaxis.set_major_locator(FixedLocator([1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000]))
            ax.xaxis.set_major_formatter(ScalarFormatter())
            ax.xaxis.set_minor_formatter(NullFormatter())
        ax.grid(True, alpha=0.3)
    for ax in list(axes.flat)[len(panels):]:
        ax.set_visible(False)
    axes.flat[0].legend(fontsize=8)
    notes = [f"{label}: {fam.stop_reason.split(':')[0]}" for label, fam in families.items()
             if fam.stop_reason]
    notes += [f"{label}: no equilibrium for the first {len(fam.skipped)} value(s) of the sweep"
              for label, fam in families.items() if fam.skipped]
    text = title
    if notes:
        text += "\n" + textwrap.fill("; ".join(notes) + ". x: last point before the envelope edge.", 130)
    fig.suptitle(text, fontsize=10)
    return fig


#: sequential colour maps of clearly different hue, one per family on a shared figure
_FAMILY_CMAPS = ("Blues", "Oranges", "Greens", "Purples")


def _sweep_norm(values: np.ndarray) -> colors.Normalize:
    """Log colour scale for a sweep that spans a decade or more of positive values (radius),
    linear otherwise (speed, path angle)."""
    v = np.asarray(values, dtype=float)
    if np.all(v > 0) and v.max() / v.min() >= 10:
        return colors.LogNorm(v.min(), v.max())
    lo, hi = float(np.min(v)), float(np.max(v))
    return colors.Normalize(lo, hi if hi > lo else lo + 1.0)


def eigen_map(title: str, sweeps: dict[str, tuple[str, np.ndarray, list[list[tuple[complex, str]]]]]) -> Figure:
    """Eigenvalues across trim families: a root locus in the operating point.

    ``sweeps[family] = (sweep label with unit, sweep values (n,), modes of point i as
    [(eigenvalue [1/s], mode name)])``.  Left: every mode; right: the slow ones
    (|Re| < 0.2 1/s), its imaginary axis fitted to them.  Integrators (lambda = 0) are not
    shown.  Each family has its own hue (darker = larger sweep value; log scale for a sweep
    spanning decades) and marker; the modes are named at the family's last point.
    """
    fig, axes = plt.subplots(1, 2, figsize=(13, 5.6), layout="constrained")
    markers = ["o", "s", "^", "D"]
    slow_im = [0.05]
    named: list[tuple[complex, str]] = []  # modes to name: each family's last point
    for k, (fam, (cbar_label, values, mode_lists)) in enumerate(sweeps.items()):
        pts = [(v, e, lab) for v, mm in zip(values, mode_lists) for e, lab in mm if abs(e) > 1e-8]
        if not pts:
            continue
        c = np.array([p[0] for p in pts])
        z = np.array([p[1] for p in pts])
        z = np.concatenate([z, np.conj(z[z.imag > 0])])
        c = np.concatenate([c, c[np.array([p[1].imag > 0 for p in pts])]])
        cmap = plt.get_cmap(_FAMILY_CMAPS[k % len(_FAMILY_CMAPS)])
        norm = _sweep_norm(values)
        for ax in axes:
            sc = ax.scatter(z.real, z.imag, c=c, cmap=colors.ListedColormap(cmap(np.linspace(0.35, 1.0, 256))),
                            norm=norm, marker=markers[k % len(markers)], s=22, label=fam,
                            edgecolors="0.3", linewidths=0.3)
        slow_im += [abs(x.imag) for x in z if abs(x.real) < 0.2]
        cb = fig.colorbar(sc, ax=axes, shrink=0.8, pad=0.01, aspect=30)
        cb.set_label(f"{fam}: {cbar_label}", fontsize=8)
        named += [(e, lab) for e, lab in mode_lists[-1] if abs(e) >= 1e-8 and e.imag >= 0]
    for ax in axes:
        ax.axvline(0, color="k", lw=0.8)
        ax.axhline(0, color="0.7", lw=0.5)
        ax.set_xlabel("Re(lambda) [1/s]")
        ax.set_ylabel("Im(lambda) [rad/s]")
        ax.grid(True, alpha=0.3)
    ylim = 1.2 * max(slow_im)
    axes[1].set_xlim(-0.2, 0.02)
    axes[1].set_ylim(-ylim, ylim)
    axes[1].set_title("slow modes (|Re| < 0.2 1/s); dotted: constant damping", fontsize=9)
    axes[0].set_title("all modes", fontsize=9)
    for zeta in (0.1, 0.3, 0.7):
        wn = np.linspace(0, 4 * ylim, 50)
        for sgn in (1, -1):
            axes[1].plot(-zeta * wn, sgn * wn * np.sqrt(1 - zeta**2), ":", color="0.6", lw=0.7)
        # label each line where it leaves the plot (top edge or left edge)
        t = min(ylim * 0.92 / np.sqrt(1 - zeta**2), 0.19 / zeta)
        axes[1].text(-zeta * t, t * np.sqrt(1 - zeta**2), f"zeta {zeta}", fontsize=7, color="0.45",
                     ha="left", va="bottom")
    # name the modes, skipping a name that would sit on one already placed (5 % of the axes)
    for ax in axes:
        (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
        placed: list[tuple[float, float]] = []
        for e, lab in named:
            if not (x0 <= e.real <= x1 and y0 <= e.imag <= y1):
                continue
            u, v = (e.real - x0) / (x1 - x0), (e.imag - y0) / (y1 - y0)
            if any(abs(u - a) < 0.12 and abs(v - b) < 0.05 for a, b in placed):
                continue
            placed.append((u, v))
            ax.annotate(lab, (e.real, e.imag), xytext=(4, 4), textcoords="offset points", fontsize=7, color="0.2")
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside lower center", ncol=len(sweeps), fontsize=8)
    fig.suptitle(title, fontsize=11)
    return fig
