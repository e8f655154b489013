"""Run both bundled robustness campaigns and print the figures a reviewer asks for.

For each campaign (robust_cruise, robust_glide; ``--samples`` per scenario overrides the
files', each sample flown by PID and MPC): runs completed / diverged / errors, non-finite
values that reached the plant, unsolved QPs and the steps the fallback covered, actuator
limit violations, and for each controller the fraction of runs that met the scenario's
spec on the R1 and B plant families, with the worst case and the command that re-runs it.
Not part of CI (hours at full size); ``--samples 2 --duration 30`` is a smoke run.

    python analyses/robustness_campaigns.py [--samples 500] [--workers 2] [--out reports/campaigns]
        [--campaigns robust_cruise,robust_glide]
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

from petrel_ctrl import campaign as cp


def _print(summary: dict, runs: list[dict]) -> None:
    c = summary["counts"]
    print(f"\n== {summary['campaign']['name']}: {c['recorded']}/{c['expected']} runs; {c['ok']} completed, "
          f"{c['diverged']} diverged, {c['error']} errors")
    nonfinite = sum("finite" in (r["error_message"] or "") and r["error_type"] == "ControlLimitError" for r in runs)
    print(f"non-finite commands stopped before the plant: {nonfinite}; runs exceeding an actuator limit: "
          f"{c['limit_violations']}")
    unsolved = sum(int(r.get("e.not_solved") or 0) for r in runs)
    covered = sum(int((r.get("e.fallback_shifted") or 0) + (r.get("e.fallback_hold") or 0)) for r in runs)
    print(f"unsolved QPs: {unsolved} steps in {c['runs_with_unsolved_qp']} runs; steps flown on a fallback "
          f"(the shifted plan or the held command, never an unsolved QP's output): {covered}")
    for g in summary["groups"]:
        print(f"  {g['controller']:<4s} on {Path(g['plant']).stem:<24s} meets spec "
              f"{100 * g['meets_spec_fraction']:5.1f} % of {g['runs']}; diverged {g['diverged']}, errors {g['errors']}")
    for ctrl, rows in summary["worst"].items():
        w = rows[0]
        print(f"  worst {ctrl}: {w['case_id']} ({w['status']}, {w['why']}): {w['rerun']}")
    for ctrl, a in summary["screen"].items():
        print(f"  screen ({ctrl}): flagged {a['diverged_flagged']} of {a['diverged']} diverged runs; "
              f"{a['table']['unstable']['runs']} runs screened unstable")
    if summary["errors"]:
        print(f"  errors: {summary['errors']}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=None, help="samples per scenario (default: the files')")
    ap.add_argument("--duration", type=float, default=None, help="override the run length [s] (a smoke run)")
    ap.add_argument("--workers", type=int, default=None, help="LocalCluster workers (default: one per core)")
    ap.add_argument("--scheduler", default=None, help="a Dask scheduler address instead of a LocalCluster")
    ap.add_argument("--out", type=Path, default=Path("reports/campaigns"))
    ap.add_argument("--resume", action="store_true")
    ap.add_argument("--campaigns", default=",".join(cp.BUNDLED_CAMPAIGNS),
                    help="comma-separated bundled campaigns (default: all)")
    args = ap.parse_args()
    names = args.campaigns.split(",")
    unknown = sorted(set(names) - set(cp.BUNDLED_CAMPAIGNS))
    if unknown:
        ap.error(f"--campaigns: unknown {unknown}; expected among {list(cp.BUNDLED_CAMPAIGNS)}")
    for name in names:
        c = cp.load_campaign(name)
        if args.samples:
            c = dataclasses.replace(c, samples=args.samples)
        if args.duration:
            c = dataclasses.replace(c, duration=args.duration)
        out = args.out / name
        with cp.DaskExecutor(args.workers, args.scheduler) as ex:
            r = cp.run_campaign(c, out, ex, resume=args.resume)
        print(f"{name}: {r.ran} runs in {r.wall_s / 60:.1f} min on {r.executor}")
        summary, _ = cp.write_campaign_report(out)
        _print(summary, cp.store.records(cp.read_results(out)[1]))


if __name__ == "__main__":
    main()
