"""The ``petrel-ctrl`` command line (the only code that touches argv, paths and cwd)."""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import click
import numpy as np

from . import paper, params, report, stability_report
from . import linearize as lin
from . import trim as trim_mod
from .errors import PetrelError
from .signals import CONTROL_NAMES, CONTROL_UNITS, STATE_NAMES, STATE_UNITS

__all__ = ["main"]

_PARAMS_HELP = "Parameter file (TOML, layout of the bundled petrel.toml). Default: the bundled PETREL set."


def _load(params_file: Path | None) -> params.Vehicle:
    return params.load(params_file)


class _Group(click.Group):
    """Turn petrel-ctrl's own errors into a one-line message and exit status 2."""

    def invoke(self, ctx: click.Context) -> object:
        try:
            return super().invoke(ctx)
        except PetrelError as exc:
            click.echo(f"petrel-ctrl: error: {exc}", err=True)
            sys.exit(2)


@click.group(cls=_Group)
@click.version_option(package_name="petrel-ctrl")
def main() -> None:
    """Control-design and linear-analysis workbench for the PETREL underwater glider."""


@main.command("paper")
@click.option("--params", "params_file", type=click.Path(path_type=Path), help=_PARAMS_HELP)
@click.option("--out", "out_dir", type=click.Path(path_type=Path), default=Path("reports/paper"),
              show_default=True, help="Folder for figures and the validation table.")
@click.option("--json", "as_json", is_flag=True, help="Print the validation list as JSON on stdout.")
def paper_cmd(params_file: Path | None, out_dir: Path, as_json: bool) -> None:
    """Reproduce the paper's section-4 simulations and write the validation table."""
    vehicle = _load(params_file)
    results = paper.run_all(vehicle)
    rows = paper.validation_table(vehicle, results)
    written = report.write_paper_report(vehicle, results, rows, out_dir)
    if as_json:
        click.echo(json.dumps([r.to_dict() for r in rows], indent=2))
        return
    click.echo(paper.validation_markdown(vehicle, rows))
    click.echo(f"wrote {len(written)} files to {out_dir}/", err=True)


@main.command("report")
@click.option("--params", "params_file", type=click.Path(path_type=Path), help=_PARAMS_HELP)
@click.option("--out", "out_dir", type=click.Path(path_type=Path), default=Path("reports/stability"),
              show_default=True, help="Folder for index.html, summary.json and the figures.")
@click.option("--quick", is_flag=True, help="Short families and fewer steps: a first look, and the tests.")
@click.option("--no-progress", is_flag=True, help="No progress bar on stderr.")
def report_cmd(params_file: Path | None, out_dir: Path, quick: bool, no_progress: bool) -> None:
    """Trim across the envelope, linearise, analyse and write the stability report."""
    vehicle = _load(params_file)
    res = stability_report.build(vehicle, out_dir, quick=quick, progress=not no_progress)
    click.echo(res.summary.get("verdict", {}).get("text", "no verdict (see failures)"))
    click.echo(f"report: {out_dir / 'index.html'} ({len(res.written)} files, "
               f"{res.summary['build_time_s']:.1f} s)")
    if res.failures:
        for f in res.failures:
            click.echo(f"petrel-ctrl: error: section '{f['section']}' failed: {f['error']}", err=True)
        sys.exit(1)


# --- trim and linearize ------------------------------------------------------------------

