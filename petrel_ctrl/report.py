"""Report writers: results in, files out (JSON metrics, Markdown/HTML, PNG figures).

Each writer takes a destination folder and returns the paths it wrote.  Nothing here
reads argv or the working directory (that is :mod:`petrel_ctrl.cli`'s business).
"""

from __future__ import annotations

import json
import math
from importlib import resources
from pathlib import Path
from typing import Any

import jinja2
import numpy as np

from . import plotting
from .paper import CASES, CaseResult, ValidationRow, validation_markdown
from .params import Vehicle
from .trim import Family, TrimPoint

__all__ = ["jsonable", "write_json", "write_paper_report", "write_trim_report", "trim_point_dict",
           "write_closed_loop_report", "closed_loop_summary", "write_review_report", "render_html", "write_identify_report",
           "mission_summary", "write_mission_report", "write_plan_report", "write_robust_report"]


def render_html(template: str, summary: dict[str, Any], path: Path, filters: dict[str, Any],
                **options: Any) -> Path:
    """Render ``templates/<template>`` with ``s = summary`` (strict: a missing key is an
    error, not an empty cell) into ``path``; ``filters`` by name (e.g. ``num``)."""
    env = jinja2.Environment(
        loader=jinja2.FunctionLoader(
            lambda name: resources.files("petrel_ctrl").joinpath("templates", name).read_text("utf-8")),
        autoescape=jinja2.select_autoescape(["html"]), undefined=jinja2.StrictUndefined, **options)
    env.filters.update(filters)
    path.write_text(env.get_template(template).render(s=summary), encoding="utf-8")
    return path


def jsonable(obj: Any) -> Any:
    """Plain JSON data from results (numpy converted; inf and NaN as null)."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        # JSON has no inf/NaN: an infinite margin, a straight radius or a metric that was
        # not reached (a rise time never reached) is written as null
        if not np.isfinite(v):
            return None
        # 12 significant digits, far below any tolerance of the model: 0.85, not
        # 0.8500000000000001; and no negated zero
        return float(f"{v:.12g}") + 0.0
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def write_json(path: Path, data: Any) -> Path:
    """Write ``data`` as indented JSON (numpy scalars and arrays converted; inf/NaN as null)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(jsonable(data), indent=2) + "\n", encoding="utf-8")
    return path


def write_paper_report(
    vehicle: Vehicle, results: dict[str, CaseResult], rows: list[ValidationRow], out_dir: Path
) -> list[Path]:
    """Write the paper-reproduction report into ``out_dir``.

    Files: ``fig_<case>.png`` (time histories and 3-D track of each case as published),
    ``validation.json`` (a list of ``{case, quantity, unit, paper, model, rel_error, kind,
    reason}``) and ``validation.md`` (the same as a table).
    """
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for case, res in results.items():
        fig = plotting.sim_time_histories(vehicle, res.sim, f"Paper sec. {case}: {CASES[case].title}")
        path = out_dir / f"fig_{case.replace('.', '_')}.png"
        fig.savefig(path, dpi=110)
        plotting.close(fig)
        written.append(path)
    written.append(write_json(out_dir / "validation.json", [r.to_dict() for r in rows]))
    md = out_dir / "validation.md"
    md.write_text(validation_markdown(vehicle, rows), encoding="utf-8")
    written.append(md)
    return written


def trim_point_dict(tp: TrimPoint) -> dict[str, Any]:
    """A trim point as plain data (SI units, radians; radius None when straight).

    States, controls and outputs below 1e-12 of their unit are written as 0: the round-off
    of a symmetric trim (v = -3.6e-28 m/s), far below the trim's 1e-9 residual.
    """
    out = tp.outputs

    def clean(d: dict[str, float]) -> dict[str, float]:
        return {k: 0.0 if abs(v) < 1e-12 else v for k, v in d.items()}

    return {
        "kind": tp.kind, "spec": tp.spec, "x": clean(tp.x_named), "u": clean(tp.u_named),
        "psi_dot": 0.0 if abs(tp.psi_dot) < 1e-12 else tp.psi_dot, "residual": tp.residual,
        "active_limits": list(tp.active_limits),
        "outputs": {k: (None if np.isinf(v) else v) for k, v in clean(out).items()},
    }


