"""The report's sections, in order: each computes, writes its part of the summary and its
figures, and may leave results in the context for later sections.  A new section is one
function here, added to :data:`SECTIONS` (and a block in the HTML template)."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import numpy as np

from .. import analysis, autopilots, closed_loop, envelope, kinds, loops, paper, plotting, report, trim
from ..control import autopilot, mpc
from ..linearization import linearize
from ..scenario import load_scenario
from ..signals import CONTROL_NAMES, CONTROL_UNITS
from .context import (
    _DEG,
    _EIG_GROUPS,
    _FAMILY_MODE,
    _MODE_INPUTS,
    _SIGNAL_UNITS,
    _SWEEP_LABEL,
    _VALIDITY_FAMILIES,
    _VALIDITY_OUTPUTS,
    SENSORS,
    VALIDITY_THRESHOLD,
    _channel_row,
    _Context,
    _mode_row,
    _no_trim_words,
    _representative,
    _short_reason,
    _spec_text,
    _sweep_display,
    _trim_row,
)

__all__ = ["SECTIONS"]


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
    # a gains file's design beside the nominal tuning: its gains (its loops are in the closed loops)
    S["pid_gains"] = {label: {"mode": g.mode, "h_s": g.h, "trims": g.trims,
                              "loops": [{"loop": k, **dataclasses.asdict(v)} for k, v in g.gains.items()]}
                      for label, g in c.gains.items()}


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
    # Like for like: both fly the scenario's one pitch bound (the MPC's soft bound is the
    # PID's pitch-command limit)
    for name in ("cruise_depth_step", "cruise_heading_step", "cruise_speed_step"):
        sc = load_scenario(name)
        pitch_bound = sc.pitch_bound_deg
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


def _loop_row(mode: str, controller: str, phase: str, a: loops.LoopAnalysis) -> dict[str, Any]:
    return {"mode": mode, "controller": controller, "phase": phase, "verdict": a.verdict,
            "spectral_radius": a.spectral_radius, "least_damping": a.least_damping,
            "input_disk_margin": min(ch.disk.alpha for ch in a.inputs),
            "input_channel": min(a.inputs, key=lambda ch: ch.disk.alpha).channel,
            "output_disk_margin": min(ch.disk.alpha for ch in a.outputs),
            "output_channel": min(a.outputs, key=lambda ch: ch.disk.alpha).channel,
            "multiloop_input": a.multiloop_input.alpha, "multiloop_input_phase_deg": a.multiloop_input.phase_deg,
            "multiloop_output": a.multiloop_output.alpha,
            "S_input_peak_db": 20 * np.log10(a.peaks["S_input"]), "S_output_peak_db": 20 * np.log10(a.peaks["S_output"]),
            "T_output_peak_db": 20 * np.log10(a.peaks["T_output"]),
            "S_output_peak_radps": a.output_peak_direction[0], "S_output_peak_from": a.output_peak_direction[1],
            "S_output_peak_to": a.output_peak_direction[2]}


def _closed_loops(c: _Context) -> None:
    """The bundled PID and MPC designs as linear closed loops: margins at every plant input
    and output, across the trim family (fixed and rescheduled), the design review, and the
    cruise pitch channel's measured response on the nonlinear model."""
    S, vehicle, quick, run = c.S, c.vehicle, c.quick, c.run
    floor = loops.DiskMargin.of(loops.DISK_FLOOR[0], float("nan"))
    out: dict[str, Any] = {"loops": [], "reviews": [], "envelope": {}, "measured": {},
                           "floor": {"alpha": floor.alpha, "gain_lo": floor.gain_range[0],
                                     "gain_hi": floor.gain_range[1], "phase_deg": floor.phase_deg}}
    family = {"cruise": ((1.0, 1.5, 2.0) if quick else loops.ENVELOPE["cruise"], "cruise speed [m/s]"),
              "glide": ((25.0, 35.0) if quick else loops.ENVELOPE["glide"], "glide path angle [deg]")}
    first: dict[str, loops.LoopAnalysis] = {}
    for mode, name in (("cruise", "cruise_depth_heading"), ("glide", "glide_sawtooth")):
        sc = load_scenario(name)
        shown = {}
        for ctrl in kinds.NAMES:
            for d in loops.design_loops(vehicle, sc, ctrl):
                a = d.analyse()
                out["loops"].append(_loop_row(mode, ctrl, d.phase, a))
                if d.phase in ("cruise", "dive"):
                    shown[f"{ctrl.upper()} {d.phase}"] = a
                    first.setdefault(f"{ctrl} {mode}", a)
            if ctrl == "pid":
                for label, g in c.gains.items():
                    if g.mode != mode:
                        continue
                    for d in kinds.get("pid").design_loops(vehicle, sc, vehicle, gains=g):
                        out["loops"].append(_loop_row(mode, f"pid ({label})", d.phase, d.analyse()))
            rev = loops.review(vehicle, sc, ctrl)
            counts = {st: sum(ch.status == st for ch in rev.checks) for st in loops.STATUSES}
            out["reviews"].append({"mode": mode, "controller": ctrl, "status": rev.status, **counts,
                                   "issues": [ch.summary() for ch in rev.checks if ch.status != "pass"]})
        S["figures"][f"loops_sigma_{mode}"] = run.save(
            plotting.sensitivity_sigma(f"{mode}: S and T of the bundled designs ({name})", shown),
            f"fig_loops_sigma_{mode}.png")
        values, label = family[mode]
        env = {}
        for ctrl in kinds.NAMES:
            env[f"{ctrl.upper()} fixed"] = loops.envelope_margins(vehicle, sc, ctrl, values)
            env[f"{ctrl.upper()} rescheduled"] = loops.envelope_margins(vehicle, sc, ctrl, values, scheduled=True)
        out["envelope"][mode] = {"label": label, "rows": [{"design": k, **r} for k, rows in env.items() for r in rows]}
        S["figures"][f"loops_envelope_{mode}"] = run.save(
            plotting.margin_envelope(f"{mode}: disk margins of the designs across the family", label, env),
            f"fig_loops_envelope_{mode}.png")
    sc = load_scenario("cruise_depth_heading")
    meas = loops.measure_design_channels(vehicle, sc, "pid", first["pid cruise"], channels=["delta_h"])
    for inp, r in meas.items():
        out["measured"][inp] = {"controller": "pid", "mode": "cruise", "omega": r.omega.tolist(),
                                "amplitudes": r.amplitudes.tolist(),
                                "departure": {o: r.departure()[:, j].tolist() for j, o in enumerate(r.outputs)},
                                "amplitude_at_10pct": r.amplitude_limit(0.10)}
        S["figures"][f"loops_frequency_{inp}"] = run.save(
            plotting.measured_bode(f"cruise PID: closed-loop response to a sinusoidal disturbance on {inp}", r,
                                   {"delta_h": "rad", "theta": "rad", "q": "rad/s"}),
            f"fig_loops_frequency_{inp}.png")
    S["loops"] = out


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
    ("closed loops", _closed_loops),
    ("paper validation", _paper),
)