_F = click.FLOAT
# kind -> list of (option, keyword, type, help); angles on the command line are in the
# unit their name says (deg) or radians like the controls of Table 3.
_TRIM_OPTIONS: dict[str, list[tuple[str, str, Any, str]]] = {
    "cruise": [
        ("--speed", "speed", _F, "Cruise speed [m/s]."),
        ("--n", "n", _F, "Propeller speed [rev/s] (instead of --speed)."),
        ("--m0", "m0", _F, "Net ballast [kg] (default 0, neutral)."),
    ],
    "glide": [
        ("--path-angle-deg", "path_angle_deg", _F, "Glide-path angle [deg]; dive negative. Required."),
        ("--speed", "speed", _F, "Glide speed [m/s]."),
        ("--m0", "m0", _F, "Net buoyancy magnitude [kg] (instead of --speed)."),
    ],
    "turn": [
        ("--n", "n", _F, "Propeller speed [rev/s]. Required."),
        ("--delta-v", "delta_v", _F, "Vertical rudder [rad]."),
        ("--radius", "radius", _F, "Signed turning radius [m], + starboard (instead of --delta-v)."),
    ],
    "spiral": [
        ("--m0", "m0", _F, "Net ballast [kg]. Required."),
        ("--lp", "lp", _F, "Pitch-battery shift [m]. Required."),
        ("--gamma-r", "gamma_r", _F, "Roll-mass angle [rad]."),
        ("--radius", "radius", _F, "Signed turning radius [m] (instead of --gamma-r)."),
    ],
    "equilibrium": [
        (f"--{n.replace('_', '-')}", n, _F, f"{n} [{u}] (default 0).")
        for n, u in zip(CONTROL_NAMES, CONTROL_UNITS)
    ],
}
_HELP = {
    "cruise": "Level straight cruise at a speed or propeller speed.",
    "glide": "Straight steady glide at a path angle, for a speed or a net buoyancy.",
    "turn": "Level thrust-mode turn for a rudder angle or a radius.",
    "spiral": "Steady glide spiral for a roll-mass angle or a radius.",
    "equilibrium": "The steady motion that given controls settle to.",
}


def _solve_from_cli(vehicle: params.Vehicle, kind: str, opts: dict[str, Any]) -> trim_mod.TrimPoint:
    spec = {k: v for k, v in opts.items() if v is not None}
    if "path_angle_deg" in spec:
        spec["path_angle"] = math.radians(spec.pop("path_angle_deg"))
    return trim_mod.solve(vehicle, kind, **spec)


_EIG_DROP = ("x", "y", "z", "psi")


def _trim_json(tp: trim_mod.TrimPoint) -> dict[str, Any]:
    ev = np.linalg.eigvals(lin.linearize(tp, drop=_EIG_DROP).A)
    ev = ev[np.lexsort((ev.imag, ev.real))]
    d = report.trim_point_dict(tp)
    d["iterations"] = tp.iterations
    d["eigenvalues"] = [[float(e.real), float(e.imag)] for e in ev]
    return d


def _trim_table(d: dict[str, Any]) -> str:
    deg = {"rad": "deg", "rad/s": "deg/s"}

    def show(v: float | None, unit: str) -> str:
        if v is None:
            return f"{'inf':>12s} {unit}"
        v = 0.0 if abs(v) < 1e-12 else v  # round-off of a symmetric trim
        return f"{math.degrees(v):12.5g} {deg[unit]}" if unit in deg else f"{v:12.6g} {unit}"

    spec = ", ".join(f"{k}={v:.6g}" for k, v in d["spec"].items())
    lines = [f"{d['kind']} trim ({spec}): residual {d['residual']:.1e}, "
             f"{d['iterations']} iterations, active limits: {', '.join(d['active_limits']) or 'none'}",
             "", "state"]
    lines += [f"  {n:8s}{show(d['x'][n], u)}" for n, u in zip(STATE_NAMES, STATE_UNITS)]
    lines += ["controls"] + [f"  {n:8s}{show(d['u'][n], u)}" for n, u in zip(CONTROL_NAMES, CONTROL_UNITS)]
    o = d["outputs"]
    lines += ["motion",
              f"  speed   {o['speed']:12.6g} m/s",
              f"  alpha   {show(o['alpha'], 'rad')}",
              f"  beta    {show(o['beta'], 'rad')}",
              f"  path    {show(o['path_angle'], 'rad')}  (+ climb)",
              f"  turn    {show(d['psi_dot'], 'rad/s')}",
              f"  radius  {show(o['radius'], 'm')}",
              "eigenvalues of the linearisation (x, y, z, psi dropped) [1/s]"]
    for re, im in d["eigenvalues"]:
        if im < 0:
            continue
        wn = math.hypot(re, im)
        zeta = -re / wn if wn > 0 else float("nan")
        osc = f"  wn {wn:.4g} rad/s, zeta {zeta:.3f}" if im > 0 else ""
        lines.append(f"  {re:10.4g} {'+-' if im > 0 else '  '}{abs(im):8.4g}j{osc}")
    return "\n".join(lines)


