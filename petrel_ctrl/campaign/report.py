"""The campaign report: counts, spec fractions, metric distributions, the worst cases and
the sensitivity of each metric to each uncertain parameter (``summary.json`` + HTML +
figures), computed from the recorded runs alone.

Sensitivity is Spearman's rank correlation of a metric with a parameter over the runs that
completed, per controller; |rho| with a two-sided p-value below 0.01 is marked.  With a
few hundred runs a |rho| below ~0.15 cannot be told from none.  A campaign sampled with
the ``saltelli`` design also gets Sobol' indices (first order and total, Saltelli 2010, with
bootstrap 95 % intervals) of each metric, and of the indicators "met the spec" and
"diverged", per scenario and controller; a metric some run of the design lacks (a diverged
run has none) has no indices and is listed as incomplete.
"""

from __future__ import annotations

import math
import warnings
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np
from scipy import stats

from .. import kinds, plotting
from ..closed_loop import last_step
from ..report import jsonable, render_html, write_json
from .cases import sobol_design_values
from .engine import campaign_cases, campaign_of_results
from .runner import case_setup, meets_spec
from .store import read_results, records

__all__ = ["summarize", "write_campaign_report", "sobol_sensitivity", "screen_margins", "METRICS"]

#: metrics shown (column, label, unit); a metric no run has is left out
METRICS: tuple[tuple[str, str, str], ...] = (
    ("m.depth_rmse_m", "depth RMS error", "m"),
    ("m.heading_rmse_deg", "heading RMS error", "deg"),
    ("m.heading_final_error_deg", "final heading error", "deg"),
    ("m.depth_step.overshoot_m", "depth-step overshoot", "m"),
    ("m.heading_step.overshoot_deg", "heading-step overshoot", "deg"),
    ("m.depth_step.settling_time_s", "depth-step settling time", "s"),
    ("m.glide_angle_error_deg", "glide-angle error", "deg"),
    ("m.pitch_max_deg", "largest |pitch|", "deg"),
    ("m.pitch_past_soft_bound_deg", "|pitch| past the MPC's soft bound", "deg"),
    ("m.energy_propeller_J", "propeller energy", "J"),
    ("m.energy_buoyancy_J", "buoyancy-engine energy", "J"),
)
#: metrics of one kind alone (the MPC's soft bound: a PID run has none)
_KIND_ONLY = frozenset().union(*(k.metrics for k in kinds.KINDS.values()))


def _own(controller: str) -> frozenset[str]:
    """The kind-only metrics of a controller's runs (none for a name no kind has)."""
    k = kinds.KINDS.get(controller)
    return k.metrics if k is not None else frozenset()


def _metrics_of(controller: str) -> tuple[tuple[str, str, str], ...]:
    """The METRICS a controller's runs are judged by (results recorded before the runner
    left the MPC's own metrics out of PID runs carry them: they are not shown)."""
    return tuple(m for m in METRICS if m[0] not in _KIND_ONLY or m[0] in _own(controller))

_WORST = 5


