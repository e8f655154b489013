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

from . import envelope, paper, params, report, stability_report
from .analysis import modes
from . import linearization as lin
from . import trim as trim_mod
from .errors import InputError, PetrelError, TrimError
from .signals import CONTROL_NAMES, CONTROL_UNITS, STATE_NAMES, STATE_UNITS

__all__ = ["main"]

_PARAMS_HELP = "Parameter file (TOML, layout of the bundled petrel.toml). Default: the bundled PETREL set."


def _load(params_file: Path | None) -> params.Vehicle:
    return params.load(params_file)


class _Group(click.Group):
    """Turn petrel-ctrl's own errors into a one-line message and exit status 2 (with
    ``--verbose``, the solver's account too)."""

    def invoke(self, ctx: click.Context) -> object:
        try:
            return super().invoke(ctx)
        except PetrelError as exc:
            click.echo(f"petrel-ctrl: error: {exc}", err=True)
            details = getattr(exc, "details", None)
            if details:
                if ctx.params.get("verbose"):
                    click.echo(f"petrel-ctrl: solver: {details}", err=True)
                else:
                    click.echo("petrel-ctrl: (run with --verbose for what the solver tried)", err=True)
            sys.exit(2)


@click.group(cls=_Group)
@click.version_option(package_name="petrel-ctrl")
@click.option("--verbose", is_flag=True, help="On a failure, also print what the solvers tried.")
def main(verbose: bool) -> None:
    """Control-design and linear-analysis workbench for the PETREL underwater glider.

    Units on the command line: SI, with every angle in degrees (options ending -deg);
    JSON output is SI with angles in radians, as the Python API.
    """


@main.command("paper")
@click.option("--params", "params_file", type=click.Path(path_type=Path), help=_PARAMS_HELP)
@click.option("--out", "out_dir", type=click.Path(path_type=Path), default=Path("reports/paper"),
              show_default=True, help="Folder for figures and the validation table.")
@click.option("--json", "as_json", is_flag=True, help="Print the validation list as JSON on stdout.")
def paper_cmd(params_file: Path | None, out_dir: Path, as_json: bool) -> None:
    """Reproduce the paper's section-4 simulations and write the validation table."""
    _out_dir(out_dir)
    vehicle = _load(params_file)
    results = paper.run_all(vehicle)
    rows = paper.validation_table(vehicle, results)
    written = report.write_paper_report(vehicle, results, rows, out_dir)
    if as_json:
        click.echo(json.dumps(report.jsonable([r.to_dict() for r in rows]), indent=2))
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
    _out_dir(out_dir)
    vehicle = _load(params_file)
    res = stability_report.build(vehicle, out_dir, quick=quick, progress=not no_progress)
    click.echo(res.summary.get("verdict", {}).get("text", "no verdict (see failures)"))
    click.echo(f"report: {out_dir / 'index.html'} ({len(res.written)} files, "
               f"{res.summary['build_time_s']:.1f} s)")
    if res.failures:
        for f in res.failures:
            click.echo(f"petrel-ctrl: error: section '{f['section']}' failed: {f['error']}", err=True)
        sys.exit(1)


# --- closed loop ----------------------------------------------------------------------------

#: exit status of ``sim`` when the MPC run was carried by its fallbacks (see sim's help)
EXIT_FALLBACK = 3


def _flat(d: dict[str, Any], prefix: str = "") -> list[tuple[str, Any]]:
    out: list[tuple[str, Any]] = []
    for k, v in d.items():
        if isinstance(v, dict):
            out += _flat(v, f"{prefix}{k}.")
        elif not isinstance(v, list):
            out.append((f"{prefix}{k}", v))
    return out


def _metrics_table(summary: dict[str, Any]) -> str:
    rows = _flat(summary["metrics"])
    ev = summary.get("events", {})
    rows += [(f"events.{k}", v) for k, v in ev.items() if isinstance(v, (int, float)) and not isinstance(v, bool)]
    width = max(len(k) for k, _ in rows)
    fmt = lambda v: "—" if v is None else (_g(v, 4) if isinstance(v, float) else str(v))  # noqa: E731
    return "\n".join(f"  {k:<{width}s}  {fmt(v)}" for k, v in rows)


