"""Print the design channels (transfer functions, poles, zeros, DC gain) at one trim point.

    python analyses/design_channels.py cruise --speed 1.5
    python analyses/design_channels.py glide --path-angle-deg -30 --speed 0.4
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from petrel_ctrl import analysis, params, trim


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("kind", choices=["cruise", "glide"])
    ap.add_argument("--speed", type=float, required=True, help="[m/s]")
    ap.add_argument("--path-angle-deg", type=float, default=-30.0, help="glide only [deg]")
    ap.add_argument("--params", default=None)
    args = ap.parse_args(argv)
    v = params.load(args.params)
    if args.kind == "cruise":
        tp = trim.trim_cruise(v, args.speed)
    else:
        tp = trim.trim_glide(v, math.radians(args.path_angle_deg), args.speed)
    print(f"{tp.kind} trim {tp.spec} (SI units, radians)")
    for ch in analysis.channels(tp, args.kind):
        dc = "integrator" if ch.dc_gain is None else f"{ch.dc_gain:.4g}"
        print(f"\n{ch.name}: DC gain {dc}")
        print(f"  poles {np.array2string(ch.poles, precision=4)}")
        print(f"  zeros {np.array2string(ch.zeros, precision=4)}")
        print(f"  G(s) = {ch.tf}".replace("\n", "\n  "))


if __name__ == "__main__":
    main()
