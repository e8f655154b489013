"""Time histories of open-loop runs and closed-loop scenarios."""

from __future__ import annotations

import textwrap
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from ..params import Vehicle
from ..signals import CONTROL_NAMES, CONTROL_UNITS
from ..simulate import SimResult
from .common import _DEG, _label_segments, _min_span, _segment_marks

__all__ = ["sim_time_histories", "closed_loop_figure"]


def _tracks(fig: Figure, ax: plt.Axes, gs: Any, res: SimResult) -> None:
    """The horizontal track (to scale) in ``ax`` and the 3-D track in the grid's last column."""
    ax.plot(res["y"], res["x"], lw=1.2)
    ax.plot(res["y"][0], res["x"][0], "o", color="g", ms=4, label="start")
    ax.plot(res["y"][-1], res["x"][-1], "o", color="r", ms=4, label="end")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("east y [m]")
    ax.set_ylabel("north x [m]")
    ax.set_title("horizontal track (equal scale)", fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="best")

    ax3 = fig.add_subplot(gs[:, 2], projection="3d")
    ax3.plot(res["y"], res["x"], res["z"], lw=1.2)
    # Axes to scale, except that no axis is drawn shorter than a third of the longest, so
    # a planar or shallow manoeuvre stays readable (the horizontal panel is to scale).
    spans = np.array([float(np.ptp(res[c])) for c in ("y", "x", "z")]) + 1e-9
    ax3.set_box_aspect(tuple(np.maximum(spans / spans.max(), 1 / 3)))
    ax3.scatter([res["y"][0]], [res["x"][0]], [res["z"][0]], color="g", s=20, label="start")
    ax3.scatter([res["y"][-1]], [res["x"][-1]], [res["z"][-1]], color="r", s=20, label="end")
    ax3.set_xlabel("east y [m]")
    ax3.set_ylabel("north x [m]")
    ax3.set_zlabel("depth z [m]")
    ax3.invert_zaxis()
    ax3.legend(fontsize=8, loc="upper left")
    ax3.set_title("3-D track", fontsize=10)


def sim_time_histories(vehicle: Vehicle, res: SimResult, title: str) -> Figure:
    """Time histories and 3-D track of a simulation (like the paper's Figs. 3-6).

    Panels: body velocities and speed [m/s]; body rates [deg/s]; Euler angles [deg]
    (heading wrapped to +-180); attack, sideslip and glide-path angles [deg]; depth [m];
    controls as a fraction of their Table 3 range; the 3-D track (north, east, depth).
    """
    fig = plt.figure(figsize=(15, 9.5), layout="constrained")
    gs = fig.add_gridspec(4, 3, width_ratios=[1, 1, 1.25])
    t = res.t
    axes = [fig.add_subplot(gs[i, j]) for i in range(4) for j in range(2)]

    ax = axes[0]
    for name in ("u", "v", "w"):
        ax.plot(t, res[name], label=name)
    ax.plot(t, res["speed"], "k--", lw=1, label="speed V")
    ax.set_ylabel("velocity [m/s]")

    ax = axes[1]
    for name in ("p", "q", "r"):
        ax.plot(t, res[name] * _DEG, label=name)
    ax.set_ylabel("body rate [deg/s]")

    ax = axes[2]
    ax.plot(t, res["phi"] * _DEG, label="roll phi")
    ax.plot(t, res["theta"] * _DEG, label="pitch theta")
    ax.set_ylabel("attitude [deg]")

    ax = axes[3]
    heading = (np.degrees(res["psi"]) + 180.0) % 360.0 - 180.0
    ax.plot(t, heading, ".", ms=1.2, color="C2", label="heading psi")
    ax.set_ylabel("heading [deg]")
    ax.set_ylim(-185, 185)
    ax.set_yticks([-180, -90, 0, 90, 180])

    ax = axes[4]
    ax.plot(t, res["alpha"] * _DEG, label="attack alpha")
    ax.plot(t, res["beta"] * _DEG, label="sideslip beta")
    ax.plot(t, res["path_angle"] * _DEG, label="glide path gamma (+ climb)")
    ax.set_ylabel("flow angle [deg]")

    ax = axes[5]
    ax.plot(t, res["depth"], color="C0", label="depth z")
    ax.invert_yaxis()
    ax.set_ylabel("depth [m]")

    ax = axes[6]
    lo, hi = np.array(vehicle.limits.lower), np.array(vehicle.limits.upper)
    for i, name in enumerate(CONTROL_NAMES):
        c = res.u[:, i]
        if np.any(c != 0.0):
            ax.step(t, c / np.maximum(np.abs(lo[i]), np.abs(hi[i])), where="post", label=name)
    ax.set_ylabel("control / limit [-]")
    ax.set_ylim(-1.05, 1.05)

    for ax in axes[:7]:
        _segment_marks(ax, res)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="best")
        ax.set_xlabel("time [s]")
    _label_segments(axes[0], res)
    _label_segments(axes[1], res)

    _tracks(fig, axes[7], gs, res)
    fig.suptitle(f"{title} — {vehicle.name}, reading {vehicle.reading}", fontsize=12)
    return fig


