"""The stability report: trim PETREL across its envelope, linearise, analyse, write.

:func:`build` runs the sections below, each guarded so that a failure is recorded (and
shown in the report) while the others go on, and writes into ``out_dir``:

* ``summary.json``: every number in the report (the HTML is rendered from it alone);
* ``index.html``: the report, with relative links to its figures;
* ``fig_*.png``: eigenvalue maps, Bode plots, linear-vs-nonlinear steps, trim maps.

Sections: trim families and the trim table; modes at every trim point and the stability
verdict; eigenvalue maps; design channels (transfer functions, Bode); controllability
and observability; validity of the linearisation; the tuned PID autopilots (margins and
closed-loop poles); the MPC (unconstrained closed-loop eigenvalues, PID against MPC on
the cruise scenarios); the paper validation table.
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
import sys
import time
import traceback
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import jinja2
import numpy as np
from tqdm import tqdm

from . import analysis, autopilots, closed_loop, envelope, paper, plotting, report, trim
from .control import autopilot, mpc
from .linearization import linearize
from .params import Vehicle
from .scenario import load_scenario
from .signals import CONTROL_NAMES, CONTROL_UNITS, STATE_NAMES, STATE_UNITS

__all__ = ["ReportResult", "build", "verdict", "SENSORS", "SECTIONS", "format_number"]

#: Outputs assumed measured for the observability section: depth and the attitude (AHRS).
SENSORS = ("z", "phi", "theta", "psi")
_MODE_INPUTS = {"cruise": ("n", "delta_h", "delta_v"), "glide": ("m0", "lp", "gamma_r")}
_FAMILY_MODE = {spec.name: spec.mode for spec in envelope.ENVELOPE}
_SWEEP_LABEL = {"speed": "speed [m/s]", "path_angle": "glide path angle [deg]",
                "radius": "turning radius [m]"}
_EIG_GROUPS = {
    "thrust": ("Straight cruise (colour: speed)", ["cruise", "cruise heavy"]),
    "turn": ("Level turns at n = 13.3 rev/s (colour: radius)", ["turn"]),
    "glide": ("Straight glides, |m0| = 0.5 kg (colour: path angle)", ["glide down", "glide up"]),
    "spiral": ("Glide spirals, m0 = 0.5 kg, lp = 0.01 m (colour: radius)", ["spiral"]),
}
_VALIDITY_FAMILIES = ("cruise", "glide down")
_VALIDITY_OUTPUTS = {"n": ("u", "theta"), "delta_h": ("theta", "z"), "delta_v": ("r", "psi"),
                     "m0": ("path_angle", "u"), "lp": ("theta", "path_angle"), "gamma_r": ("phi", "r")}
_DEG = 180.0 / math.pi
#: units of the signals of the design channels (SI, radians; n in rev/s)
_SIGNAL_UNITS = {**dict(zip(STATE_NAMES, STATE_UNITS)), **dict(zip(CONTROL_NAMES, CONTROL_UNITS)),
                 "path_angle": "rad", "depth_rate": "m/s", "speed": "m/s"}
#: Relative error of the linear prediction that bounds the linearisation's validity.
VALIDITY_THRESHOLD = 0.10


def format_number(x: Any) -> str:
    """How the report prints a number (4 significant digits; None as a dash)."""
    if x is None:
        return "—"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int):
        return str(x)
    if isinstance(x, float):
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
        if math.isnan(x):
            return "n/a"
        return f"{x:.4g}" if x != 0 else "0"  # no "-0" for a negated zero
    return str(x)


@dataclass
class ReportResult:
    """What :func:`build` produced: the summary, the files and any failed sections."""

    out_dir: Path
    summary: dict[str, Any]
    written: list[Path] = field(default_factory=list)
    failures: list[dict[str, str]] = field(default_factory=list)


def _short_reason(reason: str | None) -> str:
    """First clause of a family's stop reason, with the active limits (the rest is in details)."""
    if not reason:
        return "complete"
    head = reason.split(": no equilibrium found")[0].split(": control limit")[0]
    lim = _best_point_limits(reason)
    if lim is not None:
        return f"{head}: no equilibrium (at the best point: {lim})" if lim != "none" else \
            f"{head}: no equilibrium (no limit active: the motion does not exist)"
    if "control limit reached" in reason:
        return f"{head}: control limit reached ({reason.split('(')[-1]}"
    return head


