"""Behaviour snapshot: every bundled scenario's closed-loop metrics (PID and MPC) and the
quick stability report's summary, as one JSON file; and a comparison of two snapshots.

A refactor that should not change behaviour is checked by a snapshot before and one after:

    python analyses/behaviour_snapshot.py --out before.json
    ... refactor ...
    python analyses/behaviour_snapshot.py --out after.json --compare before.json

The comparison prints every number that moved by more than ``--rtol`` (default 1e-6,
relative, with 1e-9 absolute) and exits 1 if any did.  Wall and solve times are left out
(they are the machine's, not the code's).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
from pathlib import Path

from petrel_ctrl import autopilots, closed_loop, params, report, stability_report
from petrel_ctrl.scenario import BUNDLED_SCENARIOS, load_scenario

_MACHINE = ("wall_time_s", "median_solve_ms", "max_solve_ms", "build_time_s", "non_solved_log", "section_times_s")


def _strip(d):
    if isinstance(d, dict):
        return {k: _strip(v) for k, v in d.items() if k not in _MACHINE}
    if isinstance(d, list):
        return [_strip(v) for v in d]
    return d


def snapshot(duration: float | None = None, scenarios=BUNDLED_SCENARIOS, sections=None) -> dict:
    """The metrics of ``scenarios`` (PID and MPC) and the quick report's summary (only
    ``sections`` of it, if given)."""
    v = params.load()
    out: dict = {"scenarios": {}}
    for name in scenarios:
        sc = load_scenario(name)
        for c in ("pid", "mpc"):
            ctrl = autopilots.pid_autopilot(v, sc) if c == "pid" else autopilots.mpc_autopilot(v, sc)
            res = closed_loop.run(v, sc, ctrl, duration=duration)
            out["scenarios"][f"{name}/{c}"] = _strip(report.closed_loop_summary(res))
    with tempfile.TemporaryDirectory() as tmp:
        rep = stability_report.build(v, Path(tmp), quick=True, progress=False, sections=sections)
        out["report"] = _strip(report.jsonable(rep.summary))
    return out


def compare(a, b, rtol: float, path: str = "") -> list[str]:
    """Paths where two snapshots differ beyond rtol (numbers) or at all (the rest)."""
    if isinstance(a, dict) and isinstance(b, dict):
        diffs = [f"{path}/{k}: only in one" for k in sorted(set(a) ^ set(b))]
        for k in sorted(set(a) & set(b)):
            diffs += compare(a[k], b[k], rtol, f"{path}/{k}")
        return diffs
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [f"{path}: {len(a)} against {len(b)} items"]
        return [d for i, (x, y) in enumerate(zip(a, b)) for d in compare(x, y, rtol, f"{path}[{i}]")]
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        if math.isclose(a, b, rel_tol=rtol, abs_tol=1e-9):
            return []
        return [f"{path}: {a!r} -> {b!r}"]
    return [] if a == b else [f"{path}: {a!r} -> {b!r}"]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--compare", type=Path, default=None, help="an earlier snapshot to compare with")
    ap.add_argument("--rtol", type=float, default=1e-6)
    ap.add_argument("--duration", type=float, default=None, help="shorten every run [s] (a quick look)")
    ap.add_argument("--scenarios", default=",".join(BUNDLED_SCENARIOS),
                    help="comma-separated bundled scenarios (default: all)")
    ap.add_argument("--sections", default=None, help="comma-separated report sections (default: all)")
    args = ap.parse_args(argv)
    names = [s.strip() for s in args.scenarios.split(",") if s.strip()]
    unknown = sorted(set(names) - set(BUNDLED_SCENARIOS))
    if unknown:
        ap.error(f"--scenarios: {', '.join(unknown)} not bundled; expected some of {', '.join(BUNDLED_SCENARIOS)}")
    sections = None if args.sections is None else stability_report.sections_named(args.sections.split(","))
    snap = snapshot(args.duration, names, sections)
    args.out.write_text(json.dumps(snap, indent=1) + "\n")
    print(f"wrote {args.out}")
    if args.compare is None:
        return 0
    diffs = compare(json.loads(args.compare.read_text()), snap, args.rtol)
    for d in diffs:
        print(d)
    print(f"{len(diffs)} differences beyond rtol {args.rtol:g}")
    return 1 if diffs else 0


if __name__ == "__main__":
    sys.exit(main())