@main.command("sim")
@click.argument("scenario")
@click.option("--controller", type=click.Choice(["pid", "mpc"]), default="pid", show_default=True)
@click.option("--params", "params_file", type=click.Path(path_type=Path), help=_PARAMS_HELP)
@click.option("--plant-params", "plant_file", type=click.Path(path_type=Path),
              help="Fly a different plant: the controller is designed on --params, the run simulates this file.")
@click.option("--gains", "gains_file", type=click.Path(path_type=Path),
              help="PID gains written by 'petrel-ctrl tune pid --out' (default: tune now).")
@click.option("--schedule", is_flag=True,
              help="Cruise only: schedule the PID gains, or the MPC's model, on the measured speed.")
@click.option("--out", "out_root", type=click.Path(path_type=Path), default=Path("reports/closed_loop"),
              show_default=True, help="Root folder; the run goes into <root>/<scenario>-<controller>[-<T>s]/.")
@click.option("--duration", type=click.FloatRange(min=0.01, max=86400.0), default=None,
              help="Override the scenario's duration [s] (a short look; its own folder, -<T>s).")
@click.option("--json", "as_json", is_flag=True, help="Print {scenario, controller, metrics, events}.")
def sim_cmd(scenario: str, controller: str, params_file: Path | None, plant_file: Path | None,
            gains_file: Path | None, schedule: bool, out_root: Path, duration: float | None, as_json: bool) -> None:
    """Run a closed-loop scenario (a bundled NAME or a scenario FILE) on the nonlinear model.

    Bundled: cruise_depth_step, cruise_heading_step, cruise_depth_heading, cruise_speed_step,
    cruise_infeasible_bounds (an MPC diagnostic), glide_sawtooth, glide_sawtooth_current.
    Writes closed_loop.png, metrics.json and timeseries.csv (every channel, "name [unit]").
    Exit status 3 when an MPC run was carried by its fallbacks (some step had no plan to
    apply and held its input, or a tenth of the QPs or more were not solved).
    """
    from . import autopilots, closed_loop
    from .control import autopilot
    from .scenario import load_scenario

    _out_dir(out_root)
    vehicle = _load(params_file)
    plant = _load(plant_file) if plant_file else vehicle
    sc = load_scenario(scenario)
    if schedule and sc.mode != "cruise":
        raise click.BadParameter(f"scenario {sc.name} is a {sc.mode} scenario: --schedule is for cruise "
                                 "(the glide autopilots switch their dive and climb designs)",
                                 param_hint="--schedule")
    if duration is not None and not math.isfinite(duration):
        raise click.BadParameter(f"{duration!r}: expected a finite number of seconds", param_hint="--duration")
    if controller == "pid":
        gains = autopilot.load_gains(str(gains_file)) if gains_file else None
        ctrl = autopilots.pid_autopilot(vehicle, sc, gains, schedule=schedule)
    else:
        import dataclasses

        if schedule:
            sc = dataclasses.replace(sc, mpc=dataclasses.replace(sc.mpc, schedule=True))
        ctrl = autopilots.mpc_autopilot(vehicle, sc)
    if duration is not None:
        last_step = max((t for table in (sc.depth_ref, sc.heading_ref_deg, sc.speed_ref) for t, _ in table[1:]),
                        default=0.0)
        if duration <= last_step:
            click.echo(f"petrel-ctrl: note: --duration {duration:g} s ends before the scenario's last reference "
                       f"step at t = {last_step:g} s: that step has no metrics", err=True)
    from tqdm import tqdm

    with tqdm(desc=f"{sc.name} ({controller})", unit="sample", file=sys.stderr, leave=False) as bar:
        def progress(k: int, n: int) -> None:
            bar.total = n
            bar.update(k - bar.n)

        res = closed_loop.run(plant, sc, ctrl, duration=duration, progress=progress)
    out = out_root / (f"{sc.name}-{controller}" + (f"-{duration:g}s" if duration is not None else ""))
    band = (sc.glide.depth_top, sc.glide.depth_bottom) if sc.glide else None
    report.write_closed_loop_report(vehicle, res, sc.description, out, band)
    res.save(out / "timeseries.csv")
    summary = report.closed_loop_summary(res)
    ev = res.events
    carried = False
    if ev.get("not_solved"):
        statuses = sorted({e["status"] for e in ev.get("non_solved_log", [])})
        click.echo(f"petrel-ctrl: warning: the MPC did not solve {ev['not_solved']} of {ev['steps']} steps "
                   f"({', '.join(statuses)}): {ev['fallback_shifted']} ran on the shifted previous plan, "
                   f"{ev['fallback_hold']} held the last input (see events)", err=True)
        carried = ev.get("fallback_hold", 0) > 0 or ev["not_solved"] >= 0.1 * ev["steps"]
    if as_json:
        click.echo(json.dumps(summary, indent=2))
    else:
        click.echo(f"{sc.name} with {controller}{' on ' + str(plant_file) if plant_file else ''} "
                   f"(SI units, angles in deg where named):")
        click.echo(_metrics_table(summary))
    click.echo(f"wrote {out}/closed_loop.png, metrics.json and timeseries.csv", err=True)
    if carried:
        click.echo("petrel-ctrl: error: the run was carried by the MPC's fallbacks (exit status 3)", err=True)
        sys.exit(EXIT_FALLBACK)