def _add_options(func: Callable, kind: str) -> Callable:
    for opt, kw, typ, hlp in reversed(_TRIM_OPTIONS[kind]):
        func = click.option(opt, kw, type=typ, default=None, help=hlp)(func)
    return func


@main.group("trim")
def trim_group() -> None:
    """Solve for a steady motion (SI units; angles in rad unless the option says deg)."""


@main.group("linearize")
def linearize_group() -> None:
    """Linearise at a trim point and write A, B, C, D with names (.npz or .mat)."""


def _make_trim_command(kind: str) -> None:
    def cmd(params_file: Path | None, as_json: bool, **opts: Any) -> None:
        tp = _solve_from_cli(_load(params_file), kind, opts)
        d = _trim_json(tp)
        click.echo(json.dumps(report._jsonable(d), indent=2) if as_json else _trim_table(d))

    cmd = click.option("--json", "as_json", is_flag=True, help="Print one JSON object (SI, radians).")(cmd)
    cmd = click.option("--params", "params_file", type=click.Path(path_type=Path), help=_PARAMS_HELP)(cmd)
    trim_group.command(kind, help=_HELP[kind])(_add_options(cmd, kind))


def _make_linearize_command(kind: str) -> None:
    def cmd(params_file: Path | None, out: Path, dt: float | None, actuators: bool,
            drop: str, **opts: Any) -> None:
        tp = _solve_from_cli(_load(params_file), kind, opts)
        names = tuple(s for s in drop.split(",") if s)
        try:
            sys_ = lin.linearize(tp, drop=names, actuators=actuators, dt=dt)
        except ValueError as exc:
            raise click.BadParameter(str(exc)) from None
        data = {
            "A": sys_.A, "B": sys_.B, "C": sys_.C, "D": sys_.D,
            "state_names": np.array(sys_.state_labels), "input_names": np.array(sys_.input_labels),
            "output_names": np.array(sys_.output_labels),
            "x_trim": tp.x, "u_trim": tp.u, "dt": 0.0 if dt is None else dt,
        }
        out.parent.mkdir(parents=True, exist_ok=True)
        if out.suffix == ".mat":
            import scipy.io

            scipy.io.savemat(out, data)
        elif out.suffix == ".npz":
            np.savez(out, **data)
        else:
            raise click.BadParameter(f"--out {out}: expected a .npz or .mat file name")
        click.echo(f"wrote {sys_.nstates}-state, {sys_.ninputs}-input, {sys_.noutputs}-output "
                   f"{'discrete (dt=%g s)' % dt if dt else 'continuous'} model to {out}")

    cmd = click.option("--drop", default="x,y", show_default=True,
                       help="Comma-separated ignorable states to leave out (x, y, psi, z).")(cmd)
    cmd = click.option("--actuators", is_flag=True, help="Include the first-order actuator states.")(cmd)
    cmd = click.option("--dt", type=click.FloatRange(min=0, min_open=True), default=None,
                       help="Sample time [s] for a zero-order-hold discrete model.")(cmd)
    cmd = click.option("--out", type=click.Path(path_type=Path), required=True,
                       help="Output file, .npz or .mat.")(cmd)
    cmd = click.option("--params", "params_file", type=click.Path(path_type=Path), help=_PARAMS_HELP)(cmd)
    linearize_group.command(kind, help=_HELP[kind])(_add_options(cmd, kind))


for _kind in trim_mod.KINDS:
    _make_trim_command(_kind)
    _make_linearize_command(_kind)


if __name__ == "__main__":  # pragma: no cover
    main()