def closed_loop_figure(vehicle: Vehicle, res, title: str,
                       band: tuple[float, float] | None = None) -> Figure:
    """Closed-loop run: depth and heading against their references (``band``: a glide's
    yo band [m]), speed and attitude, actuator commands against the actual actuators, and
    the horizontal track."""
    fig = plt.figure(figsize=(15, 10), layout="constrained")
    gs = fig.add_gridspec(3, 3)
    t = res.t
    ax = fig.add_subplot(gs[0, 0])
    ax.plot(t, res["z"], label="depth z")
    if np.any(np.isfinite(res.refs["depth"])):
        ax.step(t, res.refs["depth"], "k--", where="post", lw=1, label="reference")
    if band is not None:
        for zb in band:
            ax.axhline(zb, color="k", ls="--", lw=1)
        ax.plot([], [], "k--", lw=1, label="yo band")
    ax.invert_yaxis()
    ax.set_ylabel("depth [m]")
    _min_span(ax, 0.2)
    ax = fig.add_subplot(gs[0, 1])
    ax.plot(t, np.degrees(res["psi"]), label="heading psi")
    ax.step(t, np.degrees(res.refs["heading"]), "k--", where="post", lw=1, label="reference")
    ax.set_ylabel("heading [deg]")
    _min_span(ax, 0.5)
    ax = fig.add_subplot(gs[1, 0])
    ax.plot(t, np.degrees(res["theta"]), label="pitch theta")
    ax.plot(t, np.degrees(res["phi"]), label="roll phi")
    ax.set_ylabel("attitude [deg]")
    _min_span(ax, 1.0)
    ax = fig.add_subplot(gs[1, 1])
    ax.plot(t, np.hypot(np.hypot(res["u"], res["v"]), res["w"]), label="speed V")
    if np.any(np.isfinite(res.refs["speed"])):
        ax.step(t, res.refs["speed"], "k--", where="post", lw=1, label="reference")
    ax.set_ylabel("speed over water [m/s]")
    _min_span(ax, 0.05)
    ax = fig.add_subplot(gs[2, 0:2])
    lo, hi = np.array(vehicle.limits.lower), np.array(vehicle.limits.upper)
    for i, name in enumerate(CONTROL_NAMES):
        a = res[f"{name}_actual"]
        if np.ptp(a) > 0 or np.any(res.u[:, i] != 0):
            s = max(abs(lo[i]), abs(hi[i]))
            ax.plot(t, a / s, color=f"C{i}", label=f"{name} (limit {s:.3g} {CONTROL_UNITS[i]})")
            ax.step(t, res.u[:, i] / s, ":", color=f"C{i}", where="post", lw=0.8)
    ax.set_ylabel("actuator / limit [-]  (dotted: command)")
    ax.set_ylim(-1.05, 1.05)
    ev = res.events
    if ev.get("not_solved"):
        ax.text(0.99, 0.04, f"MPC: {ev['not_solved']} of {ev['steps']} steps not solved; "
                f"{ev['fallback_shifted']} on the shifted plan, {ev['fallback_hold']} held",
                transform=ax.transAxes, ha="right", va="bottom", fontsize=9, color="C3",
                bbox={"facecolor": "white", "edgecolor": "C3", "pad": 3})
    for a in fig.axes:
        a.set_xlabel("time [s]")
        a.grid(True, alpha=0.3)
        a.legend(fontsize=8, loc="best")
    ax = fig.add_subplot(gs[:, 2])
    ax.plot(res["y"], res["x"])
    ax.plot(res["y"][0], res["x"][0], "go", ms=5, label="start")
    ax.plot(res["y"][-1], res["x"][-1], "ro", ms=5, label="end")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("east y [m]")
    ax.set_ylabel("north x [m]")
    ax.set_title("horizontal track", fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    # a long description (a scenario's, with the run's provenance) wraps instead of running off the figure
    fig.suptitle("\n".join(textwrap.wrap(title, 160)), fontsize=11)
    return fig
