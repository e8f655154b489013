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

    python analyses/robust_design.py [--steps tune,review,fly] [--samples 900] [--workers 2]
        [--set-samples 8] [--set-corners 2] [--restarts 2] [--out reports/robust]
        [--campaigns reports/campaigns]

About 6 + 2 + 25 minutes on 2 cores at the default sizes; CI runs it with an empty box
(``--set-samples 0 --set-corners 0 --restarts 0 --samples 1``), a smoke run.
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
    ap.add_argument("--steps", default="tune,review,fly")
    ap.add_argument("--samples", type=int, default=900)
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--set-samples", type=int, default=8, help="design set: box samples per alternative")
    ap.add_argument("--set-corners", type=int, default=2, help="design set: box corners per alternative")
    ap.add_argument("--restarts", type=int, default=2, help="the tuner's seeded starts per loop")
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


if __name__ == "__main__":
    main()
