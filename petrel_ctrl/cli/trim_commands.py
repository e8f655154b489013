"""``petrel-ctrl trim KIND`` and ``petrel-ctrl linearize KIND``: one command per trim kind,
its options from the kind's spec."""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import click
import numpy as np

from .. import params
from .. import trim as trim_mod
from ..errors import InputError, TrimError
from ..signals import CONTROL_NAMES, CONTROL_UNITS, STATE_NAMES, STATE_UNITS
from .app import _FORCE_HELP, _PARAMS_HELP, _g, _load, _out_file, main

__all__ = []


# --- trim and linearize ------------------------------------------------------------------

_F = click.FLOAT
_ANGLE_KEYS = ("path_angle", "gamma_r", "delta_h", "delta_v")
_REQUIRED = {"cruise": (), "glide": ("path_angle",), "turn": ("n",), "spiral": ("m0", "lp"), "equilibrium": ()}
# kind -> list of (option, keyword, type, help); every angle on the command line is in
# degrees, with -deg in its name (the Python API is in radians).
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
        ("--delta-v-deg", "delta_v_deg", _F, "Vertical rudder [deg]."),
        ("--radius", "radius", _F, "Signed turning radius [m], + starboard (instead of --delta-v-deg)."),
    ],
    "spiral": [
        ("--m0", "m0", _F, "Net ballast [kg]. Required."),
        ("--lp", "lp", _F, "Pitch-battery shift [m]. Required."),
        ("--gamma-r-deg", "gamma_r_deg", _F, "Roll-mass angle [deg]."),
        ("--radius", "radius", _F, "Signed turning radius [m] (instead of --gamma-r-deg)."),
    ],
    "equilibrium": [
        (f"--{n.replace('_', '-')}-deg", f"{n}_deg", _F, f"{n} [deg] (default 0).") if u == "rad" else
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
    spec = {}
    for k, v in opts.items():
        if v is None:
            continue
        if not math.isfinite(v):
            raise click.BadParameter(f"{v!r}: expected a finite number", param_hint=f"--{k.replace('_', '-')}")
        if k.endswith("_deg"):
            spec[k[: -len("_deg")]] = math.radians(v)
        else:
            spec[k] = v
    for need in _REQUIRED[kind]:
        if need not in spec:
            raise click.UsageError(f"trim {kind} needs --{need.replace('_', '-')}"
                                   f"{'-deg' if need in _ANGLE_KEYS else ''}")
    try:
        return trim_mod.solve(vehicle, kind, **spec)
    except TrimError as exc:
        from .. import envelope

        why = envelope.explain_trim_failure(vehicle, kind, spec)
        if why is None:
            raise
        raise TrimError(f"{kind} trim: no equilibrium: {why}", details=str(exc)) from None


_EIG_DROP = ("x", "y", "z", "psi")


def _trim_json(tp: trim_mod.TrimPoint) -> dict[str, Any]:
    from .. import report
    from ..analysis import modes

    d = report.trim_point_dict(tp)
    d["iterations"] = tp.iterations
    d["modes"] = [{"label": m.label, "re": m.eigenvalue.real, "im": m.eigenvalue.imag, "wn_radps": m.wn,
                   "zeta": m.zeta} for m in modes(tp)]
    d["eigenvalues"] = [[float(e.real), float(e.imag)] for e in tp.eigenvalues]
    return d


def _trim_table(d: dict[str, Any]) -> str:
    deg = {"rad": "deg", "rad/s": "deg/s"}

    def show(v: float | None, unit: str) -> str:
        if v is None:
            return f"{'inf':>12s} {unit}"
        return f"{_g(math.degrees(v)):>12s} {deg[unit]}" if unit in deg else f"{_g(v, 6):>12s} {unit}"

    spec = ", ".join(f"{k} = {_g(math.degrees(v), 4)} deg" if k in _ANGLE_KEYS else f"{k} = {_g(v, 6)}"
                     for k, v in d["spec"].items())
    lines = [f"{d['kind']} trim ({spec}): residual {d['residual']:.1e}, "
             f"{d['iterations']} iterations, active limits: {', '.join(d['active_limits']) or 'none'}",
             "", "state"]
    lines += [f"  {n:8s}{show(d['x'][n], u)}" for n, u in zip(STATE_NAMES, STATE_UNITS)]
    lines += ["controls"] + [f"  {n:8s}{show(d['u'][n], u)}" for n, u in zip(CONTROL_NAMES, CONTROL_UNITS)]
    o = d["outputs"]
    lines += ["motion",
              f"  speed   {_g(o['speed'], 6):>12s} m/s",
              f"  alpha   {show(o['alpha'], 'rad')}",
              f"  beta    {show(o['beta'], 'rad')}",
              f"  path    {show(o['path_angle'], 'rad')}  (+ climb)",
              f"  turn    {show(d['psi_dot'], 'rad/s')}",
              f"  radius  {show(o['radius'], 'm')}",
              "modes of the linearisation (x, y, z, psi dropped)",
              f"  {'eigenvalue [1/s]':>24s}  {'wn [rad/s]':>10s}  {'zeta':>6s}  mode"]
    for m in d["modes"]:
        ev = f"{_g(m['re'], 4)} +- {_g(m['im'], 4)}j" if m["im"] > 0 else _g(m["re"], 4)
        lines.append(f"  {ev:>24s}  {_g(m['wn_radps'], 4):>10s}  {m['zeta']:6.3f}  {m['label']}")
    return "\n".join(lines)


def _add_options(func: Callable, kind: str) -> Callable:
    for opt, kw, typ, hlp in reversed(_TRIM_OPTIONS[kind]):
        func = click.option(opt, kw, type=typ, default=None, help=hlp)(func)
    return func


@main.group("trim")
def trim_group() -> None:
    """Solve for a steady motion (SI units, angles in degrees; --json: SI and radians)."""


@main.group("linearize")
def linearize_group() -> None:
    """Linearise at a trim point and write A, B, C, D with names (.npz or .mat)."""


def _make_trim_command(kind: str) -> None:
    def cmd(params_file: Path | None, as_json: bool, **opts: Any) -> None:
        from .. import report

        tp = _solve_from_cli(_load(params_file), kind, opts)
        d = _trim_json(tp)
        click.echo(json.dumps(report.jsonable(d), indent=2) if as_json else _trim_table(d))

    cmd = click.option("--json", "as_json", is_flag=True, help="Print one JSON object (SI, radians).")(cmd)
    cmd = click.option("--params", "params_file", type=click.Path(path_type=Path), help=_PARAMS_HELP)(cmd)
    trim_group.command(kind, help=_HELP[kind])(_add_options(cmd, kind))


def _make_linearize_command(kind: str) -> None:
    def cmd(params_file: Path | None, out: Path, force: bool, dt: float | None, actuators: bool,
            drop: str, **opts: Any) -> None:
        from .. import linearization as lin

        _out_file(out, (".npz", ".mat"), {"--params": params_file}, force)
        tp = _solve_from_cli(_load(params_file), kind, opts)
        names = tuple(s for s in drop.split(",") if s)
        try:
            sys_ = lin.linearize(tp, drop=names, actuators=actuators, dt=dt)
        except InputError as exc:
            raise click.BadParameter(str(exc)) from None
        states, inputs = list(sys_.state_labels), list(sys_.input_labels)
        trim_of = {**tp.x_named, **{f"{n}_actual": v for n, v in tp.u_named.items()}}
        # names as cell arrays of strings in MATLAB (object arrays), unpadded
        text = (lambda xs: np.array(list(xs), dtype=object)) if out.suffix == ".mat" else np.array
        data = {
            "A": sys_.A, "B": sys_.B, "C": sys_.C, "D": sys_.D,
            "state_names": text(states), "input_names": text(inputs), "output_names": text(sys_.output_labels),
            # the operating point of the kept states and inputs (deviation variables are about it)
            "x_trim": np.array([trim_of[n] for n in states]), "u_trim": np.array([tp.u_named[n] for n in inputs]),
            "dt": 0.0 if dt is None else dt,
        }
        if out.suffix == ".mat":
            import scipy.io

            scipy.io.savemat(out, data)
        else:
            np.savez(out, **data)
        click.echo(f"wrote {sys_.nstates}-state, {sys_.ninputs}-input, {sys_.noutputs}-output "
                   f"{'discrete (dt=%g s)' % dt if dt else 'continuous'} model to {out}")

    cmd = click.option("--drop", default="x,y", show_default=True,
                       help="Comma-separated ignorable states to leave out (x, y, psi, z).")(cmd)
    cmd = click.option("--actuators", is_flag=True, help="Include the first-order actuator states.")(cmd)
    cmd = click.option("--dt", type=click.FloatRange(min=0, min_open=True), default=None,
                       help="Sample time [s] for a zero-order-hold discrete model.")(cmd)
    cmd = click.option("--force", is_flag=True, help=_FORCE_HELP)(cmd)
    cmd = click.option("--out", type=click.Path(path_type=Path), required=True,
                       help="Output file, .npz or .mat.")(cmd)
    cmd = click.option("--params", "params_file", type=click.Path(path_type=Path), help=_PARAMS_HELP)(cmd)
    linearize_group.command(kind, help=_HELP[kind])(_add_options(cmd, kind))


for _kind in trim_mod.KINDS:
    _make_trim_command(_kind)
    _make_linearize_command(_kind)