def _finite(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _groups(runs: list[dict[str, Any]]) -> list[dict[str, Any]]:
    by = defaultdict(list)
    for r in runs:
        by[(r["scenario"], r["controller"], r["plant"])].append(r)
    out = []
    for (sc, ctrl, plant), rs in sorted(by.items()):
        n = len(rs)
        out.append({
            "scenario": sc, "controller": ctrl, "plant": plant, "runs": n,
            "ok": sum(r["status"] == "ok" for r in rs),
            "diverged": sum(r["status"] == "diverged" for r in rs),
            "errors": sum(r["status"] == "error" for r in rs),
            "meets_spec": sum(bool(r["meets_spec"]) for r in rs),
            "meets_spec_fraction": sum(bool(r["meets_spec"]) for r in rs) / n,
            "runs_with_unsolved_qp": sum((r.get("e.not_solved") or 0) > 0 for r in rs),
            "unsolved_qp_steps": int(sum(r.get("e.not_solved") or 0 for r in rs)),
            "limit_violations": sum((r.get("m.max_limit_violation") or 0) > 0 for r in rs),
        })
    return out


def _distributions(runs: list[dict[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for col, label, unit in METRICS:
        per = {}
        for ctrl in sorted({r["controller"] for r in runs}):
            if (col, label, unit) not in _metrics_of(ctrl):
                continue
            v = np.array([r[col] for r in runs if r["controller"] == ctrl and _finite(r.get(col))])
            if len(v) and np.any(v != 0.0):  # a metric that is 0 in every run (cruise buoyancy energy) says nothing
                per[ctrl] = {"n": len(v), "median": float(np.median(v)), "p90": float(np.quantile(v, 0.9)),
                             "max": float(v.max())}
        if per:
            out[col] = {"label": label, "unit": unit, "by_controller": per}
    return out


def _badness(r: dict[str, Any]) -> tuple[int, int, float]:
    """Order of the worst cases: errors, diverged, spec failures, then the largest tracking
    error (cruise: the depth RMS error per metre of depth step, so a large step is not
    worse for being large; glide: the final heading error)."""
    rank = {"error": 2, "diverged": 1}.get(r["status"], 0)
    if r["scenario"].startswith("cruise"):
        err = r.get("m.depth_rmse_m")
        step = abs(r.get("v.depth_step") or 0.0)
        err = err / max(step, 1.0) if _finite(err) else None
    else:
        err = r.get("m.heading_final_error_deg")
    return rank, int(not r["meets_spec"]), err if _finite(err) else -1.0


def _worst(runs: list[dict[str, Any]], results_dir: Path) -> dict[str, list[dict[str, Any]]]:
    out = {}
    for ctrl in sorted({r["controller"] for r in runs}):
        rs = sorted((r for r in runs if r["controller"] == ctrl), key=_badness, reverse=True)[:_WORST]
        out[ctrl] = [{"case_id": r["case_id"], "status": r["status"], "plant": r["plant"],
                      "why": r["spec_failures"] or "met the spec",
                      "depth_rmse_m": r.get("m.depth_rmse_m"), "pitch_max_deg": r.get("m.pitch_max_deg"),
                      "heading_final_error_deg": r.get("m.heading_final_error_deg"),
                      "rerun": f"petrel-ctrl campaign rerun {results_dir} {r['case_id']}"} for r in rs]
    return out


def _sensitivity(runs: list[dict[str, Any]]) -> dict[str, Any]:
    plants = sorted({r["plant"] for r in runs})
    if len(plants) > 1:  # the plant alternative as a parameter: its index among them (R1 = 0, B = 1)
        runs = [{**r, "a.plant": float(plants.index(r["plant"]))} for r in runs]
    params = sorted({k for r in runs for k in r if k.startswith(("p.", "v.", "a."))})
    out: dict[str, Any] = {"parameters": params, "plants": plants, "by_controller": {}}
    for ctrl in sorted({r["controller"] for r in runs}):
        ok = [r for r in runs if r["controller"] == ctrl and r["status"] == "ok"]
        table = {}
        for col, label, _ in _metrics_of(ctrl):
            y = [r.get(col) for r in ok]
            if sum(_finite(v) for v in y) < 8 or len({v for v in y if _finite(v)}) < 3:
                continue  # too few runs, or a metric constant over them: no rank correlation
            row = {}
            for p in params:
                pairs = [(r[p], v) for r, v in zip(ok, y) if _finite(v) and _finite(r.get(p))]
                if len(pairs) < 8 or len({a for a, _ in pairs}) < 3:
                    continue
                rho, pval = stats.spearmanr(*zip(*pairs))
                if _finite(rho):
                    row[p] = {"rho": float(rho), "p": float(pval), "significant": bool(pval < 0.01)}
            table[col] = row
        out["by_controller"][ctrl] = table
    return out


#: bootstrap resamples for the Sobol' indices' confidence intervals
_SOBOL_RESAMPLES = 300


def _sobol_intervals(res: Any) -> tuple[list[list[float] | None], list[list[float] | None]]:
    """Percentile bootstrap 95 % intervals of the first-order and total indices, one
    [low, high] (or None) per dimension.

    scipy's own interval is BCa, which is undefined (NaN, with a warning) for an index that is
    0 in every resample (a dimension the output does not depend on); the percentile interval
    of the same bootstrap distribution is not, and resamples whose output variance is zero
    (an indicator true in one run) are left out of it.
    """
    with warnings.catch_warnings(), np.errstate(divide="ignore", invalid="ignore"):
        warnings.simplefilter("ignore")
        boot = res.bootstrap(confidence_level=0.95, n_resamples=_SOBOL_RESAMPLES)
    out = []
    for b in (boot.first_order, boot.total_order):
        dist = np.atleast_2d(b.bootstrap_distribution)
        cis: list[list[float] | None] = []
        for row in dist:
            row = row[np.isfinite(row)]
            cis.append([float(np.percentile(row, 2.5)), float(np.percentile(row, 97.5))] if len(row) else None)
        out.append(cis)
    return out[0], out[1]


def sobol_sensitivity(campaign: Any, runs: list[dict[str, Any]]) -> dict[str, Any] | None:
    """Sobol' indices of each metric to each sampled dimension, per scenario and controller,
    from a saltelli design's runs (None for another sampler)."""
    if campaign.sampler != "saltelli":
        return None
    n = campaign.samples
    out: dict[str, Any] = {"base_samples": n, "scenarios": []}
    for j, sv in enumerate(campaign.scenarios):
        dims = campaign.dimensions(j)
        N = campaign.scenario_samples(j)
        entry: dict[str, Any] = {"scenario": sv.scenario.name, "dimensions": list(dims), "by_controller": {}}
        for ctrl in campaign.controllers:
            outputs = [("meets_spec", "met the spec (0/1)", ""), ("diverged", "diverged (0/1)", ""),
                       *_metrics_of(ctrl)]
            by_sample = {r["sample"]: r for r in runs if r["scenario_index"] == j and r["controller"] == ctrl}
            table: dict[str, Any] = {}
            incomplete: dict[str, int] = {}
            for col, label, unit in outputs:
                vals = np.full(N, np.nan)
                for i, r in by_sample.items():
                    if i < N:
                        v = (float(bool(r["meets_spec"])) if col == "meets_spec" else
                             float(r["status"] == "diverged") if col == "diverged" else r.get(col))
                        if col in ("meets_spec", "diverged") and r["status"] == "error":
                            v = None  # an exception says nothing of the plant
                        vals[i] = v if _finite(v) else np.nan
                missing = int(np.sum(~np.isfinite(vals)))
                if missing:
                    if missing < N:
                        incomplete[col] = missing
                    continue
                if np.ptp(vals) == 0.0:
                    continue  # the same in every run: nothing to apportion
                res = stats.sobol_indices(func=sobol_design_values(vals, n, len(dims)), n=n)
                first, total = _sobol_intervals(res)
                table[col] = {"label": label, "unit": unit, "variance": float(np.var(vals)), "indices": {
                    d: {"first": float(res.first_order[k]), "total": float(res.total_order[k]),
                        "first_ci": first[k], "total_ci": total[k]}
                    for k, d in enumerate(dims)}}
            entry["by_controller"][ctrl] = {"runs": len(by_sample), "expected": N, "outputs": table,
                                            "incomplete": incomplete}
        out["scenarios"].append(entry)
    return out


#: how far past the MPC's soft pitch bound a run may go and still count as holding it [deg]
SOFT_BOUND_TOLERANCE_DEG = 1.0


def _soft_bound(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """The MPC runs' largest |pitch| past the soft bound, and how many exceed the tolerance."""
    v = [r.get("m.pitch_past_soft_bound_deg") for r in runs if "m.pitch_past_soft_bound_deg" in _own(r["controller"])]
    v = [x for x in v if _finite(x)]
    return {"runs": len(v), "tolerance_deg": SOFT_BOUND_TOLERANCE_DEG,
            "max_past_deg": max(v) if v else None,
            "past_tolerance": sum(x > SOFT_BOUND_TOLERANCE_DEG for x in v)}


def _pitch_bounds(runs: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per scenario, the pitch bounds its completed runs flew under [deg] (the scenario's,
    one for every controller), by controller; None where a record predates the bound."""
    out = []
    for sc in sorted({r["scenario"] for r in runs}):
        by = {}
        for ctrl in sorted({r["controller"] for r in runs if r["scenario"] == sc}):
            vals = {r.get("m.pitch_bound_deg") for r in runs
                    if r["scenario"] == sc and r["controller"] == ctrl and r["status"] == "ok"}
            by[ctrl] = sorted(vals, key=lambda v: (v is None, v or 0.0))
        flat = {v for vs in by.values() for v in vs}
        out.append({"scenario": sc, "by_controller": by,
                    "same_for_every_controller": len(flat) == 1 and None not in flat})
    return out


def _screen_agreement(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """How the linear screen's verdict predicts the nonlinear runs, per controller: counts of
    (screen stable / unstable / not judged) x (run completed / diverged / error), and of
    screen-stable runs that met the spec."""
    out = {}
    for ctrl in sorted({r["controller"] for r in runs}):
        rs = [r for r in runs if r["controller"] == ctrl]
        table = {}
        for verdict, label in ((True, "stable"), (False, "unstable"), (None, "not judged")):
            sel = [r for r in rs if r.get("screen.stable") is verdict]
            table[label] = {"runs": len(sel), "meets_spec": sum(bool(r["meets_spec"]) for r in sel),
                            **{st: sum(r["status"] == st for r in sel) for st in ("ok", "diverged", "error")}}
        div = [r for r in rs if r["status"] == "diverged"]
        out[ctrl] = {"table": table,
                     "diverged_flagged": sum(r.get("screen.stable") is False for r in div),
                     "diverged": len(div), "margins": screen_margins(rs)}
    return out


def screen_margins(runs: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The screen's input margins per plant alternative and over all (one controller's runs):
    how many runs have them, the smallest, the 5th percentile and the median of the disk
    margin alpha_max [-] and of the phase margin [deg]; and the fraction that met the spec
    among the tenth of the runs with the smallest disk margin (at least one run) against
    the rest: whether a small linear margin foretells a poor nonlinear run.  Rows with no
    margin (the screen could not judge the plant) are left out and counted apart."""
    out = []
    for plant in sorted({r["plant"] for r in runs}) + ["all"]:
        sel = runs if plant == "all" else [r for r in runs if r["plant"] == plant]
        have = [r for r in sel if _finite(r.get("screen.disk_margin")) and _finite(r.get("screen.phase_margin_deg"))]
        row: dict[str, Any] = {"plant": plant, "runs": len(have), "without_margins": len(sel) - len(have)}
        if have:
            dm = np.array([r["screen.disk_margin"] for r in have], float)
            pm = np.array([r["screen.phase_margin_deg"] for r in have], float)
            for key, v in (("disk_margin", dm), ("phase_margin_deg", pm)):
                row[key] = {"min": float(np.min(v)), "p5": float(np.percentile(v, 5)), "median": float(np.median(v))}
            order = np.argsort(dm, kind="stable")
            k = max(1, len(have) // 10)
            met = np.array([bool(r["meets_spec"]) for r in have])
            row["met_spec_lowest_tenth"] = float(np.mean(met[order[:k]]))
            row["met_spec_rest"] = float(np.mean(met[order[k:]])) if len(have) > k else None
        out.append(row)
    return out


def _rejudged(campaign, cases, runs: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The completed runs judged again by the current spec rule (:func:`meets_spec`) from
    their recorded metrics, so a results folder is reported by one rule whenever it ran,
    with the step overshoots in the reference's unit added."""
    by_id = {c.case_id: c for c in cases}
    out = []
    for r in runs:
        if r["status"] == "ok" and r["case_id"] in by_id:
            sc = case_setup(campaign, by_id[r["case_id"]])[2]
            ok, why = meets_spec(sc, {k: v for k, v in r.items() if v is not None})
            r = {**r, "meets_spec": ok, "spec_failures": why}
            # overshoots in the reference's unit: a percentage of a near-zero step says nothing
            for key, table, unit in (("depth_step", sc.depth_ref, "m"), ("heading_step", sc.heading_ref_deg, "deg")):
                pct = r.get(f"m.{key}.overshoot_pct")
                last = last_step(table, r.get("m.sim_time_s", math.inf), heading=key == "heading_step")
                if _finite(pct) and last is not None:
                    r[f"m.{key}.overshoot_{unit}"] = pct / 100 * last.size
        out.append(r)
    return out


def _load(results_dir: Path) -> tuple[dict[str, Any], Any, int, list[dict[str, Any]]]:
    """(metadata, campaign, cases expected, runs re-judged) of a results folder."""
    meta, table = read_results(results_dir)
    campaign = campaign_of_results(results_dir)
    cases = campaign_cases(campaign)
    return meta, campaign, len(cases), _rejudged(campaign, cases, records(table))


def summarize(results_dir: Path) -> dict[str, Any]:
    """The campaign report's summary (plain data) from a results folder."""
    return _summary(results_dir, *_load(results_dir))


def _summary(results_dir: Path, meta: dict[str, Any], campaign: Any, expected: int,
             runs: list[dict[str, Any]]) -> dict[str, Any]:
    statuses = defaultdict(int)
    for r in runs:
        statuses[r["status"]] += 1
    wall = [r.get("time.wall_s") for r in runs if _finite(r.get("time.wall_s"))]
    return {
        "title": f"Robustness campaign: {campaign.name}",
        "campaign": {"name": campaign.name, "description": campaign.description, "origin": meta["origin"],
                     "design": campaign.design, "alternatives": list(campaign.alternatives),
                     "uncertain": [u.key for u in campaign.uncertain], "samples": campaign.samples,
                     "sampler": campaign.sampler, "seed": campaign.seed},
        "counts": {"expected": expected, "recorded": len(runs), "missing": expected - len(runs),
                   **{s: statuses.get(s, 0) for s in ("ok", "diverged", "error")},
                   "runs_with_unsolved_qp": sum((r.get("e.not_solved") or 0) > 0 for r in runs),
                   "limit_violations": sum((r.get("m.max_limit_violation") or 0) > 0 for r in runs)},
        "complete": len(runs) == expected,
        "worker_s_per_run": float(np.mean(wall)) if wall else None,
        "groups": _groups(runs),
        "distributions": _distributions(runs),
        "worst": _worst(runs, Path(results_dir)),
        "sensitivity": _sensitivity(runs),
        "sobol": sobol_sensitivity(campaign, runs),
        "screen": _screen_agreement(runs),
        "soft_pitch_bound": _soft_bound(runs),
        "pitch_bounds": _pitch_bounds(runs),
        "errors": sorted({(r["error_type"], r["error_where"]) for r in runs if r["status"] == "error"}),
    }


def write_campaign_report(results_dir: Path, out_dir: Path | None = None) -> tuple[dict[str, Any], list[Path]]:
    """Write ``summary.json``, ``index.html`` and the figures (default: into the results
    folder's ``report/``); the summary and the files written."""
    results_dir = Path(results_dir)
    out = Path(out_dir) if out_dir is not None else results_dir / "report"
    out.mkdir(parents=True, exist_ok=True)
    loaded = _load(results_dir)
    runs = loaded[3]
    summary = _summary(results_dir, *loaded)
    written = []
    figs = {}
    if summary["distributions"]:
        fig = plotting.campaign_ecdf(runs, summary["distributions"])
        fig.savefig(out / "ecdf.png", dpi=90)
        plotting.close(fig)
        figs["ecdf"] = "ecdf.png"
        written.append(out / "ecdf.png")
    if any(summary["sensitivity"]["by_controller"].values()):
        fig = plotting.campaign_sensitivity(summary["sensitivity"])
        fig.savefig(out / "sensitivity.png", dpi=90)
        plotting.close(fig)
        figs["sensitivity"] = "sensitivity.png"
        written.append(out / "sensitivity.png")
    sob = summary["sobol"]
    if sob and any(t["outputs"] for sc in sob["scenarios"] for t in sc["by_controller"].values()):
        fig = plotting.campaign_sobol(sob)
        fig.savefig(out / "sobol.png", dpi=90)
        plotting.close(fig)
        figs["sobol"] = "sobol.png"
        written.append(out / "sobol.png")
    summary["figures"] = figs
    written.append(write_json(out / "summary.json", summary))
    html = render_html("campaign.html", jsonable(summary), out / "index.html", {
        "num": lambda v: "—" if v is None else (f"{v:.3g}" if isinstance(v, float) else str(v)),
        "pct": lambda v: "—" if v is None else f"{100 * v:.0f} %"})
    written.append(html)
    return summary, written
