"""Benchmark the campaign engine: runs per minute on 1 and 2 Dask workers, the engine's
overhead against a plain loop over the same cases, and the time 10^4 runs would take.

Every figure is a ratio against a baseline measured in the same run (the machine is
shared): the engine's overhead against a plain in-process loop of the same task function,
and 2 workers against 1.  The cluster's start-up and each worker's first designs (built
once a worker, amortised over a long campaign) are timed apart.

    python analyses/bench_campaign.py [--samples 8] [--duration 300] [--controllers pid,mpc] [--quick]

``--controllers mpc`` measures the target's own campaign (300 s cruise MPC runs only): its
10^4-run time is then the 2-worker campaign's measured pace, with no extrapolation from a
mix.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import tempfile
import time
from pathlib import Path

from petrel_ctrl import campaign as cp
from petrel_ctrl import kinds
from petrel_ctrl.campaign.runner import fly_case
from petrel_ctrl.campaign.spec import load_vehicle
from petrel_ctrl.campaign.screen import run_and_screen
from petrel_ctrl.export import export_controller
from petrel_ctrl.flight import PLANT_CODE_ENV


def _generated_path(c: cp.Campaign, cases: list) -> dict:
    """The PID runs flown in-process twice: the Python controller on the interpreted plant,
    and the exported C on the compiled plant (each warmed on one run per plant alternative:
    designs and libraries are built once a worker); worker-seconds per run and the largest
    metric difference between the two."""
    pid = [k for k in cases if k.controller == "pid"]
    if not pid:
        return {}
    with tempfile.TemporaryDirectory() as tmp:
        sc = c.scenarios[0].scenario
        export_controller(kinds.get("pid").build(load_vehicle(c.design), sc), Path(tmp) / "pid")
        gen = dataclasses.replace(c, sil=(("pid", str(Path(tmp) / "pid")),))
        out = {}
        for label, camp, code in (("python", c, "interpreted"), ("generated", gen, "compiled")):
            os.environ[PLANT_CODE_ENV] = code
            for k in {k.plant: k for k in pid}.values():
                fly_case(camp, k)
            out[label] = [fly_case(camp, k)[0] for k in pid if k.scenario == 0]
        os.environ.pop(PLANT_CODE_ENV)
    diff = max((abs(a[k] - b[k]) for a, b in zip(out["python"], out["generated"]) for k in a
                if k.startswith("m.") and isinstance(a[k], float) and a[k] == a[k]), default=0.0)
    mean = {k: sum(r["time.wall_s"] for r in v) / len(v) for k, v in out.items()}
    return {"python_s": mean["python"], "generated_s": mean["generated"], "ratio": mean["generated"] / mean["python"],
            "max_metric_difference": diff, "runs": len(out["python"])}


def _campaign(samples: int, duration: float, controllers: tuple[str, ...]) -> cp.Campaign:
    c = cp.load_campaign("robust_cruise")
    return dataclasses.replace(c, samples=samples, duration=duration, controllers=controllers)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=8, help="samples (x 2 controllers) per measurement")
    ap.add_argument("--duration", type=float, default=300.0, help="run length [s]")
    ap.add_argument("--controllers", default="pid,mpc", help="comma-separated, from pid and mpc")
    ap.add_argument("--quick", action="store_true", help="2 samples of 20 s: a smoke test")
    args = ap.parse_args()
    samples, duration = (2, 20.0) if args.quick else (args.samples, args.duration)
    controllers = tuple(args.controllers.split(","))
    if not controllers or not set(controllers) <= {"pid", "mpc"}:
        ap.error(f"--controllers {args.controllers!r}: expected a comma-separated subset of pid,mpc")
    c = _campaign(samples, duration, controllers)
    cases = cp.campaign_cases(c)
    n = len(cases)
    print(f"campaign: robust_cruise, {samples} samples x {len(controllers)} controller(s) = {n} runs of {duration:g} s")

    # a design is built once per scenario and controller (the plants do not change it)
    first_of_each = list({(k.scenario, k.controller): k for k in reversed(cases)}.values())
    for case in first_of_each:
        run_and_screen(c, case)  # warm this process's design caches, as a worker's first runs do
    t0 = time.perf_counter()
    recs = [run_and_screen(c, case) for case in cases]
    t_plain = time.perf_counter() - t0
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        cp.run_campaign(c, Path(tmp) / "serial", cp.SerialExecutor(), progress=False)
        t_serial = time.perf_counter() - t0
        timings = {}
        for workers in (1, 2):
            t0 = time.perf_counter()
            with cp.DaskExecutor(workers=workers) as ex:
                t_start = time.perf_counter() - t0
                # each worker builds its designs once, on its first case (as in a long
                # campaign, where that is amortised): done here on every worker, timed apart
                t1 = time.perf_counter()
                for case in first_of_each:
                    ex.client.run(run_and_screen, c, case)
                t_warm = time.perf_counter() - t1
                t1 = time.perf_counter()
                cp.run_campaign(c, Path(tmp) / f"dask{workers}", ex, progress=False)
                timings[workers] = (t_start, t_warm, time.perf_counter() - t1)
    per = {ctrl: [r["time.wall_s"] for r in recs if r["controller"] == ctrl] for ctrl in controllers}
    print(f"plain loop (baseline)     {t_plain:7.1f} s  {60 * n / t_plain:6.1f} runs/min")
    est = cp.cost_estimate(c)
    # campaign run's cost estimate (each kind's sim_cost_s) against this run's own loop
    print(f"cost estimate             {est.worker_s:7.1f} worker-s  {est.worker_s / t_plain:.2f}x the plain loop "
          "(campaign run refuses above its limit without --accept-cost; > 1 is the safe side)")
    print(f"engine, serial            {t_serial:7.1f} s  overhead {100 * (t_serial / t_plain - 1):+5.1f} % "
          "of the plain loop (target <= 10 %)")
    for w, (ts, tw, tr) in timings.items():
        print(f"Dask, {w} worker{'s' if w > 1 else ' '}          {tr:7.1f} s  {60 * n / tr:6.1f} runs/min "
              f"(cluster start {ts:.1f} s and the workers' first designs {tw:.1f} s not included)")
    speedup = timings[1][2] / timings[2][2]
    print(f"2 workers / 1 worker      {speedup:.2f}x (target >= 1.7x)")
    for ctrl, v in per.items():
        print(f"worker-s per {duration:g} s run, {ctrl}: mean {sum(v) / len(v):.2f} (design cached)")
    scr = {ctrl: [r["time.screen_s"] for r in recs if r["controller"] == ctrl] for ctrl in controllers}
    for ctrl, v in scr.items():
        # the screen's own cost against the run it screens (both measured here)
        print(f"linear screen, {ctrl}: {sum(v) / len(v):.3f} s a sample, "
              f"{sum(v) / sum(per[ctrl]):.2f} of the nonlinear run's time; 10^4 samples on 2 workers "
              f"{1e4 * sum(v) / len(v) / 2 / 60:.1f} min")
    hours_mix = 1e4 * timings[2][2] / n / 3600
    if controllers == ("mpc",):
        # the target's own campaign: its measured 2-worker pace, nothing extrapolated
        hours_mpc = hours_mix
        print(f"10^4 MPC runs on 2 workers, at this campaign's measured pace: {hours_mpc:.2f} h (target < 2 h)")
    elif "mpc" in controllers:
        mpc_mean = sum(per["mpc"]) / len(per["mpc"])
        # an MPC run as measured in the plain loop, at the 2-worker campaign's measured pace
        # against the plain loop on the same runs (the 1-worker speed-up alone would assume a
        # worker runs as fast as the plain loop)
        pace = timings[2][2] / t_plain
        hours_mpc = 1e4 * mpc_mean * pace / 3600
        print(f"10^4 runs on 2 workers at this mix: {hours_mix:.2f} h; "
              f"10^4 MPC-only runs: {hours_mpc:.2f} h (the plain loop's {mpc_mean:.2f} s a run x the 2-worker "
              f"campaign's time over the plain loop's, {pace:.3f}; target < 2 h; --controllers mpc measures it)")
    else:
        hours_mpc = None
        print(f"10^4 runs on 2 workers at this mix: {hours_mix:.2f} h")
    g = _generated_path(c, cases)
    if g:
        print(f"PID run, compiled plant and generated C: {g['generated_s']:.3f} worker-s against the Python path's "
              f"{g['python_s']:.3f} in the same run: {g['ratio']:.2f} of it (target <= 0.33); metrics the same to "
              f"{g['max_metric_difference']:.1e} over {g['runs']} runs")
    print(json.dumps({"runs": n, "engine_overhead": t_serial / t_plain - 1, "speedup_2_workers": speedup,
                      "generated_path": g,
                      "runs_per_min_1": 60 * n / timings[1][2], "runs_per_min_2": 60 * n / timings[2][2],
                      "worker_s_per_run": {k: sum(v) / len(v) for k, v in per.items()},
                      "screen_s_per_sample": {k: sum(v) / len(v) for k, v in scr.items()},
                      "pace_2_workers_over_plain": timings[2][2] / t_plain,
                      "hours_1e4_2_workers": hours_mix, "hours_1e4_mpc_2_workers": hours_mpc}))


if __name__ == "__main__":
    main()