# Which quantities each default family's trim map shows (keys of plotting.TRIM_QUANTITIES).
_TRIM_MAPS = {
    "cruise": ("Level cruise, neutral and 0.3 kg heavy", ["cruise", "cruise heavy"], "speed",
               ["n", "delta_h", "theta", "alpha", "phi", "delta_v"], False),
    "glide": ("Straight glides at |m0| = 0.5 kg", ["glide down", "glide up"], "path_angle",
              ["lp", "speed", "theta", "alpha", "sink_rate"], False),
    "turn": ("Level turns at n = 13.3 rev/s", ["turn"], "radius",
             ["delta_v", "delta_h", "phi", "beta", "speed", "turn_rate"], True),
    "spiral": ("Glide spirals at m0 = 0.5 kg, lp = 0.01 m", ["spiral"], "radius",
               ["gamma_r", "phi", "speed", "sink_rate", "theta", "alpha"], True),
}


def write_trim_report(vehicle: Vehicle, families: dict[str, Family], out_dir: Path) -> list[Path]:
    """Trim maps of the families (``trim_<map>.png``) and ``trim_families.json``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for key, (title, names, x, panels, log_x) in _TRIM_MAPS.items():
        fams = {n: families[n] for n in names if n in families and families[n].points}
        if not fams:
            continue
        fig = plotting.trim_map(f"{title} — {vehicle.name}, reading {vehicle.reading}", fams, x,
                                panels, log_x)
        path = out_dir / f"trim_{key}.png"
        fig.savefig(path, dpi=110)
        plotting.close(fig)
        written.append(path)
    data = {
        name: {
            "sweep": fam.sweep, "values": fam.values, "stop_reason": fam.stop_reason,
            "skipped": [{"value": v, "reason": r} for v, r in fam.skipped],
            "points": [trim_point_dict(p) for p in fam.points],
        }
        for name, fam in families.items()
    }
    written.append(write_json(out_dir / "trim_families.json", data))
    return written


def closed_loop_summary(res: Any) -> dict[str, Any]:
    """``{"scenario", "controller", "metrics", "events"}`` of a closed-loop run (JSON-ready)."""
    return jsonable({"scenario": res.scenario, "controller": res.controller,
                      "metrics": res.metrics, "events": res.events})


def write_closed_loop_report(vehicle: Vehicle, res: Any, description: str, out_dir: Path,
                             band: tuple[float, float] | None = None,
                             provenance: dict[str, Any] | None = None) -> list[Path]:
    """``closed_loop.png`` and ``metrics.json`` of a closed-loop run into ``out_dir``
    (``provenance``, what produced the run, in metrics.json when given)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    fig = plotting.closed_loop_figure(vehicle, res, f"{res.scenario} — {res.controller} — {description}",
                                      band)
    png = out_dir / "closed_loop.png"
    fig.savefig(png, dpi=100)
    plotting.close(fig)
    summary = closed_loop_summary(res)
    if provenance is not None:
        summary = {**summary, "provenance": provenance}
    return [png, write_json(out_dir / "metrics.json", summary)]


def _save(fig: Any, path: Path) -> Path:
    fig.savefig(path, dpi=100)
    plotting.close(fig)
    return path


