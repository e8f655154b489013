"""Figures from results (the only module that imports matplotlib).

Every function takes result objects and returns a :class:`matplotlib.figure.Figure`;
saving is the caller's business (:mod:`petrel_ctrl.report`).  Angles are shown in degrees,
depth positive down.
"""

from __future__ import annotations

import textwrap

import matplotlib

matplotlib.use("Agg")  # files only; no display is assumed anywhere

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.ticker import FixedLocator, NullFormatter, ScalarFormatter  # noqa: E402

from .params import Vehicle  # noqa: E402
from .signals import CONTROL_NAMES, CONTROL_UNITS  # noqa: E402
from .simulate import SimResult  # noqa: E402
from .trim import Family, TrimPoint  # noqa: E402

__all__ = ["sim_time_histories", "trim_map", "TRIM_QUANTITIES", "close"]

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

    ax = axes[7]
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
    fig.suptitle(f"{title} — {vehicle.name}, reading {vehicle.reading}", fontsize=12)
    return fig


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