@main.group("tune")
def tune_group() -> None:
    """Tune autopilots from the linear models."""


@tune_group.command("pid")
@click.option("--mode", type=click.Choice(["cruise", "glide"]), required=True)
@click.option("--speed", type=float, default=1.5, show_default=True, help="Cruise speed [m/s].")
@click.option("--path-angle-deg", type=float, default=30.0, show_default=True, help="Glide angle magnitude [deg].")
@click.option("--m0", type=float, default=0.5, show_default=True, help="Glide |net buoyancy| [kg].")
@click.option("--dt", type=click.FloatRange(min=0.01, max=5.0), default=None,
              help="Controller sample time [s], 0.01-5 (default 0.1 cruise, 0.5 glide).")
@click.option("--params", "params_file", type=click.Path(path_type=Path), help=_PARAMS_HELP)
@click.option("--out", type=click.Path(path_type=Path), help="Write the gains (JSON) for 'sim --gains'.")
@click.option("--json", "as_json", is_flag=True)
def tune_pid_cmd(mode: str, speed: float, path_angle_deg: float, m0: float, dt: float | None,
                 params_file: Path | None, out: Path | None, as_json: bool) -> None:
    """Tune the PID loops (inner first) to PM >= 60 deg, GM >= 6 dB, a closed-loop damping
    floor (and, glide heading, a noise-gain limit) and print what they achieve."""
    from .control import autopilot

    for name, v in (("--speed", speed), ("--path-angle-deg", path_angle_deg), ("--m0", m0), ("--dt", dt)):
        if v is not None and not math.isfinite(v):
            raise click.BadParameter(f"{v!r}: expected a finite number", param_hint=name)
    if out is not None:
        _out_file(out, (".json",))
    vehicle = _load(params_file)
    if mode == "cruise":
        design = autopilot.design_cruise(vehicle, speed, dt or 0.1)
    else:
        design = autopilot.design_glide(vehicle, path_angle_deg, m0, dt or 0.5)
    rows = [loop.summary() for loop in design.loops.values()]
    if out:
        autopilot.save_gains(design.autopilot_gains(), str(out))
    if as_json:
        click.echo(json.dumps(report.jsonable(rows), indent=2))
    else:
        for r in rows:
            gains = "  ".join(f"{k} {_g(r[k], 4)}" for k in ("kp", "ki", "kd"))
            click.echo(f"{r['loop']}")
            click.echo(f"  gains     {gains}  t_f {_g(r['t_f_s'], 3)} s  t_y {_g(r['t_y_s'], 3)} s")
            click.echo(f"  achieves  crossover {_g(r['crossover_radps'], 3)} rad/s, PM {r['phase_margin_deg']:.1f} deg, "
                       f"GM {r['gain_margin_db']:.1f} dB, disk margin {r['disk_margin']:.2f}, "
                       f"Ms {r['sensitivity_peak']:.2f}, least damping {_g(r['least_damping'] or 1.0, 3)}, "
                       f"noise gain {_g(r['noise_gain'], 3)}")
            click.echo(f"  step      bandwidth {_g(r['bandwidth_radps'], 3)} rad/s, rise {_g(r['rise_time_s'], 3)} s, "
                       f"overshoot {r['overshoot_pct']:.1f} %, settling {_g(r['settling_time_s'], 3)} s")
            click.echo(f"  why       {r['explanation']}")
    if out:
        click.echo(f"wrote gains to {out}", err=True)