def write_review_report(review: Any, analyses: dict[str, Any], out_dir: Path, *,
                        envelope: dict[str, list[dict[str, Any]]] | None = None, envelope_label: str = "",
                        measured: dict[str, Any] | None = None,
                        provenance: dict[str, Any] | None = None) -> list[Path]:
    """A design review into ``out_dir``: ``review.json`` (the checks, every loop's
    analysis summary, the envelope rows, the measured responses' summaries and, when
    given, ``provenance``: what produced the review),
    ``fig_sensitivity.png``, and with them ``fig_margins_envelope.png`` and
    ``fig_frequency_<input>.png``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    title = f"{review.controller.upper()} {review.mode} ({review.scenario})"
    written = [_save(plotting.sensitivity_sigma(f"{title}: sensitivity and complementary sensitivity",
                                                analyses), out_dir / "fig_sensitivity.png")]
    if envelope:
        written.append(_save(plotting.margin_envelope(f"{title}: disk margins across the trim family",
                                                      envelope_label, envelope), out_dir / "fig_margins_envelope.png"))
    units = {"delta_h": "rad", "delta_v": "rad", "n": "rev/s", "lp": "m", "gamma_r": "rad", "m0": "kg",
             "theta": "rad", "q": "rad/s", "psi": "rad", "r": "rad/s", "u": "m/s", "z": "m"}
    for inp, resp in (measured or {}).items():
        written.append(_save(plotting.measured_bode(f"{title}: closed-loop response to a sinusoid on {inp} "
                                                    "(input disturbance), nonlinear model against linear", resp, units),
                             out_dir / f"fig_frequency_{inp}.png"))
    data = {**review.summary(), "loops": {k: a.summary() for k, a in analyses.items()},
            "envelope": envelope or {}, "measured_response": {k: r.summary() for k, r in (measured or {}).items()}}
    if provenance is not None:
        data["provenance"] = provenance
    written.append(write_json(out_dir / "review.json", data))
    return written


def write_identify_report(fit: Any, obs: Any, out_dir: Path, *, start_residuals: list[dict[str, Any]],
                          loo: list[dict[str, Any]] | None = None,
                          validation: dict[str, list[ValidationRow]] | None = None) -> list[Path]:
    """An identification report into ``out_dir``: ``summary.json``, ``index.html``, the
    correlation heatmap and the residuals; with ``validation`` (label -> the paper's
    validation rows of that parameter set, e.g. R1, B and the fitted one) their table side
    by side."""
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    labels = [f"{r['case']}: {r['quantity']}" for r in fit.residuals]
    fig = plotting.residual_bars(f"Residuals of '{obs.name}': start and fit", labels,
                                 [r["normalised_residual"] for r in start_residuals],
                                 [r["normalised_residual"] for r in fit.residuals])
    fig.savefig(out_dir / "fig_residuals.png", dpi=100)
    plotting.close(fig)
    written.append(out_dir / "fig_residuals.png")
    figs = {"residuals": "fig_residuals.png"}
    if len(fit.keys) > 1:
        fig = plotting.correlation_heatmap("Correlation of the estimates", fit.keys, fit.correlation)
        fig.savefig(out_dir / "fig_correlation.png", dpi=100)
        plotting.close(fig)
        written.append(out_dir / "fig_correlation.png")
        figs["correlation"] = "fig_correlation.png"
    table = []
    if validation:
        sets = list(validation)
        first = validation[sets[0]]
        for i, row in enumerate(first):
            table.append({"case": row.case, "quantity": row.quantity, "unit": row.unit, "paper": row.paper,
                          **{f"model {k}": validation[k][i].model for k in sets},
                          **{f"error {k}": 100 * validation[k][i].rel_error for k in sets}})
    summary = {"title": f"Identification of {', '.join(fit.keys)} from '{obs.name}'", "observations": obs.name,
               "description": obs.description, "fit": fit.summary(), "start_residuals": start_residuals,
               "loo": loo or [], "validation_sets": list(validation or {}), "validation": table, "figures": figs}
    written.append(write_json(out_dir / "summary.json", summary))
    num = lambda v: "—" if v is None else (f"{v:.4g}" if isinstance(v, float) else str(v))  # noqa: E731
    written.append(render_html("identify.html", jsonable(summary), out_dir / "index.html", {"num": num}))
    return written


def mission_summary(res: Any, mission: Any) -> dict[str, Any]:
    """The machine-readable account of a mission run (``metrics.json``)."""
    return {"title": f"Mission '{mission.name}' ({res.controller})", "mission": mission.name,
            "description": mission.description, "controller": res.controller, "navigation": mission.navigation,
            "metrics": res.metrics, "transitions": list(res.transitions), "fixes": list(res.fixes),
            "events": list(res.events)}


def write_mission_report(res: Any, mission: Any, out_dir: Path, states: Any,
                         provenance: dict[str, Any] | None = None) -> list[Path]:
    """A mission's figures (track, timeline, controls, energy), ``metrics.json``,
    ``timeseries.csv`` and ``index.html`` into ``out_dir``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    title = f"{mission.name} ({res.controller}, {mission.navigation.replace('_', ' ')} navigation)"
    figs = {"track": ("fig_track.png", plotting.mission_track(res, mission, f"{title}: track over ground")),
            "timeline": ("fig_timeline.png", plotting.mission_timeline(res, f"{title}: depth, state, heading",
                                                                       states, mission.guidance.min_depth)),
            "controls": ("fig_controls.png", plotting.mission_controls(res, f"{title}: actuators")),
            "energy": ("fig_energy.png", plotting.mission_energy(res.metrics, f"{title}: electrical energy by leg"))}
    written = [_save(fig, out_dir / name) for name, fig in figs.values()]
    summary = mission_summary(res, mission)
    summary["figures"] = {k: name for k, (name, _) in figs.items()}
    if provenance is not None:
        summary["provenance"] = provenance
    written.append(write_json(out_dir / "metrics.json", summary))
    written.append(res.save(out_dir / "timeseries.csv"))
    # |v| below 1e-9 is 0 (round-off: a current's zero component, an idle drive's joules)
    num = lambda v: "—" if v is None else ((f"{v:.4g}" if abs(v) >= 1e-9 else "0")  # noqa: E731
                                          if isinstance(v, float) else str(v))
    kilo = lambda v: None if v is None else v / 1000.0  # noqa: E731  (J -> kJ; None: not defined)
    written.append(render_html("mission.html", jsonable(summary), out_dir / "index.html", {"num": num, "kilo": kilo}))
    return written