def _best_point_limits(reason: str) -> str | None:
    """The limits a TrimError reports active at the solver's best point, or None."""
    key = "limits active at the best point:"
    return reason.split(key)[1].split(";")[0].strip() if key in reason else None


def _no_trim_words(reason: str) -> str:
    """Why a family has no trim point, in short words (the solver's report is kept apart)."""
    lim = _best_point_limits(reason)
    return "no trim point for any value of its sweep" + (f" (at the solver's best point: {lim})" if lim else "")


def _sweep_display(sweep: str, value: float) -> float:
    return value * _DEG if sweep == "path_angle" else value


def _representative(points: tuple, k: int = 3) -> list[int]:
    n = len(points)
    return sorted({0, n // 2, n - 1})[:k] if n else []


def _trim_row(tp: trim.TrimPoint) -> dict[str, Any]:
    o = tp.outputs
    row = {
        "speed_mps": o["speed"], "path_angle_deg": o["path_angle"] * _DEG,
        "theta_deg": tp.x_named["theta"] * _DEG, "alpha_deg": o["alpha"] * _DEG, "phi_deg": tp.x_named["phi"] * _DEG,
        "beta_deg": o["beta"] * _DEG, "radius_m": None if math.isinf(o["radius"]) else o["radius"],
    }
    for name, unit, val in zip(CONTROL_NAMES, CONTROL_UNITS, tp.u):
        row[f"{name}_deg" if unit == "rad" else f"{name}_{unit.replace('/', 'p')}"] = (
            val * _DEG if unit == "rad" else float(val))
    row["residual"] = tp.residual
    return row


def _mode_row(m: analysis.Mode) -> dict[str, Any]:
    return {"re": m.eigenvalue.real, "im": m.eigenvalue.imag, "wn_radps": m.wn, "zeta": m.zeta,
            "time_constant_s": None if math.isinf(m.time_constant) else m.time_constant,
            "period_s": m.period, "label": m.label, "stable": m.stable}


def _spec_text(fam_name: str, tp: trim.TrimPoint) -> str:
    o = tp.outputs
    if fam_name.startswith("cruise"):
        return f"{fam_name}, V = {o['speed']:.4g} m/s"
    if fam_name.startswith("glide"):
        return f"{fam_name}, path {o['path_angle'] * _DEG:.4g} deg"
    return f"{fam_name}, R = {o['radius']:.4g} m"


def _raised_at(exc: BaseException) -> str:
    """Where an exception was raised: 'module.py:line in function'."""
    tb = traceback.extract_tb(exc.__traceback__)
    if not tb:
        return "?"
    f = tb[-1]
    return f"{Path(f.filename).name}:{f.lineno} in {f.name}"


class _Run:
    """Bookkeeping of one build: guarded sections, progress, written files."""

    def __init__(self, out_dir: Path, progress: bool, total: int) -> None:
        self.out_dir = out_dir
        self.failures: list[dict[str, str]] = []
        self.written: list[Path] = []
        self.bar = tqdm(total=total, desc="stability report", unit="step", file=sys.stderr,
                        disable=not progress, leave=False)

    @contextlib.contextmanager
    def section(self, name: str) -> Iterator[None]:
        self.bar.set_postfix_str(name)
        try:
            yield
        except Exception as exc:  # noqa: BLE001  a failed section is reported, the rest go on
            self.failures.append({"section": name, "error": f"{type(exc).__name__}: {exc}",
                                  "where": _raised_at(exc)})
        finally:
            self.bar.update(1)

    def save(self, fig: Any, name: str) -> str:
        path = self.out_dir / name
        fig.savefig(path, dpi=100)
        plotting.close(fig)
        self.written.append(path)
        return name


@dataclass
class _Context:
    """What the sections of one build share: the inputs, the summary being written, the
    run's bookkeeping and the analysis results later sections use."""

    vehicle: Vehicle
    quick: bool
    out_dir: Path
    run: _Run
    S: dict[str, Any]
    families: dict[str, trim.Family] = field(default_factory=dict)
    points_modes: dict[str, list[list[analysis.Mode]]] = field(default_factory=dict)
    unanalysed: dict[str, str] = field(default_factory=dict)  # family -> why it has no modes


def _trim_families(c: _Context) -> None:
    """Trim every family of the envelope; the trim table and maps."""
    S, vehicle, quick = c.S, c.vehicle, c.quick
    out_dir, run, families, unanalysed = c.out_dir, c.run, c.families, c.unanalysed
    env = envelope.trim_envelope(vehicle, quick=quick)
    families.update(env.families)
    S["families"] = {
        name: {
            "sweep": fam.sweep, "sweep_label": _SWEEP_LABEL[fam.sweep],
            "values": [_sweep_display(fam.sweep, v) for v in fam.values],
            "stop_reason": fam.stop_reason,
            "stop_short": _short_reason(fam.stop_reason)
            + (f"; the last point trimmed has {envelope.limits_text(fam.points[-1])}"
               if fam.stop_reason and fam.points else ""),
            "skipped": [{"value": _sweep_display(fam.sweep, v), "reason": r} for v, r in fam.skipped],
            "rows": [_trim_row(p) for p in fam.points],
        }
        for name, fam in families.items()
    }
    unanalysed.update({name: _no_trim_words(f.reason) for name, f in env.failed.items()})
    S["families_failed"] = [{"family": name, "description": f.spec.description,
                             "reason": _short_reason(f.reason), "details": f.reason}
                            for name, f in env.failed.items()]
    for path in report.write_trim_report(vehicle, families, out_dir):
        run.written.append(path)
        if path.suffix == ".png":
            S["figures"][path.stem] = path.name


def _modes(c: _Context) -> None:
    """The modes of every trim point (a family whose analysis fails is unanalysed)."""
    S, families, points_modes, unanalysed = c.S, c.families, c.points_modes, c.unanalysed
    for name, fam in families.items():
        try:
            points_modes[name] = [analysis.modes(p) for p in fam.points]
        except Exception as exc:  # noqa: BLE001  the family is reported unanalysed, the rest go on
            unanalysed[name] = f"analysis failed: {type(exc).__name__}: {exc}"
            continue
        S["families"][name]["modes"] = [[_mode_row(m) for m in mm] for mm in points_modes[name]]


def _eigenvalue_maps(c: _Context) -> None:
    """Eigenvalue maps across each group of families."""
    S, run, families, points_modes = c.S, c.run, c.families, c.points_modes
    for key, (title, names) in _EIG_GROUPS.items():
        sweeps = {}
        for n in names:
            if n in families and n in points_modes and families[n].points:
                fam = families[n]
                vals = np.array([_sweep_display(fam.sweep, v) for v in fam.values])
                eigs = [[(m.eigenvalue, m.label) for m in mm] for mm in points_modes[n]]
                sweeps[n] = (_SWEEP_LABEL[fam.sweep], vals, eigs)
        if sweeps:
            fig = plotting.eigen_map(f"Open-loop eigenvalues — {title}", sweeps)
            S["figures"][f"eig_{key}"] = run.save(fig, f"fig_eig_{key}.png")


def _design_channels(c: _Context) -> None:
    """Transfer functions and Bode plots of the design channels at representative trims."""
    S, run, families = c.S, c.run, c.families
    channels_out: dict[str, Any] = {}
    w = np.geomspace(1e-3, 1e1, 300)
    for name in ("cruise", "glide down", "glide up"):
        fam = families.get(name)
        if not fam or not fam.points:
            continue
        mode = _FAMILY_MODE[name]
        entries, curves = [], {}
        for i in _representative(fam.points):
            tp = fam.points[i]
            label = _spec_text(name, tp)
            chans = analysis.channels(tp, mode)
            entries.append({"point": label, "channels": [_channel_row(c) for c in chans]})
            for c in chans:
                curves.setdefault(c.name, []).append((label, w, analysis.frequency_response(c.tf, w)))
        channels_out[name] = entries
        fig = plotting.bode_channels(f"Design channels — {name}", curves, _SIGNAL_UNITS)
        S["figures"][f"bode_{name.replace(' ', '_')}"] = run.save(fig, f"fig_bode_{name.replace(' ', '_')}.png")
    S["channels"] = channels_out


def _reachability(c: _Context) -> None:
    """Controllability from each mode's inputs and observability from the sensors."""
    S, families = c.S, c.families
    reach_rows = []
    for name, fam in families.items():
        mode = _FAMILY_MODE[name]
        for i in _representative(fam.points):
            tp = fam.points[i]
            sys_ = linearize(tp, drop=("x", "y"), inputs=_MODE_INPUTS[mode])
            c = analysis.controllability(sys_, tp)
            o = analysis.observability(sys_, tp, SENSORS)
            weakest = max(c.weakest, key=lambda k: abs(c.weakest[k]))
            reach_rows.append({"point": _spec_text(name, tp), "inputs": ", ".join(_MODE_INPUTS[mode]),
                         "states": c.n, "ctrb_rank": c.rank, "ctrb_weakness": c.weakness,
                         "ctrb_weakest_state": weakest, "obsv_rank": o.rank,
                         "obsv_weakness": o.weakness, "tol": c.tol, "horizon_s": c.horizon})
    S["reachability"] = reach_rows


def _validity(c: _Context) -> None:
    """How far the linearisation predicts the nonlinear response to steps of each input."""
    S, vehicle, quick, run, families = c.S, c.vehicle, c.quick, c.run, c.families
    validity_out: dict[str, Any] = {}
    fracs = np.array([0.03, 0.3]) if quick else np.array([0.01, 0.03, 0.1, 0.2, 0.4, 0.7])
    for name in _VALIDITY_FAMILIES:
        fam = families.get(name)
        if not fam or not fam.points:
            continue
        tp = fam.points[len(fam.points) // 2]
        mode = _FAMILY_MODE[name]
        vals, units, rows = [], {}, []
        for inp in _MODE_INPUTS[mode]:
            lo, hi = vehicle.limits.bounds(inp)
            half = (hi - lo) / 2
            k = CONTROL_NAMES.index(inp)
            if inp == "n":
                lo = 0.0  # reverse thrust leaves the forward-flight model (docs/model.md sec. 8)
            # steps toward the larger room inside Table 3, up to 70 % of that room
            up, down = hi - tp.u[k], tp.u[k] - lo
            amps = fracs * up if up >= down else -fracs * down
            outs = _VALIDITY_OUTPUTS[inp]
            val = analysis.linear_validity(tp, inp, outs, amps, duration=60.0 if quick else 120.0,
                                           threshold=VALIDITY_THRESHOLD)
            unit = "deg" if CONTROL_UNITS[k] == "rad" else CONTROL_UNITS[k]
            scale = _DEG if CONTROL_UNITS[k] == "rad" else 1.0
            rows.append({"input": inp, "unit": unit, "outputs": ", ".join(outs),
                         "amplitudes": [abs(a) * scale for a in amps],
                         "errors": [float(e) if np.isfinite(e) else
                                    ("left model domain" if np.isinf(e) else None) for e in val.errors],
                         "limit_10pct": None if val.limit is None else val.limit * scale,
                         "limit_fraction_of_range": None if val.limit is None else val.limit / half})
            vals.append(val)
            units[inp] = (unit, scale)
        validity_out[name] = {"point": _spec_text(name, tp), "rows": rows}
        if all(r is None for v in vals for r in v.responses):
            continue  # every step left Table 3 or the model's domain: nothing to plot
        fig = plotting.validity_steps(f"Linear vs nonlinear steps at {_spec_text(name, tp)}", vals, units)
        S["figures"][f"validity_{name.replace(' ', '_')}"] = run.save(
            fig, f"fig_validity_{name.replace(' ', '_')}.png")
    S["validity"] = validity_out


def _pid(c: _Context) -> None:
    """The tuned PID autopilots' loops: gains, margins, damping, noise gain."""
    S, vehicle = c.S, c.vehicle
    pid = {}
    for label, design in (("cruise at 1.5 m/s", autopilot.design_cruise(vehicle, 1.5, 0.1)),
                          ("glide at 30 deg, |m0| = 0.5 kg", autopilot.design_glide(vehicle, 30.0, 0.5, 0.5))):
        rows = [loop.summary() for loop in design.loops.values()]
        pid[label] = {"h_s": design.h, "loops": rows}
    S["pid"] = pid


def _mpc(c: _Context) -> None:
    """The MPC's unconstrained closed-loop poles, and PID against MPC on the cruise scenarios."""
    S, vehicle, quick = c.S, c.vehicle, c.quick
    poles = []
    for V in (1.0, 1.5, 2.0):
        tp = trim.trim_cruise(vehicle, V)
        mm = mpc.mpc_model(tp, 0.1, ("delta_h", "delta_v", "n"), ("z", "psi", "u"),
                           {"theta": (-0.5, 0.5), "z": (0.5, 300.0)})
        lam = mpc.unconstrained_poles(mm, mpc.MPCWeights())
        lam = sorted((x for x in lam if x.imag >= -1e-12), key=lambda x: -x.real)
        osc = [x for x in lam if x.imag > 1e-9]
        poles.append({"point": f"cruise, V = {V:.4g} m/s", "slowest_re": float(lam[0].real),
                      "least_damping": min((-x.real / abs(x) for x in osc), default=None),
                      "stable": bool(all(x.real < 0 for x in lam)),
                      "poles": [{"re": float(x.real), "im": float(x.imag)} for x in lam]})
    comparison = []
    # the speed step with both scheduled by speed (its scenario schedules the MPC)
    # Like for like: the MPC's soft pitch bound is the PID's pitch-command limit.
    pitch_bound = autopilot.CruiseTargets().theta_max_deg
    for name in ("cruise_depth_step", "cruise_heading_step", "cruise_speed_step"):
        sc = load_scenario(name)
        sc = dataclasses.replace(sc, mpc=dataclasses.replace(sc.mpc, pitch_max_deg=pitch_bound))
        dur = 120.0 if quick else None
        pid = autopilots.pid_autopilot(vehicle, sc, schedule=sc.mpc.schedule)
        for label, ctrl in (("pid", pid), ("mpc", autopilots.mpc_autopilot(vehicle, sc))):
            res = closed_loop.run(vehicle, sc, ctrl, duration=dur)
            mt = res.metrics
            step = mt.get("depth_step") or mt.get("heading_step") or mt.get("speed_step") or {}
            comparison.append({
                "scenario": name, "controller": label, "rise_time_s": step.get("rise_time_s"),
                "overshoot_pct": step.get("overshoot_pct"),
                "settling_time_s": step.get("settling_time_s"), "depth_rmse_m": mt["depth_rmse_m"],
                "heading_rmse_deg": mt["heading_rmse_deg"],
                "max_pitch_deg": float(np.degrees(np.max(np.abs(res["theta"])))),
                "rudder_travel_rad": mt["actuator_travel"]["delta_h_rad"] + mt["actuator_travel"]["delta_v_rad"],
                "energy_propeller_J": mt["energy_propeller_J"], "wall_time_s": mt["wall_time_s"],
                "sim_time_s": mt["sim_time_s"],
                "not_solved": res.events.get("not_solved"), "median_solve_ms": res.events.get("median_solve_ms")})
    S["mpc"] = {"horizon": mpc.MPCWeights().horizon, "h_s": 0.1, "poles": poles, "comparison": comparison,
                "pitch_bound_deg": pitch_bound, "depth_leash_m": sc.mpc.depth_leash}


def _paper(c: _Context) -> None:
    """The validation table against the paper's section-4 results."""
    S, vehicle = c.S, c.vehicle
    rows = paper.validation_table(vehicle, paper.run_all(vehicle))
    S["paper_validation"] = [dict(r.to_dict(), rel_error_pct=100 * r.rel_error) for r in rows]


#: The report's sections, in order: (name, function of the build's context).  Each
#: computes, writes its entries into the summary (the HTML is rendered from it alone) and
#: saves its figures; a failing one is recorded and the rest go on.  A new section is one
#: function here and its block in templates/stability.html.
SECTIONS: tuple[tuple[str, Callable[[_Context], None]], ...] = (
    ("trim families", _trim_families),
    ("modes", _modes),
    ("eigenvalue maps", _eigenvalue_maps),
    ("design channels", _design_channels),
    ("controllability and observability", _reachability),
    ("validity of the linearisation", _validity),
    ("PID autopilots", _pid),
    ("MPC", _mpc),
    ("paper validation", _paper),
)


def build(vehicle: Vehicle, out_dir: Path, *, quick: bool = False, progress: bool = True,
          sections: tuple[tuple[str, Callable[[_Context], None]], ...] | None = None) -> ReportResult:
    """Build the stability report into ``out_dir`` (see the module docstring).

    ``quick`` uses short families and fewer validity steps (for tests and a first look).
    ``sections`` replaces :data:`SECTIONS` (e.g. a subset).  A failing section is recorded in
    ``failures`` (and in the report); the rest is kept.
    """
    t_start = time.perf_counter()
    out_dir.mkdir(parents=True, exist_ok=True)
    run = _Run(out_dir, progress, total=10)
    S: dict[str, Any] = {
        "title": f"Stability report: {vehicle.name}, reading {vehicle.reading}",
        "vehicle": {"name": vehicle.name, "reading": vehicle.reading,
                    "description": vehicle.description,
                    "source": "Wang et al. (2011), China Ocean Eng. 25(1) 97-112, as reconstructed in docs/model.md"},
        "quick": quick, "sensors": list(SENSORS), "figures": {}, "families_failed": [],
        "reachability_scales": ", ".join(f"{v:g} {u}" for u, v in analysis.STATE_SCALES.items()),
        "validity_threshold_pct": 100 * VALIDITY_THRESHOLD,
    }
    ctx = _Context(vehicle, quick, out_dir, run, S)
    for name, section in SECTIONS if sections is None else sections:
        with run.section(name):
            section(ctx)
    # The verdict is computed from what was analysed, whatever failed above.
    S["verdict"] = verdict(ctx.families, ctx.points_modes, ctx.unanalysed)
    S["failures"] = run.failures
    S["build_time_s"] = time.perf_counter() - t_start
    run.bar.close()
    run.written.append(report.write_json(out_dir / "summary.json", S))
    run.written.append(_write_html(S, out_dir / "index.html"))
    return ReportResult(out_dir, S, run.written, run.failures)


def _channel_row(c: analysis.Channel) -> dict[str, Any]:
    def cx(z: np.ndarray) -> list[dict[str, float]]:
        return [{"re": float(x.real), "im": float(x.imag)} for x in sorted(z, key=lambda v: (v.real, v.imag))
                if x.imag >= -1e-12]

    return {"name": c.name, "input": c.input, "output": c.output, "dc_gain": c.dc_gain,
            "integrating": c.dc_gain is None, "poles": cx(c.poles), "zeros": cx(c.zeros),
            "rhp_zeros": int(np.sum(c.zeros.real > 1e-9))}


def verdict(families: dict[str, trim.Family], modes: dict[str, list[list[analysis.Mode]]],
            unanalysed: dict[str, str] | None = None) -> dict[str, Any]:
    """The stability verdict over what was analysed.

    ``modes[name][i]`` are the modes of ``families[name].points[i]``; ``unanalysed`` maps a
    family of the envelope that has no modes (its trim or its analysis failed) to why.

    ``status`` is 'unstable' when any analysed point has an eigenvalue with re > 0 (an
    integrator, |lambda| < 1e-8, is neither), else 'incomplete' when a family of the
    envelope was not analysed or no point was, else 'stable'.  ``stable_everywhere`` is true
    only for 'stable': an empty or partial analysis never reads as stable.
    """
    unanalysed = dict(unanalysed or {})
    for name in families:
        if name not in modes and name not in unanalysed:
            unanalysed[name] = "not analysed"
    per_family, unstable = {}, []
    least: tuple[float, str, analysis.Mode] | None = None
    n_points = 0
    for name, fam in families.items():
        if name not in modes:
            continue
        fam_least = None
        n_unstable = 0
        for tp, mm in zip(fam.points, modes[name]):
            n_points += 1
            for m in mm:
                if m.integrator:
                    continue
                if not m.stable:
                    n_unstable += 1
                    unstable.append({"point": _spec_text(name, tp), "label": m.label,
                                     "re": m.eigenvalue.real, "im": m.eigenvalue.imag})
                osc = m.eigenvalue.imag > 1e-9
                if osc and (fam_least is None or m.zeta < fam_least[0]):
                    fam_least = (m.zeta, _spec_text(name, tp), m)
        per_family[name] = {"stable": n_unstable == 0, "points": len(fam.points),
                            "least_damped_zeta": fam_least[0] if fam_least else None,
                            "least_damped_label": fam_least[2].label if fam_least else None,
                            "least_damped_at": fam_least[1] if fam_least else None,
                            "least_damped_period_s": fam_least[2].period if fam_least else None}
        if fam_least and (least is None or fam_least[0] < least[0]):
            least = fam_least
    n_unstable_points = len({u["point"] for u in unstable})
    missing = ", ".join(f"{name} ({why.split(' (')[0].split(':')[0]})" for name, why in unanalysed.items())
    if unstable:
        status = "unstable"
        text = (f"UNSTABLE: open-loop unstable at {n_unstable_points} of the {n_points} analysed "
                "trim points (listed below).")
    elif unanalysed or n_points == 0:
        status = "incomplete"
        text = ("INCOMPLETE: no trim point could be analysed, so there is no stability verdict."
                if n_points == 0 else
                f"INCOMPLETE: open-loop stable at the {n_points} trim points analysed, but part of "
                "the envelope was not analysed, so there is no verdict for the envelope.")
    else:
        status = "stable"
        text = f"Open-loop stable at every one of the {n_points} trim points of the envelope."
    if unanalysed:
        text += f" Not analysed: {missing}."
    if least:
        text += (f" Least damped: the {least[2].label} mode, zeta = {least[0]:.3g} "
                 f"(period {least[2].period:.3g} s) at {least[1]}.")
    return {"status": status, "stable_everywhere": status == "stable", "points": n_points,
            "unstable_points": n_unstable_points, "unstable": unstable,
            "not_analysed": [{"family": k, "reason": v} for k, v in unanalysed.items()],
            "least_damped_zeta": least[0] if least else None,
            "least_damped_label": least[2].label if least else None,
            "least_damped_at": least[1] if least else None, "per_family": per_family, "text": text}


def _write_html(summary: dict[str, Any], path: Path) -> Path:
    env = jinja2.Environment(
        loader=jinja2.FunctionLoader(
            lambda name: resources.files("petrel_ctrl").joinpath("templates", name).read_text("utf-8")),
        autoescape=jinja2.select_autoescape(["html"]), undefined=jinja2.StrictUndefined,
        trim_blocks=True, lstrip_blocks=True,
    )
    env.filters["num"] = format_number
    path.write_text(env.get_template("stability.html").render(s=summary), encoding="utf-8")
    return path
