"""Coverage of identify's 95 % intervals, by simulation: the synthetic dive of
synthetic_dive.py (R1 with known perturbed Z_alpha, X0, z_w) flown under many noise seeds,
each fitted from the bundled R1, and the fraction of intervals holding the truth, per
parameter, on Dask (LocalCluster by default).

    python analyses/identify_coverage.py [--seeds 60] [--first-seed 1000] [--workers 2]
                                         [--scheduler ADDRESS | --serial] [--out FILE.json]

The seeds start at 1000 by default, away from the seed the dive's README example uses.
The last line printed is JSON.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
from synthetic_dive import SIGMA, TRUTH, perturbed_r1

from petrel_ctrl import campaign, params
from petrel_ctrl.identify.coverage import coverage_summary, coverage_trial


def _trial(truth: params.Vehicle, start: params.Vehicle, duration: float, seed: int) -> dict:
    # the vehicles come as arguments (plain data): a Dask worker cannot import this folder
    t = np.arange(0.0, duration + 0.5, 1.0)
    u = np.zeros((len(t), 6))
    u[:, 0] = 0.5                                    # m0 [kg]: diving
    u[:, 1] = np.where(t < duration / 2, 0.05, 0.02)  # lp [m]: a pitch change halfway
    return coverage_trial(truth, start, list(TRUTH), TRUTH, t, u, SIGMA, seed)


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=60, help="how many noise seeds (each one fit, ~12 s)")
    ap.add_argument("--first-seed", type=int, default=1000)
    ap.add_argument("--duration", type=float, default=200.0, help="length of the dive [s]")
    ap.add_argument("--workers", type=int, default=None, help="LocalCluster workers (default: the cores)")
    ap.add_argument("--scheduler", default=None, help="a Dask scheduler's address")
    ap.add_argument("--serial", action="store_true", help="in this process, no Dask")
    ap.add_argument("--out", type=Path, default=None, help="also write the trials and the summary (JSON)")
    args = ap.parse_args(argv)
    if args.seeds < 2:
        ap.error(f"--seeds {args.seeds}: expected at least 2")
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    t0 = time.perf_counter()
    ex = campaign.executor("serial" if args.serial else "dask", args.workers, args.scheduler)
    with ex:
        where = ex.describe()
        trials = sorted(ex.map_unordered(_trial, seeds, perturbed_r1(), params.bundled(), args.duration),
                        key=lambda r: r["seed"])
    s = coverage_summary(trials)
    s["wall_s"] = time.perf_counter() - t0
    s["seeds"] = [seeds.start, seeds.stop - 1]
    print(f"{s['converged']} of {s['trials']} fits converged (seeds {seeds.start}-{seeds.stop - 1}, "
          f"{s['wall_s']:.0f} s on {where}); mean chi2/dof {s.get('chi2_per_dof', float('nan')):.3f}")
    for k, p in s["parameters"].items():
        lo, hi = p["wilson_95"]
        print(f"  {k:18s} 95 % interval holds the truth in {p['covered']}/{s['converged']} "
              f"= {100 * p['fraction']:.0f} % (Wilson 95 %: {100 * lo:.0f}-{100 * hi:.0f} %); "
              f"normalised error mean {p['z_mean']:+.2f}, sd {p['z_std']:.2f} (calibrated: 0, 1)")
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps({"summary": s, "trials": trials}, indent=1))
    print(json.dumps(s))
    return s


if __name__ == "__main__":
    main()
