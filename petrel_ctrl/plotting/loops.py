"""Closed-loop figures: sensitivity singular values, disk margins across the trim family,
and the nonlinear model's measured frequency response over the linear Bode."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from ..loops import LoopAnalysis, MeasuredResponse
from ..loops.review import DISK_FLOOR

__all__ = ["margin_envelope", "measured_bode", "sensitivity_sigma"]


def sensitivity_sigma(title: str, analyses: Mapping[str, LoopAnalysis]) -> Figure:
    """Largest singular value of S and T at the plant inputs (left) and outputs (right)
    [dB] against frequency [rad/s], one colour per loop (e.g. phase or controller), up to
    the Nyquist frequency."""
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.2), layout="constrained", sharey=True)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, (label, a) in enumerate(analyses.items()):
        c = colours[k % len(colours)]
        for ax, side in zip(axes, ("input", "output")):
            S, T = a.sigma[f"S_{side}"], a.sigma[f"T_{side}"]
            ax.semilogx(a.omega, 20 * np.log10(S), color=c, lw=1.6,
                        label=f"{label}: S (peak {20 * np.log10(a.peaks[f'S_{side}']):.1f} dB)")
            ax.semilogx(a.omega, 20 * np.log10(T), color=c, lw=1.0, ls="--",
                        label=f"{label}: T (peak {20 * np.log10(a.peaks[f'T_{side}']):.1f} dB)")
    for ax, side in zip(axes, ("inputs (loop broken at the commands)", "outputs (loop broken at the measurements)")):
        ax.axhline(0.0, color="0.5", lw=0.8)
        ax.axhline(6.0, color="0.5", lw=0.8, ls=":")
        ax.set_xlabel("frequency [rad/s]")
        ax.set_title(f"at the plant {side}", fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7, loc="lower left")
    axes[0].set_ylabel("largest singular value [dB]")
    lo = min(np.min(20 * np.log10(np.maximum(a.sigma[k], 1e-6))) for a in analyses.values() for k in a.sigma)
    axes[0].set_ylim(max(lo, -60.0), None)
    fig.suptitle(title)
    return fig


def margin_envelope(title: str, xlabel: str, designs: Mapping[str, Sequence[Mapping[str, object]]]) -> Figure:
    """Disk margins across the trim family: per design (e.g. 'PID fixed', 'MPC scheduled')
    the smallest loop-at-a-time input margin (solid) and the multi-loop input margin
    (dashed) against the family's value; an unstable or unanalysed point is drawn at 0
    with a cross."""
    fig, ax = plt.subplots(figsize=(10, 4.2), layout="constrained")
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, (label, rows) in enumerate(designs.items()):
        c = colours[k % len(colours)]
        by_value: dict[float, list[Mapping[str, object]]] = {}
        for r in rows:
            by_value.setdefault(float(r["value"]), []).append(r)
        xs = sorted(by_value)
        ax.plot(xs, _worst(by_value, xs, "input_disk_margin"), "-o", color=c, ms=4, label=f"{label}: loop-at-a-time")
        ax.plot(xs, _worst(by_value, xs, "multiloop_input_disk_margin"), "--", color=c, lw=1.0,
                label=f"{label}: all inputs at once")
        bad = [x for x in xs if any(r["verdict"] != "stable" for r in by_value[x])]
        if bad:
            ax.plot(bad, [0.0] * len(bad), "x", color=c, ms=9, mew=2, label=f"{label}: unstable / not analysed")
    # the design review's disk-margin floors: pass at or above the first, warn at or above the second
    for floor, word, grey in zip(DISK_FLOOR, ("pass", "warn"), ("0.4", "0.6")):
        ax.axhline(floor, color=grey, lw=0.8, ls=":")
        ax.text(1.0, floor, f" review {word} >= {floor:g}", transform=ax.get_yaxis_transform(), fontsize=7,
                va="bottom", ha="right")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("disk margin alpha at the plant inputs [-]")
    ax.set_ylim(bottom=-0.05)
    ax.grid(True, alpha=0.3)
    # beside the axes: two lines per design (four per kind) would cover the margins drawn
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    ax.set_title(title)
    return fig


def _worst(by_value: Mapping[float, list[Mapping[str, object]]], xs: list[float], key: str) -> list[float]:
    """The smallest margin over a trim's phases, 0 where any phase is not stable."""
    return [min(float(r[key]) if r["verdict"] == "stable" else 0.0 for r in by_value[x]) for x in xs]


def measured_bode(title: str, resp: MeasuredResponse, units: Mapping[str, str] | None = None) -> Figure:
    """Gain and phase of each output over the excited input: the exact linear response
    (line) and the nonlinear model's measured first harmonic at each amplitude (markers)."""
    units = units or {}
    n = len(resp.outputs)
    fig, axes = plt.subplots(n, 2, figsize=(12, 2.5 * n + 0.8), layout="constrained", squeeze=False)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    u_in = units.get(resp.input, "")
    for j, out in enumerate(resp.outputs):
        g_lin = resp.linear[:, j]
        wd, gd = (resp.omega_dense, resp.linear_dense[:, j]) if len(resp.omega_dense) else (resp.omega, g_lin)
        ph_d = np.degrees(np.unwrap(np.angle(gd)))
        # the dense curve on the branch of the principal phase at the first measured
        # frequency, and the measured frequencies' linear phase on it
        ph_d += 360.0 * np.round((np.degrees(np.angle(g_lin[0]))
                                  - np.interp(np.log(resp.omega[0]), np.log(wd), ph_d)) / 360.0)
        ph_lin = np.interp(np.log(resp.omega), np.log(wd), ph_d)
        axes[j, 0].loglog(wd, np.abs(gd), "-", color="k", lw=1.4, label="linear (exact, sampled)")
        axes[j, 1].semilogx(wd, ph_d, "-", color="k", lw=1.4)
        for ia, a in enumerate(resp.amplitudes):
            g = resp.measured[ia, :, j]
            # measured phase on the linear one's branch
            ph = ph_lin + np.degrees(np.angle(g / g_lin))
            c = colours[ia % len(colours)]
            axes[j, 0].loglog(resp.omega, np.abs(g), "o", color=c, ms=5, mfc="none", label=f"nonlinear, a = {a:.3g} {u_in}")
            axes[j, 1].semilogx(resp.omega, ph, "o", color=c, ms=5, mfc="none")
        axes[j, 0].set_ylabel(f"|{out} / {resp.input}| [{units.get(out, '')}/{u_in}]")
        axes[j, 1].set_ylabel(f"phase {out} / {resp.input} [deg]")
        for ax in axes[j]:
            ax.grid(True, which="both", alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("frequency [rad/s]")
    fig.suptitle(title)
    return fig