def write_plan_report(vehicle: Vehicle, plan: Any, out_dir: Path, depth_top: float, depth_bottom: float,
                      head_currents: tuple[float, ...] = (0.2, 0.4), other_current: float = 0.2) -> list[Path]:
    """``plan.json`` and the energy-per-km map ``fig_energy_per_km.png``: cruise against speed
    and glide against angle (each angle's best m0) on the plan's course, in still water, in
    head currents [m/s], and in a cross and a following current of ``other_current`` [m/s]."""
    from .mission import planner

    out_dir.mkdir(parents=True, exist_ok=True)
    course = math.radians(plan.heading_deg)
    ahead = np.array([math.cos(course), math.sin(course)])
    right = np.array([-math.sin(course), math.cos(course)])
    cases = [("still water", np.zeros(2))]
    cases += [(f"head current {c:g} m/s", -c * ahead) for c in head_currents]
    cases += [(f"cross current {other_current:g} m/s", other_current * right),
              (f"following current {other_current:g} m/s", other_current * ahead)]
    curves: dict[str, dict[str, tuple[np.ndarray, np.ndarray]]] = {"cruise": {}, "glide": {}}
    for label, cur in cases:
        cr = planner.cruise_options(vehicle, cur, course)
        curves["cruise"][label] = (np.array([o.setting for o in cr]), np.array([o.energy_per_km_J for o in cr]))
        gl = planner.glide_options(vehicle, cur, course, depth_top, depth_bottom)
        angles = sorted({o.setting for o in gl})
        best = [min(o.energy_per_km_J for o in gl if o.setting == a) for a in angles]
        curves["glide"][label] = (np.array(angles), np.array(best))
    fig = plotting.energy_per_km_map(curves, f"{vehicle.name} ({vehicle.reading}): electrical energy per km over "
                                     f"ground, glide band {depth_top:g}-{depth_bottom:g} m (each angle's best m0), "
                                     f"hotel {vehicle.energy.hotel_load:g} W")
    written = [_save(fig, out_dir / "fig_energy_per_km.png")]
    written.append(write_json(out_dir / "plan.json", plan.as_dict()))
    return written


