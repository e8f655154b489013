"""Measure every timing the README quotes, by running its commands as a user does.

    python analyses/readme_timings.py [--only help,sim,report,quick,fast,suite]

Each command runs in a fresh process in a temporary folder (the design cache in a fresh
temporary folder too, so "first" is a first design and "second" reuses it), and the
table gives its wall time and the CPU time of the processes it ran.  Run it on a quiet
machine: the README's figures are what it printed on the 2-core machine, and a loaded
machine shows as a larger wall time against the same CPU time.  The last line is JSON.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CLI = [sys.executable, "-m", "petrel_ctrl"]
SIM = [*CLI, "sim", "glide_sawtooth", "--controller", "pid", "--duration", "600", "--out", "sim"]

#: name -> (what the README says it is, commands run in turn); each command's time is reported
MEASURES: dict[str, tuple[str, list[tuple[str, list[str]]]]] = {
    "help": ("petrel-ctrl --help", [("--help", [*CLI, "--help"])]),
    "sim": ("a glide PID sim of 600 s, its design first made then read from the cache",
            [("first (designs)", SIM), ("second (design cached)", SIM)]),
    "report": ("petrel-ctrl report (the full default report)", [("report", [*CLI, "report", "--out", "r",
                                                                            "--no-progress"])]),
    "quick": ("petrel-ctrl report --quick", [("report --quick", [*CLI, "report", "--quick", "--out", "q",
                                                                  "--no-progress"])]),
    "fast": ('python3 -m pytest -m "not slow" -n 2 -q (the fast subset)',
             [("fast tests", [sys.executable, "-m", "pytest", "-m", "not slow", "-n", "2", "-q", "-p",
                              "no:cacheprovider", str(ROOT / "tests")])]),
    "suite": ("python3 -m pytest -q -n 2 (every test, as CI)",
              [("all tests", [sys.executable, "-m", "pytest", "-n", "2", "-q", "-p", "no:cacheprovider",
                              str(ROOT / "tests")])]),
}


def _run(cmd: list[str], cwd: Path, env: dict[str, str]) -> dict:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    res = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"wall_s": wall, "cpu_s": cpu, "returncode": res.returncode,
            "tail": (res.stdout + res.stderr).strip().splitlines()[-1:] if res.returncode else []}


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", default="help,sim,report,quick,fast",
                    help=f"comma-separated, of {','.join(MEASURES)} (suite, every test, takes ~10 min)")
    args = ap.parse_args(argv)
    names = [n.strip() for n in args.only.split(",") if n.strip()]
    unknown = sorted(set(names) - set(MEASURES))
    if unknown or not names:
        ap.error(f"--only {args.only!r}: expected names among {', '.join(MEASURES)}")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        env = {**os.environ, "PETREL_CTRL_CACHE": str(work / "cache")}
        for name in names:
            what, commands = MEASURES[name]
            shutil.rmtree(work / "cache", ignore_errors=True)
            for label, cmd in commands:
                r = _run(cmd, work, env)
                summary = work / cmd[-2] / "summary.json" if "report" in cmd else None
                if summary is not None and summary.exists():  # where the report's time went
                    r["sections_s"] = json.loads(summary.read_text()).get("section_times_s", {})
                rows.append({"measure": name, "what": what, "step": label, **r})
                state = "" if r["returncode"] == 0 else f"  (exit {r['returncode']}: {' '.join(r['tail'])})"
                print(f"{name:7s} {label:24s} wall {r['wall_s']:7.1f} s   cpu {r['cpu_s']:7.1f} s{state}",
                      flush=True)
                for sec, s in sorted(r.get("sections_s", {}).items(), key=lambda kv: -kv[1]):
                    print(f"          section {sec:30s} {s:7.1f} s ({100 * s / r['wall_s']:.0f} %)")
    out = {"cores": os.cpu_count(), "load_1min": os.getloadavg()[0], "rows": rows}
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