@tune_group.command("mpc")
@click.option("--scenario", default="cruise_depth_heading", show_default=True,
              help="A cruise scenario (bundled name or file).")
@click.option("--horizons", default="20,40,60", show_default=True, help="Comma-separated horizons [samples, 2-400].")
@click.option("--effort", default="0.3,1,3", show_default=True,
              help="Comma-separated scales (> 0) of the input-change weights.")
@click.option("--duration", type=click.FloatRange(min=1.0, max=86400.0), default=150.0, show_default=True,
              help="Simulated time per run [s].")
@click.option("--params", "params_file", type=click.Path(path_type=Path), help=_PARAMS_HELP)
@click.option("--out", "out_dir", type=click.Path(path_type=Path), default=Path("reports/tune_mpc"),
              show_default=True)
@click.option("--json", "as_json", is_flag=True)
def tune_mpc_cmd(scenario: str, horizons: str, effort: str, duration: float, params_file: Path | None,
                 out_dir: Path, as_json: bool) -> None:
    """Sweep MPC horizon and effort weight: tracking against effort, solve time per horizon,
    and a recommendation."""
    from tqdm import tqdm

    from . import mpc_sweep, plotting
    from .scenario import load_scenario

    hs = _number_list(horizons, "--horizons", int, lambda x: 2 <= x <= 400)
    ks = _number_list(effort, "--effort", float, lambda x: 0 < x < 1e6)
    if not math.isfinite(duration):
        raise click.BadParameter(f"{duration!r}: expected a finite number of seconds", param_hint="--duration")
    _out_dir(out_dir)
    vehicle = _load(params_file)
    sc = load_scenario(scenario)
    with tqdm(total=len(hs) * len(ks), desc="tune mpc", unit="run", file=sys.stderr, leave=False) as bar:
        rows = mpc_sweep.sweep(vehicle, sc, hs, ks, duration, progress=lambda k, n: bar.update(k - bar.n))
    best = mpc_sweep.recommend(rows, sc.dt)
    fig = plotting.mpc_tradeoff(rows, f"MPC tuning on {sc.name} ({duration:g} s each)", best)
    fig.savefig(out_dir / "mpc_tradeoff.png", dpi=100)
    plotting.close(fig)
    report.write_json(out_dir / "mpc_sweep.json", {"runs": rows, "recommended": best})
    if as_json:
        click.echo(json.dumps(report.jsonable({"runs": rows, "recommended": best}), indent=2))
    else:
        click.echo(f"{'N':>4s} {'effort':>7s} {'depth settling [s]':>19s} {'heading settling [s]':>21s} "
                   f"{'rudder travel [rad]':>20s} {'depth RMSE [m]':>15s} {'solve median/p95 [ms]':>22s} {'unsolved':>8s}")
        for r in rows:
            mark = "  <- recommended" if best is not None and r is not best and all(
                r[k] == best[k] for k in ("horizon", "effort_scale")) else ""
            click.echo(f"{r['horizon']:4d} {'x%g' % r['effort_scale']:>7s} {_g(r['depth_settling_s'] or math.nan, 3):>19s} "
                       f"{_g(r['heading_settling_s'] or math.nan, 3):>21s} {r['rudder_travel_rad']:20.3g} "
                       f"{r['depth_rmse_m']:15.3g} {r['median_solve_ms']:10.2g} / {r['p95_solve_ms']:<9.2g} "
                       f"{r['not_solved']:8d}{mark}")
        click.echo(f"recommended: horizon {best['horizon']}, effort x{best['effort_scale']:g}: {best['why']}"
                   if best else "recommended: none (no run solved every QP within a tenth of the sample time)")
    click.echo(f"wrote {out_dir}/mpc_tradeoff.png and mpc_sweep.json", err=True)