def _families(f: Any) -> dict[str, float]:
    """Spec fractions [%] by '<controller> <family>' from a campaign summary's groups (a
    list) or the robust-design script's family figures (a dict)."""
    if isinstance(f, dict):
        return {k: 100 * v["fraction"] for k, v in f.items()}
    return {f"{g['controller']} {Path(g['plant']).stem}": 100 * g["meets_spec_fraction"] for g in f or []}


def write_robust_report(summary: dict[str, Any], out_dir: Path) -> list[Path]:
    """The robust-design report into ``out_dir`` (``index.html`` and its figures) from its
    summary: ``tuning`` (the tuner's record), ``review_nominal`` and ``review_robust``
    (``review --robust`` of each design on plants not tuned on), ``tradeoff`` (a loop's
    worst IAE against its margin floor), ``campaign`` (``nominal`` and ``robust`` family
    figures, either may be None) and, if given, ``schedule`` (``note``, and ``checks``: plant
    label -> the gain schedule's :class:`~petrel_ctrl.robust.schedule.ScheduleCheck` summary)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    written, figs = [], {}
    nom, rob = summary["review_nominal"], summary["review_robust"]
    labels = [m["label"] for m in nom["members"]]
    panels = (("heading_overshoot_pct", 10.0, False), ("depth_overshoot_pct", 10.0, False),
              ("input_disk_margin", 0.5, True), ("multiloop_output_disk_margin", 0.3, True))
    values = {}
    for design, rv in (("nominal", nom), ("robust", rob)):
        by = {m["label"]: m for m in rv["members"]}
        values[design] = {
            name: [(by[lb]["overshoot_pct"].get(name.split("_")[0], float("nan")) if "overshoot" in name
                    else by[lb][name]) if lb in by and by[lb]["error"] == "" else float("nan") for lb in labels]
            for name, _, _ in panels}
    fig = plotting.robust_members(f"Nominal and robust design on the {len(labels)} plants of the review set "
                                  f"(seed {summary['review_seed']}: not the tuner's)", labels, panels, values)
    written.append(_save(fig, out_dir / "fig_members.png"))
    figs["members"] = "fig_members.png"
    if summary.get("tradeoff"):
        fig = plotting.robust_tradeoff(f"What robustness costs: the {summary['tradeoff_loop']} loop tuned over the\n"
                                       "design set for each disk-margin floor", summary["tradeoff"])
        written.append(_save(fig, out_dir / "fig_tradeoff.png"))
        figs["tradeoff"] = "fig_tradeoff.png"
    camp = summary.get("campaign") or {}
    n, r = _families(camp.get("nominal")), _families(camp.get("robust"))
    if n or r:
        keys = sorted(set(n) | set(r))
        fig = plotting.robust_spec_fractions("robust_cruise flown on the nonlinear model\n(the campaign's own samples)",
                                             [(k, n.get(k, float("nan")), r.get(k)) for k in keys])
        written.append(_save(fig, out_dir / "fig_campaign.png"))
        figs["campaign"] = "fig_campaign.png"
        summary = {**summary, "campaign_rows": [{"group": k, "nominal": n.get(k), "robust": r.get(k)} for k in keys]}
    if summary.get("schedule"):
        fig = plotting.schedule_margins("The cruise gain schedule across the speed envelope (three times the "
                                        "stability report's grid)", summary["schedule"]["checks"])
        written.append(_save(fig, out_dir / "fig_schedule.png"))
        figs["schedule"] = "fig_schedule.png"
    summary = {**summary, "figures": figs}
    num = lambda v: "—" if v is None else (f"{v:.4g}" if isinstance(v, float) else str(v))  # noqa: E731
    written.append(render_html("robust.html", jsonable(summary), out_dir / "index.html", {"num": num}))
    return written
