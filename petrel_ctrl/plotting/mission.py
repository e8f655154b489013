"""Figures of a mission: the track map, the depth and mode timeline, the controls, the energy
by leg and subsystem, and the planner's energy-per-km map."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Patch

from ..signals import CONTROL_NAMES, CONTROL_UNITS

__all__ = ["mission_track", "mission_timeline", "mission_controls", "mission_energy", "energy_per_km_map"]

_MODE_COLOURS = {"glide": "tab:blue", "cruise": "tab:orange", "surface": "tab:green"}
_MODES = ("glide", "cruise", "surface")
_STATE_COLOURS = {"to_glide": "#9ecae1", "dive": "#3182bd", "climb": "#6baed6", "to_thrust": "#fdae6b",
                  "cruise": "#e6550d", "ascend": "#a1d99b", "surface": "#31a354", "done": "#bbbbbb"}


def _runs(codes: np.ndarray) -> list[tuple[int, int, int]]:
    """(code, first index, last index + 1) of each run of equal codes."""
    edges = np.flatnonzero(np.diff(codes)) + 1
    starts = np.r_[0, edges]
    ends = np.r_[edges, len(codes)]
    return [(int(codes[s]), int(s), int(e)) for s, e in zip(starts, ends)]


def mission_track(res: Any, mission: Any, title: str) -> Figure:
    """The horizontal track to scale, coloured by mode; the navigation estimate dashed; the
    waypoints with their acceptance circles; the surface current as arrows."""
    fig, ax = plt.subplots(figsize=(8.5, 7.0), constrained_layout=True)
    n, e = res.north, res.east
    for code, s, f in _runs(res.mode):
        ax.plot(e[s:f + 1], n[s:f + 1], color=_MODE_COLOURS[_MODES[code]], lw=1.8)
    ax.plot(res["east_nav"], res["north_nav"], "k--", lw=0.7, alpha=0.6, label="navigation estimate")
    for leg in mission.legs:
        wp = getattr(leg, "waypoint", None)
        if wp is not None:
            ax.add_patch(Circle((wp[1], wp[0]), leg.acceptance_radius, fill=False, ls=":", color="k", lw=0.8))
            ax.plot(wp[1], wp[0], "kx", ms=7)
    for f in res.fixes:
        ax.plot(f["east"], f["north"], "^", color="tab:green", ms=7, mec="k", mew=0.5)
    ax.plot(e[0], n[0], "o", color="g", ms=6)
    ax.plot(e[-1], n[-1], "s", color="r", ms=6)
    ax.set_aspect("equal", adjustable="datalim")
    ax.margins(0.08)
    # the current at the surface and at depth_deep, on a grid over the track
    c = np.array(mission.current.parameters())
    if np.any(c[:4] != 0):
        x0, x1 = ax.get_xlim()
        y0, y1 = ax.get_ylim()
        gx, gy = np.meshgrid(np.linspace(x0, x1, 6)[1:-1], np.linspace(y0, y1, 6)[1:-1])
        q = ax.quiver(gx, gy, np.full(gx.shape, c[1]), np.full(gx.shape, c[0]), color="tab:purple", alpha=0.55,
                      width=0.004)
        ax.quiverkey(q, 0.97, 0.03, float(np.hypot(c[0], c[1])) or 0.1,
                     f"surface current {np.hypot(c[0], c[1]):.2f} m/s", labelpos="W", coordinates="axes",
                     fontproperties={"size": 8})
    handles = [Patch(color=_MODE_COLOURS[m], label=m) for m in _MODES]
    handles += [plt.Line2D([], [], ls="--", color="k", lw=0.7, label="navigation estimate"),
                plt.Line2D([], [], marker="x", ls="", color="k", label="waypoint (acceptance circle)"),
                plt.Line2D([], [], marker="^", ls="", color="tab:green", mec="k", label="position fix")]
    ax.legend(handles=handles, fontsize=8, loc="best")
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.grid(True, alpha=0.3)
    ax.set_title(title, fontsize=10)
    return fig


def mission_timeline(res: Any, title: str, states: Sequence[str], min_depth: float = 0.0) -> Figure:
    """Depth against time coloured by mode (with the surface guard's ``min_depth`` [m] as a
    dashed line when there is one), the machine's state as a band, heading and its reference."""
    fig, axs = plt.subplots(3, 1, figsize=(11, 7.5), sharex=True, constrained_layout=True,
                            gridspec_kw={"height_ratios": [3, 0.6, 2]})
    t = res.t / 60.0
    z = res["z"]
    for code, s, f in _runs(res.mode):
        axs[0].plot(t[s:f + 1], z[s:f + 1], color=_MODE_COLOURS[_MODES[code]], lw=1.4)
    handles = [Patch(color=_MODE_COLOURS[m], label=m) for m in _MODES]
    if min_depth > 0:
        handles.append(axs[0].axhline(min_depth, color="0.35", ls="--", lw=0.9,
                                      label=f"surface guard ({min_depth:g} m)"))
    axs[0].invert_yaxis()
    axs[0].set_ylabel("depth [m]")
    axs[0].grid(True, alpha=0.3)
    axs[0].legend(handles=handles, fontsize=8, loc="lower right")
    axs[0].set_title(title, fontsize=10)
    seen = []
    for code, s, f in _runs(res.state):
        name = states[code]
        axs[1].axvspan(t[s], t[min(f, len(t) - 1)], color=_STATE_COLOURS.get(name, "#999"), lw=0)
        if name not in seen:
            seen.append(name)
    axs[1].set_yticks([])
    axs[1].set_ylabel("state", rotation=0, ha="right", va="center")
    axs[1].legend(handles=[Patch(color=_STATE_COLOURS[s], label=s) for s in seen], fontsize=7, ncol=len(seen),
                  loc="upper center", bbox_to_anchor=(0.5, -0.05), frameon=False)
    axs[2].plot(t, np.degrees(res["psi"]), lw=1.0, label="heading")
    axs[2].plot(t, np.degrees(res["heading_ref"]), "k--", lw=0.8, label="reference")
    axs[2].set_ylabel("heading [deg]")
    axs[2].set_xlabel("time [min]")
    axs[2].grid(True, alpha=0.3)
    axs[2].legend(fontsize=8, loc="best")
    return fig