def _number_list(text: str, option: str, kind: type, ok: Callable[[Any], bool]) -> list[Any]:
    """A comma-separated list of numbers, each checked, or a usage error naming the option."""
    try:
        vals = [kind(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise click.BadParameter(f"{text!r}: expected comma-separated numbers", param_hint=option) from None
    bad = [v for v in vals if not (math.isfinite(v) and ok(v))]
    if not vals or bad:
        raise click.BadParameter(f"{text!r}: " + ("no value" if not vals else f"{bad} out of range"), param_hint=option)
    return vals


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
        why = envelope.explain_trim_failure(vehicle, kind, spec)
        if why is None:
            raise
        raise TrimError(f"{kind} trim: no equilibrium: {why}", details=str(exc)) from None


_EIG_DROP = ("x", "y", "z", "psi")


def _trim_json(tp: trim_mod.TrimPoint) -> dict[str, Any]:
    d = report.trim_point_dict(tp)
    d["iterations"] = tp.iterations
    d["modes"] = [{"label": m.label, "re": m.eigenvalue.real, "im": m.eigenvalue.imag, "wn_radps": m.wn,
                   "zeta": m.zeta} for m in modes(tp)]
    d["eigenvalues"] = [[float(e.real), float(e.imag)] for e in tp.eigenvalues]
    return d


def _g(v: float, digits: int = 5) -> str:
    """A number to the model's precision: |v| below 1e-9 (round-off of a symmetric trim,
    far below any tolerance of the model) is 0, with no '-0'."""
    if abs(v) < 1e-9:
        return "0"
    return f"{v:.{digits}g}"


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
        tp = _solve_from_cli(_load(params_file), kind, opts)
        d = _trim_json(tp)
        click.echo(json.dumps(report.jsonable(d), indent=2) if as_json else _trim_table(d))

    cmd = click.option("--json", "as_json", is_flag=True, help="Print one JSON object (SI, radians).")(cmd)
    cmd = click.option("--params", "params_file", type=click.Path(path_type=Path), help=_PARAMS_HELP)(cmd)
    trim_group.command(kind, help=_HELP[kind])(_add_options(cmd, kind))


def _out_file(path: Path, suffixes: tuple[str, ...]) -> Path:
    """Check an output file name before any work: its suffix, and a folder it can go in."""
    if path.suffix not in suffixes:
        raise click.BadParameter(f"{path}: expected a file name ending {' or '.join(suffixes)}", param_hint="--out")
    if path.is_dir():
        raise click.BadParameter(f"{path} is a folder; give a file name", param_hint="--out")
    _out_dir(path.parent)
    return path


def _out_dir(path: Path) -> Path:
    """Check (and make) an output folder before any work: not a file, nor under one."""
    for p in (path, *path.parents):
        if p.exists() and not p.is_dir():
            raise click.BadParameter(f"{path}: {p} is a file, not a folder", param_hint="--out")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise click.BadParameter(f"{path}: cannot create the folder: {exc.strerror}", param_hint="--out") from None
    return path


def _make_linearize_command(kind: str) -> None:
    def cmd(params_file: Path | None, out: Path, dt: float | None, actuators: bool,
            drop: str, **opts: Any) -> None:
        _out_file(out, (".npz", ".mat"))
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
    cmd = click.option("--out", type=click.Path(path_type=Path), required=True,
                       help="Output file, .npz or .mat.")(cmd)
    cmd = click.option("--params", "params_file", type=click.Path(path_type=Path), help=_PARAMS_HELP)(cmd)
    linearize_group.command(kind, help=_HELP[kind])(_add_options(cmd, kind))


for _kind in trim_mod.KINDS:
    _make_trim_command(_kind)
    _make_linearize_command(_kind)


if __name__ == "__main__":  # pragma: no cover
    main()
