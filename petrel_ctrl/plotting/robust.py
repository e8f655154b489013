"""Robust-design figures: nominal against robust design on every plant of a design set,
what robustness costs (a loop's worst performance against its margin floor), and the
nonlinear campaign's spec fractions by plant family, and the cruise gain schedule's margins
across speed."""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

__all__ = ["robust_members", "robust_tradeoff", "robust_spec_fractions", "schedule_margins"]

_COLORS = {"nominal": "0.6", "robust": "tab:blue"}


_TITLES = {"heading_overshoot_pct": "heading step overshoot [%]", "depth_overshoot_pct": "depth step overshoot [%]",
           "input_disk_margin": "input disk margin, loop at a time [-]",
           "multiloop_output_disk_margin": "multi-loop output disk margin [-]"}


def robust_members(title: str, labels: Sequence[str], panels: Sequence[tuple[str, float | None, bool]],
                   values: dict[str, dict[str, Sequence[float]]]) -> Figure:
    """One panel per criterion (``panels``: its name, the limit drawn, True if larger is
    better), a pair of bars per plant: the nominal and the robust design's value
    (``values[design][criterion]``, in ``labels``' order); one legend for all, below."""
    n = len(labels)
    fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 0.26 * n + 1.8), sharey=True,
                             layout="constrained")
    y = np.arange(n)
    for ax, (name, limit, larger_better) in zip(np.atleast_1d(axes), panels):
        for k, design in enumerate(("nominal", "robust")):
            v = np.asarray(values[design][name], dtype=float)
            ax.barh(y + (0.2 if k == 0 else -0.2), v, height=0.4, color=_COLORS[design], label=f"{design} design")
        if limit is not None:
            ax.axvline(limit, color="tab:red", lw=1.2, ls="--", label="spec limit / review floor")
        ax.set_title(_TITLES.get(name, name), fontsize=9)
        ax.grid(axis="x", alpha=0.3)
    axes = np.atleast_1d(axes)
    handles, names = axes[0].get_legend_handles_labels()
    fig.legend(handles, names, loc="outside lower center", ncol=3, fontsize=8)
    axes[0].set_yticks(y, labels, fontsize=7)
    axes[0].invert_yaxis()
    fig.suptitle(title, fontsize=10)
    return fig


def robust_tradeoff(title: str, rows: Sequence[dict]) -> Figure:
    """The worst plant's step IAE [s] of a loop tuned for each disk-margin floor, with the
    worst disk margin reached; floors the tuner could not meet are hollow."""
    fig, ax = plt.subplots(figsize=(6.4, 3.8), layout="constrained")
    f = np.array([r["disk_floor"] for r in rows])
    iae = np.array([r["worst_iae_s"] for r in rows], dtype=float)
    ok = np.array([bool(r["feasible"]) for r in rows])
    ax.plot(f, iae, color="tab:blue", lw=1)
    ax.plot(f[ok], iae[ok], "o", color="tab:blue", label="every constraint met")
    if np.any(~ok):
        ax.plot(f[~ok], iae[~ok], "o", mfc="none", color="tab:red", label="not met (the tuner's best)")
    nominal = rows[0]["nominal_worst_iae_s"] if rows else np.nan
    if np.isfinite(nominal):
        ax.axhline(nominal, color="0.5", ls=":", label=f"nominal gains: {nominal:.3g} s")
    ax.set_xlabel("disk margin floor on every plant [-]")
    ax.set_ylabel("worst plant's step IAE [s]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title, fontsize=10)
    return fig


def robust_spec_fractions(title: str, groups: Sequence[tuple[str, float, float | None]]) -> Figure:
    """Spec fractions [%] per (controller and plant family): (label, nominal, robust or None)."""
    fig, ax = plt.subplots(figsize=(7.2, 0.55 * len(groups) + 2.0), layout="constrained")
    y = np.arange(len(groups))
    nominal = [g[1] for g in groups]
    robust = [np.nan if g[2] is None else g[2] for g in groups]
    ax.barh(y + 0.2, nominal, height=0.4, color=_COLORS["nominal"], label="nominal design")
    ax.barh(y - 0.2, robust, height=0.4, color=_COLORS["robust"], label="robust PID (the MPC flown again, unchanged)")
    for yi, (a, b) in enumerate(zip(nominal, robust)):
        ax.text(a + 0.5, yi + 0.2, f"{a:.1f}", va="center", fontsize=7)
        if np.isfinite(b):
            ax.text(b + 0.5, yi - 0.2, f"{b:.1f}", va="center", fontsize=7)
    ax.axvline(90, color="tab:red", ls="--", lw=1, label="PID target 90 %")
    ax.set_yticks(y, [g[0] for g in groups], fontsize=8)
    ax.invert_yaxis()
    ax.set_xlim(0, 105)
    ax.set_xlabel("runs meeting the scenario's spec [%]")
    fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncol=3, fontsize=7)
    ax.set_title(title, fontsize=10)
    return fig


def schedule_margins(title: str, checks: dict[str, dict]) -> Figure:
    """The gain schedule's smallest loop-break disk margin (left) and its multi-loop margins
    (right) against speed [m/s], one line per plant (``checks``: label -> a
    :meth:`~petrel_ctrl.robust.schedule.ScheduleCheck.summary`), the schedule's nodes and
    the review's floors marked."""
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(9.6, 3.8), layout="constrained", sharex=True)
    floor = next(iter(checks.values()))["floor"] if checks else 0.5
    for (label, c), color in zip(checks.items(), ("tab:blue", "tab:orange", "tab:green", "tab:red")):
        v = [r["speed"] for r in c["rows"]]
        ax.plot(v, [r["min_break_margin"] for r in c["rows"]], "o-", ms=3, color=color, label=label)
        bx.plot(v, [r["multiloop_input"] for r in c["rows"]], "o-", ms=3, color=color, label=f"{label}, all inputs")
        bx.plot(v, [r["multiloop_output"] for r in c["rows"]], "s--", ms=3, color=color, label=f"{label}, all outputs")
    nodes = next(iter(checks.values()))["nodes_mps"] if checks else []
    for a in (ax, bx):
        for n in nodes:
            a.axvline(n, color="0.8", lw=0.8, zorder=0)
        a.set_xlabel("cruise speed [m/s] (grey: the schedule's nodes)")
        a.grid(alpha=0.3)
    ax.axhline(floor, color="tab:red", ls=":", label=f"floor {floor:g}")
    bx.axhline(0.5, color="tab:red", ls=":", label="inputs' pass floor 0.5")
    bx.axhline(0.3, color="0.4", ls=":", label="outputs' pass floor 0.3")
    ax.set_ylabel("smallest loop-at-a-time disk margin [-]")
    bx.set_ylabel("multi-loop disk margin [-]")
    ax.legend(fontsize=8)
    bx.legend(fontsize=7, ncol=2)
    fig.suptitle(title, fontsize=10)
    return fig

