"""Benchmark: build time of the full default stability report (issue 4 target: under
2 minutes on the 2-core machine), with a baseline measured in the same run, the paper's
4000 s spiral simulated 20 times, so that a loaded machine shows as a larger baseline
rather than a slower report.

    python analyses/bench_report.py [--quick]
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

from petrel_ctrl import params, stability_report
from petrel_ctrl.paper import run_case


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="the --quick report")
    ap.add_argument("--sections", default=None, help="only these sections, comma-separated (a smoke run)")
    args = ap.parse_args(argv)
    sections = None if args.sections is None else stability_report.sections_named(args.sections.split(","))
    v = params.load()
    run_case(v, "4.4")  # warm the integrator cache
    t0 = time.perf_counter()
    for _ in range(20):
        run_case(v, "4.4")
    baseline = time.perf_counter() - t0
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        res = stability_report.build(v, Path(tmp), quick=args.quick, progress=False, sections=sections)
        t_report = time.perf_counter() - t0
    out = {"report_s": t_report, "baseline_s": baseline, "ratio_to_baseline": t_report / baseline,
           "trim_points": res.summary["verdict"]["points"], "failures": len(res.failures),
           "target_s": 120.0}
    print(f"{'quick' if args.quick else 'full default'} report: {t_report:.1f} s for "
          f"{out['trim_points']} trim points ({len(res.failures)} failed sections); "
          f"baseline (20 spirals, same run) {baseline:.2f} s: ratio {t_report / baseline:.1f}; "
          f"target < 120 s")
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
