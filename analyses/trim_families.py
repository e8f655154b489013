"""Trim maps across the envelope: controls, pitch and attack angle against speed, glide
angle and turning radius, into reports/trim/ (figures and trim_families.json).

    python analyses/trim_families.py [--params FILE] [--out DIR] [--quick]
"""

from __future__ import annotations

import argparse
from pathlib import Path

from petrel_ctrl import envelope, params, report


def main(argv: list[str] | None = None) -> list[Path]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--params", type=Path, default=None)
    ap.add_argument("--out", type=Path, default=Path("reports/trim"))
    ap.add_argument("--quick", action="store_true", help="a few points per family")
    args = ap.parse_args(argv)
    vehicle = params.load(args.params)
    env = envelope.trim_envelope(vehicle, quick=args.quick)
    for name, f in env.failed.items():
        print(f"family {name!r} has no trim point: {f.reason}")
    written = report.write_trim_report(vehicle, env.families, args.out)
    for p in written:
        print(p)
    return written


if __name__ == "__main__":
    main()
