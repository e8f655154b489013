"""Figures from results (the only module that imports matplotlib).

Every function takes result objects and returns a :class:`matplotlib.figure.Figure`;
saving is the caller's business (:mod:`petrel_ctrl.report`).  Angles are shown in degrees,
depth positive down.
"""

from __future__ import annotations

import textwrap
from collections.abc import Mapping, Sequence

import matplotlib

matplotlib.use("Agg")  # files only; no display is assumed anywhere

import matplotlib.pyplot as plt  # noqa: E402
from matplotlib import colors  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.ticker import FixedLocator, NullFormatter, ScalarFormatter  # noqa: E402

from .params import Vehicle  # noqa: E402
from .signals import CONTROL_NAMES, CONTROL_UNITS  # noqa: E402
from .simulate import SimResult  # noqa: E402
from .analysis import Validity  # noqa: E402
from .trim import Family, TrimPoint  # noqa: E402

__all__ = ["TRIM_QUANTITIES", "close", "sim_time_histories", "trim_map", "eigen_map", "bode_channels",
           "validity_steps", "closed_loop_figure", "mpc_tradeoff"]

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
    nonlinear, dashed linear); right: the prediction error against the step amplitude.
    Inputs whose every step was skipped are left out.
    """
    rows = []
    for v in validities:
        shown = [k for k, r in enumerate(v.responses) if r is not None]
        if not shown:
            continue
        j = min(shown, key=lambda k: abs(v.errors[k] - v.threshold) if np.isfinite(v.errors[k]) else np.inf)
        unit, s = units[v.input]
        rows.append((v.input, list(v.outputs), v.t, v.responses[j][0], v.responses[j][1], v.amplitudes[j] * s,
                     np.abs(v.amplitudes) * s, v.errors, None if v.limit is None else v.limit * s, unit))
    n = max(len(rows), 1)
    fig, axes = plt.subplots(n, 3, figsize=(14, 2.6 * n + 0.8), layout="constrained", squeeze=False)
    for row, (inp, outs, t, y_nl, y_lin, amp, amps, errs, limit, unit) in enumerate(rows):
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
        ax.axhline(0.1, color="r", lw=0.8, ls="--")
        if limit is not None:
            ax.axvline(limit, color="r", lw=0.8)
            x0, x1 = np.log(np.abs(amps[ok]).min()), np.log(np.abs(amps[ok]).max())
            right = x1 > x0 and (np.log(limit) - x0) / (x1 - x0) > 0.6
            ax.text(limit, 0.14, f" {limit:.3g} {unit} ", color="r", fontsize=8,
                    ha="right" if right else "left", va="bottom",
                    bbox={"facecolor": "white", "edgecolor": "none", "pad": 1})
        ax.set_xlabel(f"|step of {inp}| [{unit}]")
        ax.set_ylabel("linear prediction error [-]")
        ax.grid(True, which="both", alpha=0.3)
    fig.suptitle(title, fontsize=10)
    return fig


def _min_span(ax, span: float) -> None:
    """Widen a y-axis to at least ``span`` about its centre, so a held signal reads as flat
    rather than as round-off magnified to fill the panel."""
    lo, hi = ax.get_ylim()
    if abs(hi - lo) < span:
        c, inverted = 0.5 * (lo + hi), hi < lo
        lo, hi = c - span / 2, c + span / 2
        ax.set_ylim((hi, lo) if inverted else (lo, hi))
    ax.ticklabel_format(axis="y", useOffset=False)


def closed_loop_figure(vehicle: Vehicle, res, title: str,
                       band: tuple[float, float] | None = None) -> Figure:
    """Closed-loop run: depth and heading against their references (``band``: a glide's
    yo band [m]), speed and attitude, actuator commands against the actual actuators, and
    the horizontal track."""
    from .signals import CONTROL_UNITS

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
    fig.suptitle(title, fontsize=11)
    return fig


def mpc_tradeoff(rows: list[dict], title: str, best: dict | None = None) -> Figure:
    """Tracking against effort for each horizon (left) and solve time against horizon
    (right); ``best`` (:func:`petrel_ctrl.mpc_sweep.recommend`) ringed and named."""
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 4.6), layout="constrained")
    horizons = sorted({r["horizon"] for r in rows})
    for i, N in enumerate(horizons):
        rr = sorted((r for r in rows if r["horizon"] == N), key=lambda r: r["effort_scale"])
        x = [r["rudder_travel_rad"] for r in rr]
        y = [r["depth_settling_s"] if r["depth_settling_s"] is not None else np.nan for r in rr]
        a1.plot(x, y, "o-", color=f"C{i}", label=f"horizon {N}")
        for r, xi, yi in zip(rr, x, y):
            a1.annotate(f"x{r['effort_scale']:g}", (xi, yi), textcoords="offset points", xytext=(4, 4), fontsize=7)
    a1.set_xlabel("rudder travel [rad] (effort)")
    a1.set_ylabel("depth-step settling time [s] (tracking)")
    # from zero, so that differences read in proportion (a bound-limited step barely moves)
    settled = [r["depth_settling_s"] for r in rows if r["depth_settling_s"] is not None
               and np.isfinite(r["depth_settling_s"])]
    a1.set_ylim(0.0, 1.15 * max(settled) if settled and max(settled) > 0 else 1.0)
    if best is not None:
        a1.plot(best["rudder_travel_rad"], best["depth_settling_s"], "o", ms=14, mfc="none", mec="k",
                label=f"recommended: N {best['horizon']}, x{best['effort_scale']:g}")
    a1.set_title("effort weight scale (labels) against tracking", fontsize=9)
    a1.legend(fontsize=8, loc="lower left")
    med = [np.median([r["median_solve_ms"] for r in rows if r["horizon"] == N]) for N in horizons]
    p95 = [np.median([r["p95_solve_ms"] for r in rows if r["horizon"] == N]) for N in horizons]
    a2.plot(horizons, med, "o-", label="median (most steps: the unconstrained optimum, no OSQP)")
    a2.plot(horizons, p95, "s--", label="95th percentile (OSQP, bounds active)")
    a2.set_xlabel("horizon [samples]")
    a2.set_ylabel("QP solve time per step [ms]")
    a2.set_yscale("log")  # the median step skips OSQP (unconstrained optimum); p95 is OSQP's
    a2.set_title("solver cost of the horizon", fontsize=9)
    a2.legend(fontsize=8)
    for a in (a1, a2):
        a.grid(True, alpha=0.3)
    fig.suptitle(title, fontsize=10)
    return fig
