"""Write a synthetic dive series for identification: a parameter file's vehicle (default:
the bundled R1 with known perturbed coefficients) flown through two glide legs, sampled,
with seeded sensor noise; a TOML observation file and its CSV.

    python analyses/synthetic_dive.py [--params FILE] [--out DIR] [--seed 1]
    petrel-ctrl identify DIR/synthetic_dive.toml --free viscous.Z_alpha,viscous.X0,mass.z_w

Without --params the truth is R1 with Z_alpha 8.3 (Table 2: 10), X0 -0.30 (-0.34) and
z_w 0.118 m (0.1229), the values printed at the end, so the fit can be checked against them.
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import numpy as np

from petrel_ctrl import identify, params

TRUTH = {"viscous.Z_alpha": 8.3, "viscous.X0": -0.30, "mass.z_w": 0.118}
SIGMA = {"z": 0.05, "theta_deg": 0.2, "phi_deg": 0.2, "speed": 0.01}


def perturbed_r1() -> params.Vehicle:
    v = params.bundled()
    return dataclasses.replace(v, viscous=dataclasses.replace(v.viscous, Z_alpha=TRUTH["viscous.Z_alpha"],
                                                              X0=TRUTH["viscous.X0"]),
                               mass=dataclasses.replace(v.mass, z_w=TRUTH["mass.z_w"]))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--params", type=Path, default=None, help="the true vehicle (default: perturbed R1)")
    ap.add_argument("--out", type=Path, default=Path("reports/identify/synthetic"))
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--duration", type=float, default=200.0, help="length of the dive [s]")
    args = ap.parse_args()
    truth = params.load(args.params) if args.params else perturbed_r1()
    t = np.arange(0.0, args.duration + 0.5, 1.0)
    u = np.zeros((len(t), 6))
    u[:, 0] = 0.5                                         # m0 [kg]: diving
    u[:, 1] = np.where(t < args.duration / 2, 0.05, 0.02)  # lp [m]: a pitch change halfway
    s = identify.simulate_series(truth, identify.series.steady_start(truth, u[0], depth=10.0), t, u, SIGMA,
                                 seed=args.seed, name="synthetic dive")
    args.out.mkdir(parents=True, exist_ok=True)
    identify.write_series_csv(s, args.out / "synthetic_dive.csv")
    sig = ", ".join(f"{k} = {v}" for k, v in SIGMA.items())
    (args.out / "synthetic_dive.toml").write_text(
        f'name = "synthetic_dive"\ndescription = "A synthetic glide dive, seed {args.seed}."\n\n'
        f'[[series]]\nname = "synthetic dive"\nfile = "synthetic_dive.csv"\nsigma = {{ {sig} }}\n', encoding="utf-8")
    print(f"wrote {args.out / 'synthetic_dive.toml'} and its CSV ({len(t)} samples)")
    if args.params is None:
        print("true values: " + ", ".join(f"{k} = {v}" for k, v in TRUTH.items()))


if __name__ == "__main__":
    main()
