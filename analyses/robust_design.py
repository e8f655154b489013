"""Regenerate the curated robust-design results (reports/robust/): the robust cruise PID,
its worst case on plants it was not tuned on, and robust_cruise flown with it.

1. ``tune``: the cruise PID tuned on robust_cruise's design set (its nominal sets, 8 box
   samples and 2 corners per alternative, seed 0: a stream that is not the campaign's) ->
   reports/robust/robust_cruise_pid.json (the gains file) and .robust.json (the tuning).
2. ``review``: nominal and robust designs closed on another design set (seed 1, never
   tuned on): the worst member per criterion and the robust stability margin ->
   reports/robust/review_nominal.json, review_robust.json.
3. ``fly``: robust_cruise at ``--samples`` (default 900) with the robust gains, on Dask ->
   reports/campaigns/robust_cruise-robust_cruise_pid-<N>samples/ (its report summary is
   the curated part), and reports/robust/summary.json: the spec fractions and median
   depth RMS error of nominal (the curated robust_cruise) and robust designs, per family.

4. ``tradeoff``: the heading loop tuned for disk-margin floors 0.4-0.8 on the tuning set ->
   reports/robust/tradeoff.json.
5. ``schedule``: the scheduled cruise PID judged at every loop break at ``--schedule-density``
   (3) times the stability report's cruise speeds, on R1 and reading B ->
   reports/robust/schedule.json.
6. ``report``: reports/robust/index.html with its figures, from the files above.

    python analyses/robust_design.py [--steps tune,review,fly,tradeoff,schedule,report] [--samples 900]
        [--workers 2] [--set-samples 8] [--set-corners 2] [--restarts 2] [--schedule-density 3] [--out reports/robust]
        [--campaigns reports/campaigns]

About 6 + 2 + 25 + 1 minutes on 2 cores at the default sizes; CI runs it with an empty box
(``--set-samples 0 --set-corners 0 --restarts 0 --samples 1 --floors 0.5,0.8``), a
smoke run.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
from pathlib import Path




def _cli(*args: str) -> None:
    cmd = [sys.executable, "-m", "petrel_ctrl", *args]
    print("$ petrel-ctrl " + " ".join(args), flush=True)
    subprocess.run(cmd, check=True)


def _family_figures(folder: Path) -> dict[str, dict[str, float]]:
    """Per controller and plant family: runs, spec met fraction, median depth RMS error [m]."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    t = pa.concat_tables([pq.read_table(p) for p in sorted((folder / "runs").glob("part-*.parquet"))],
                         promote_options="default").to_pydict()
    out: dict[str, dict[str, float]] = {}
    for i, ctrl in enumerate(t["controller"]):
        key = f"{ctrl} {Path(t['plant'][i]).stem}"
        out.setdefault(key, {"runs": 0, "meets_spec": 0, "rmse": []})
        out[key]["runs"] += 1
        out[key]["meets_spec"] += bool(t["meets_spec"][i])
        if t["m.depth_rmse_m"][i] is not None:
            out[key]["rmse"].append(t["m.depth_rmse_m"][i])
    return {k: {"runs": v["runs"], "meets_spec": v["meets_spec"], "fraction": v["meets_spec"] / v["runs"],
                "median_depth_rmse_m": statistics.median(v["rmse"]) if v["rmse"] else None}
            for k, v in sorted(out.items())}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", default="tune,review,fly,tradeoff,schedule,report")
    ap.add_argument("--samples", type=int, default=900)
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--set-samples", type=int, default=8, help="design set: box samples per alternative")
    ap.add_argument("--set-corners", type=int, default=2, help="design set: box corners per alternative")
    ap.add_argument("--restarts", type=int, default=2, help="the tuner's seeded starts per loop")
    ap.add_argument("--floors", default="0.4,0.5,0.55,0.65,0.8", help="the trade-off's disk-margin floors")
    ap.add_argument("--schedule-density", type=int, default=3,
                    help="the gain schedule judged at this many times the stability report's cruise speeds")
    ap.add_argument("--out", type=Path, default=Path("reports/robust"))
    ap.add_argument("--campaigns", type=Path, default=Path("reports/campaigns"))
    args = ap.parse_args()
    steps = args.steps.split(",")
    out = args.out
    gains = out / "robust_cruise_pid.json"
    out.mkdir(parents=True, exist_ok=True)
    box = ["--set-samples", str(args.set_samples), "--set-corners", str(args.set_corners)]
    if "tune" in steps:
        _cli("tune", "pid", "--mode", "cruise", "--robust", "robust_cruise", "--seed", "0", *box,
             "--restarts", str(args.restarts), "--out", str(gains), "--force")
    if "review" in steps:
        for name, extra in (("nominal", []), ("robust", ["--gains", str(gains)])):
            _cli("review", "pid", "--robust", "robust_cruise", "--seed", "1", *box, *extra,
                 "--out", str(out / f"_{name}"))
            (out / f"_{name}" / "robust.json").replace(out / f"review_{name}.json")
            (out / f"_{name}").rmdir()
    if "fly" in steps:
        folder = args.campaigns / f"robust_cruise-{gains.stem}-{args.samples}samples"
        workers = ["--workers", str(args.workers)] if args.workers else []
        _cli("campaign", "run", "robust_cruise", "--gains", f"pid={gains}", "--samples", str(args.samples),
             "--out", str(folder), "--no-progress", *workers)
        nominal = args.campaigns / "robust_cruise"
        # the nominal design's runs, where they are on this machine (a clone has only their summary)
        if (nominal / "runs").is_dir():
            nominal_families = _family_figures(nominal)
        elif (nominal / "report" / "summary.json").is_file():
            nominal_families = json.loads((nominal / "report" / "summary.json").read_text())["groups"]
        else:
            nominal_families = None
        summary = {"robust": {"folder": str(folder), "families": _family_figures(folder)},
                   "nominal": {"folder": str(nominal), "families": nominal_families}}
        (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
        for k, v in summary["robust"]["families"].items():
            print(f"  robust design, {k}: meets spec {v['meets_spec']}/{v['runs']} ({100 * v['fraction']:.1f} %), "
                  f"median depth RMS error {v['median_depth_rmse_m']:.3g} m")
    if "tradeoff" in steps:
        _tradeoff(out, args)
    if "schedule" in steps:
        _schedule(out, args)
    if "report" in steps:
        _report(out)


def _tradeoff(out: Path, args: argparse.Namespace) -> None:
    from petrel_ctrl import params, report, robust
    from petrel_ctrl.robust import pidtune
    from petrel_ctrl.scenario import load_scenario

    ds = robust.design_set("robust_cruise", samples=args.set_samples, corners=args.set_corners, seed=0)
    floors = tuple(float(f) for f in args.floors.split(","))
    print(f"trade-off: the heading loop at disk-margin floors {floors} on {len(ds.members)} plants", flush=True)
    rows = pidtune.tradeoff(params.bundled(), load_scenario("cruise_depth_heading"), ds, "heading", floors,
                            restarts=min(args.restarts, 1))
    report.write_json(out / "tradeoff.json", {"loop": "heading", "members": len(ds.members), "rows": rows})
    for r in rows:
        print(f"  floor {r['disk_floor']:.2f}: worst IAE {r['worst_iae_s']:.3g} s, met {r['feasible']}")


def _schedule(out: Path, args: argparse.Namespace) -> None:
    from petrel_ctrl import params, report
    from petrel_ctrl.loops import ENVELOPE
    from petrel_ctrl.request import DesignRequest
    from petrel_ctrl.robust import schedule as rs
    from petrel_ctrl.scenario import load_scenario

    v, req = params.bundled(), DesignRequest.of(load_scenario("cruise_depth_heading"))
    sched = rs.nominal_schedule(v, req)
    speeds = rs.dense_speeds(ENVELOPE["cruise"], args.schedule_density)
    checks = {}
    for label, plant in (("R1 (the design model)", v), ("reading B", params.bundled("petrel_turn_calibrated"))):
        c = rs.check_schedule(v, sched, req, speeds, plant_vehicle=plant)
        checks[label] = c.summary()
        w = c.worst
        print(f"gain schedule on {label}: {c.verdict} at {len(speeds)} speeds; worst loop break "
              f"{w.min_break} {w.min_break_margin:.3f} at {w.speed:.3g} m/s", flush=True)
    report.write_json(out / "schedule.json", {"density": args.schedule_density, "checks": checks})


def _report(out: Path) -> None:
    from petrel_ctrl import autopilots, params, report
    from petrel_ctrl.robust.loop import RobustTargets
    from petrel_ctrl.scenario import load_scenario

    import dataclasses

    load = lambda name: json.loads((out / name).read_text()) if (out / name).is_file() else None  # noqa: E731
    tuning = load("robust_cruise_pid.robust.json")
    nom, rob = load("review_nominal.json"), load("review_robust.json")
    trade, camp, sched = load("tradeoff.json"), load("summary.json"), load("schedule.json")
    nominal = autopilots.pid_autopilot(params.bundled(), load_scenario("cruise_depth_heading")).gains
    summary = {
        "title": "Robust design: the cruise PID for robust_cruise's plants",
        "description": "Designed on reading R1 at 1.5 m/s (cruise_depth_heading's request); tuned on the design set "
                       "of robust_cruise's plant description (R1 and B, Table 2 coefficients and z_w +-30 %), its "
                       "samples drawn apart from the campaign's; reviewed on a second design set; flown on the "
                       "campaign's own samples. Regenerate with python analyses/robust_design.py.",
        "tuning": tuning, "tuning_members": len(tuning["design_set_members"]),
        "nominal_gains": {k: dataclasses.asdict(g) for k, g in nominal.gains.items()},
        "targets": dataclasses.asdict(RobustTargets()),
        "review_nominal": nom, "review_robust": rob, "review_members": len(rob["members"]),
        "review_seed": 1, "tradeoff": trade["rows"] if trade else [], "tradeoff_loop": "heading",
        "campaign": None if camp is None else {"nominal": camp["nominal"]["families"],
                                               "robust": camp["robust"]["families"]},
        "campaign_note": "" if camp is None else f"robust_cruise's own samples ({camp['robust']['folder']}), both "
                         "designs on the same cases; the MPC flown again beside the robust PID is its nominal design.",
        "schedule": None if sched is None else {
            "checks": sched["checks"],
            "note": f"The scheduled cruise PID (sim --schedule; review pid --schedule): the nominal design at each "
                    f"node, gains interpolated in the measured speed, judged at {sched['density']} times the stability "
                    "report's cruise speeds, designed on R1 and closed on R1 and on reading B. Every loop break's "
                    "disk margin, one at a time, against the review's floor 0.5; all measurements at once "
                    "(the multi-loop output margin) the review judges against 0.3, a warning below."},
        "not_done": ["the robust MPC (weights, back-off, estimator, schedule): the MPC here is the nominal design",
                     "the glide autopilot's robust tuning (robust_glide): the tuner refuses the glide",
                     "a robust gain schedule: the schedule above is the nominal design's at its nodes (it holds the "
                     "floor on R1 and B); the robust gains are tuned at 1.5 m/s only, not on every member at every speed",
                     "design sets from an identify result's covariance and from the trim family's operating points"],
    }
    written = report.write_robust_report(summary, out)
    print(f"wrote {len(written)} files; {out / 'index.html'}")


if __name__ == "__main__":
    main()
