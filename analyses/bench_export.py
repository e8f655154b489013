"""Benchmark: per-step time of the exported C autopilots (PID and LQI) against the Python
controllers, on the same recorded inputs, in the same run.

Each scenario is flown once in closed loop with each Python controller (every bundled scenario,
and a robust_cruise plant: reading B with its Table 2 coefficients drawn from the
campaign's box, seed 20261225, not a sample the campaign flew); the measurements and
references of every sample are recorded.  Then, on those inputs:

* the **Python** controller replays them (a fresh controller, ``start`` and one
  ``step`` a sample, timed per call with ``perf_counter_ns``);
* the **C** library replays them in a compiled harness (``petrel_start`` and
  ``petrel_step``, timed per call with ``clock_gettime``; built at -O2 against the
  export's static library), which also checks its commands against the Python ones.

It prints median, p99 and max per step for both, the ratio (Python / C), the
footprint from the manifest, and, last, one JSON line.  A benchmark, not a test: the
machine is shared, so read the ratios.

    python analyses/bench_export.py [--quick] [--kinds pid,lqi] [--out DIR]
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

from petrel_ctrl import closed_loop, kinds, params
from petrel_ctrl.campaign.spec import box_parameters, load_campaign, perturbed_plant
from petrel_ctrl.export import export_controller, read_manifest, toolchain
from petrel_ctrl.scenario import load_scenario

SCENARIOS = ("cruise_depth_step", "cruise_heading_step", "cruise_depth_heading", "cruise_speed_step",
             "cruise_infeasible_bounds", "glide_sawtooth", "glide_sawtooth_current")
_FIELDS = ("z", "phi", "theta", "psi", "u", "q", "r")

HARNESS = r"""
#define _POSIX_C_SOURCE 199309L
#include "petrel_autopilot.h"
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
/* input: n, u0[6], then n records of t, meas[7], act[6], refs[3], u_py[6] (doubles) */
int main(int argc, char **argv) {
    FILE *f = fopen(argv[1], "rb"), *o = fopen(argv[2], "wb");
    double n_d, u0[6], rec[23], u[6], worst = 0.0;
    long n, k; int i;
    static petrel_controller c;
    petrel_measurement m; petrel_references r;
    struct timespec a, b;
    (void)argc;
    if (!f || !o || fread(&n_d, 8, 1, f) != 1 || fread(u0, 8, 6, f) != 6) return 2;
    n = (long)n_d;
    if (petrel_init(&c, &PETREL_DESIGN)) return 3;
    for (k = 0; k <= n; k++) {
        if (fread(rec, 8, 23, f) != 23) return 4;
        m.z = rec[1]; m.phi = rec[2]; m.theta = rec[3]; m.psi = rec[4]; m.u = rec[5]; m.q = rec[6]; m.r = rec[7];
        for (i = 0; i < 6; i++) m.act[i] = rec[8 + i];
        r.depth = rec[14]; r.heading = rec[15]; r.speed = rec[16];
        if (k == 0) { if (petrel_start(&c, &m, &r, u0)) return 5; continue; }
        clock_gettime(CLOCK_MONOTONIC, &a);
        if (petrel_step(&c, rec[0], &m, &r, u)) return 6;
        clock_gettime(CLOCK_MONOTONIC, &b);
        {
            double ns = (double)(b.tv_sec - a.tv_sec) * 1e9 + (double)(b.tv_nsec - a.tv_nsec);
            fwrite(&ns, 8, 1, o);
        }
        for (i = 0; i < 6; i++) { double d = u[i] - rec[17 + i]; if (d < 0) d = -d; if (d > worst) worst = d; }
    }
    printf("%.17g\n", worst);
    return 0;
}
"""


class _Recorder:
    """The Python controller in the loop, its inputs recorded sample by sample."""

    def __init__(self, ctrl):
        self.ctrl, self.mode, self.name, self.rows, self.u0 = ctrl, ctrl.mode, ctrl.name, [], None

    def _row(self, t, meas, refs, u):
        return [t, *(getattr(meas, f) for f in _FIELDS), *meas.act, refs.depth, refs.heading, refs.speed, *u]

    def start(self, meas, refs, u0):
        self.u0 = np.array(u0, dtype=float)
        self.ctrl.start(meas, refs, u0)
        self.rows.append(self._row(0.0, meas, refs, np.zeros(6)))

    def step(self, t, meas, refs):
        u = self.ctrl.step(t, meas, refs)
        self.rows.append(self._row(t, meas, refs, u))
        return u

    @property
    def events(self):
        return self.ctrl.events


def _nan0(x):
    return 0.0 if isinstance(x, float) and math.isnan(x) else x


def _replay_python(build, rows, u0):
    from petrel_ctrl.control.interface import Measurement, References

    ctrl = build()
    inputs = [(r[0], Measurement(*r[1:8], act=np.array(r[8:14])), References(*r[14:17])) for r in rows]
    ctrl.start(inputs[0][1], inputs[0][2], u0)
    ns = []
    for t, m, ref in inputs[1:]:
        a = time.perf_counter_ns()
        ctrl.step(t, m, ref)
        ns.append(time.perf_counter_ns() - a)
    return np.array(ns, dtype=float)


def _replay_c(folder: Path, harness: Path, rows, u0, work: Path):
    data = np.array([[_nan0(x) for x in r] for r in rows], dtype=float)
    inp, out = work / "in.bin", work / "out.bin"
    np.concatenate([[len(rows) - 1], u0, data.ravel()]).astype("<f8").tofile(inp)
    p = subprocess.run([str(harness), str(inp), str(out)], capture_output=True, text=True, check=True)
    return np.fromfile(out, dtype="<f8"), float(p.stdout)


def _robust_plant():
    camp = load_campaign("robust_cruise")
    b = params.bundled("petrel_turn_calibrated")
    q = np.random.default_rng(20261225).uniform(0, 1, len(camp.uncertain))
    return perturbed_plant(b, box_parameters(camp.uncertain, b, q))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="two scenarios, 60 s each")
    ap.add_argument("--kinds", default="pid,lqi", help="comma-separated, from pid and lqi")
    ap.add_argument("--out", type=Path, default=None, help="keep the exports here (default: a temporary folder)")
    args = ap.parse_args()
    kinds_asked = tuple(args.kinds.split(","))
    if not kinds_asked or not set(kinds_asked) <= {"pid", "lqi"}:
        ap.error(f"--kinds {args.kinds!r}: expected a comma-separated subset of pid,lqi")
    for kind in kinds_asked:
        _bench(kind, args)


def _bench(kind: str, args: argparse.Namespace) -> None:
    tools = toolchain()
    r1 = params.bundled("petrel")
    cases = [(n, r1) for n in SCENARIOS] + [("cruise_depth_heading", _robust_plant())]
    if args.quick:
        cases = [("cruise_depth_step", r1), ("glide_sawtooth", r1)]
    root = (args.out or Path(tempfile.mkdtemp(prefix="bench_export_"))) / kind
    results, t_py, t_c, worst = [], [], [], 0.0
    for i, (name, plant) in enumerate(cases):
        sc = load_scenario(name)
        label = name + (" (robust_cruise plant)" if plant is not r1 else "")
        build = lambda: kinds.get(kind).build(r1, sc)  # noqa: E731
        folder = root / f"{i}_{name}"
        export_controller(build(), folder, {"benchmark": label})
        harness = folder / "build" / "bench_harness"
        (folder / "build" / "bench_harness.c").write_text(HARNESS)
        subprocess.run([tools["C compiler"], "-O2", "-std=c99", "-I", str(folder / "include"),
                        str(folder / "build" / "bench_harness.c"), str(folder / "build" / "libpetrel_autopilot.a"),
                        "-lm", "-o", str(harness)], check=True)
        rec = _Recorder(build())
        closed_loop.run(plant, sc, rec, duration=60.0 if args.quick else None)
        py = _replay_python(build, rec.rows, rec.u0)
        c, diff = _replay_c(folder, harness, rec.rows, rec.u0, folder / "build")
        worst = max(worst, diff)
        t_py.append(py)
        t_c.append(c)
        results.append({"case": label, "steps": len(c), "python_median_us": float(np.median(py)) / 1e3,
                        "c_median_us": float(np.median(c)) / 1e3, "max_abs_command_difference": diff})
        print(f"{label:45s} {len(c):6d} steps  Python median {np.median(py) / 1e3:7.2f} us   "
              f"C median {np.median(c) / 1e3:6.3f} us   |u_C - u_Py| max {diff:.1e}")
    py, c = np.concatenate(t_py) / 1e3, np.concatenate(t_c) / 1e3
    stats = lambda x: {"median_us": float(np.median(x)), "p99_us": float(np.percentile(x, 99)), "max_us": float(x.max())}  # noqa: E731
    s_py, s_c = stats(py), stats(c)
    m = read_manifest(root / f"0_{cases[0][0]}")["build"]
    print(f"\n{kind}, all {len(c)} steps:  Python median {s_py['median_us']:.2f} us, p99 {s_py['p99_us']:.2f}, "
          f"max {s_py['max_us']:.1f} | C median {s_c['median_us']:.3f} us, p99 {s_c['p99_us']:.3f}, "
          f"max {s_c['max_us']:.2f}")
    print(f"ratio Python / C: median {s_py['median_us'] / s_c['median_us']:.0f}x, p99 "
          f"{s_py['p99_us'] / s_c['p99_us']:.0f}x")
    print(f"footprint: {m['static_memory_bytes']['controller_state']} B state, "
          f"{m['static_memory_bytes']['design_constants']} B constants, {m['code_bytes']['text']} B text")
    print(json.dumps({"kind": kind, "steps": int(len(c)), "python": s_py, "c": s_c,
                      "ratio_median": s_py["median_us"] / s_c["median_us"], "max_abs_command_difference": worst,
                      "footprint": m, "cases": results}))


if __name__ == "__main__":
    main()