def mission_controls(res: Any, title: str) -> Figure:
    """The six actuators (actual, solid) and their commands (thin), against time."""
    fig, axs = plt.subplots(3, 2, figsize=(11, 7.5), sharex=True, constrained_layout=True)
    t = res.t / 60.0
    for ax, name, unit in zip(axs.ravel(), CONTROL_NAMES, CONTROL_UNITS):
        deg = unit == "rad"
        k = np.degrees if deg else (lambda v: v)
        ax.plot(t, k(res[name]), lw=0.6, color="tab:orange", alpha=0.8, label="command")
        ax.plot(t, k(res[f"{name}_actual"]), lw=1.2, color="tab:blue", label="actual")
        ax.set_ylabel(f"{name} [{'deg' if deg else unit}]")
        ax.grid(True, alpha=0.3)
    axs[0, 0].legend(fontsize=8)
    for ax in axs[-1]:
        ax.set_xlabel("time [min]")
    fig.suptitle(title, fontsize=10)
    return fig


def mission_energy(metrics: dict[str, Any], title: str) -> Figure:
    """Electrical energy by leg, stacked by subsystem [kJ], with each leg's energy per km."""
    legs = metrics["legs"]
    subsystems = [k for k in legs[0]["energy_J"] if k != "total"] if legs else []
    fig, ax = plt.subplots(figsize=(10, 5), constrained_layout=True)
    x = np.arange(len(legs))
    bottom = np.zeros(len(legs))
    for s in subsystems:
        v = np.array([lg["energy_J"][s] for lg in legs]) / 1000.0
        ax.bar(x, v, bottom=bottom, label=s)
        bottom += v
    for i, lg in enumerate(legs):
        e = lg["energy_per_km_J"]
        if np.isfinite(e):
            ax.annotate(f"{e / 1000:.1f} kJ/km", (i, bottom[i]), ha="center", va="bottom", fontsize=8)
    ax.set_xticks(x, [lg["label"] for lg in legs], rotation=20, ha="right", fontsize=8)
    ax.set_ylabel("energy [kJ]")
    ax.legend(fontsize=8)
    ax.grid(True, axis="y", alpha=0.3)
    ax.set_title(title, fontsize=10)
    return fig


def energy_per_km_map(curves: dict[str, dict[str, tuple[np.ndarray, np.ndarray]]], title: str) -> Figure:
    """Energy per km over ground [kJ/km] against cruise speed and glide angle, one curve per
    current (``curves[mode][label] = (x, e_J_per_km)``; inf: no way made, not drawn)."""
    fig, axs = plt.subplots(1, 2, figsize=(11, 4.5), sharey=True, constrained_layout=True)
    for ax, (mode, xlabel) in zip(axs, (("cruise", "cruise speed [m/s]"), ("glide", "glide path angle [deg]"))):
        for label, (x, e) in curves.get(mode, {}).items():
            e = np.where(np.isfinite(e), e / 1000.0, np.nan)
            ax.plot(x, e, marker="o", ms=3, label=label)
        ax.set_xlabel(xlabel)
        ax.set_yscale("log")
        ax.grid(True, which="both", alpha=0.3)
        ax.set_title(mode, fontsize=9)
        ax.legend(fontsize=8)
    axs[0].set_ylabel("energy per km over ground [kJ/km]")
    fig.suptitle(title, fontsize=10)
    return fig
