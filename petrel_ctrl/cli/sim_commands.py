"""``petrel-ctrl sim`` and ``petrel-ctrl tune``: closed-loop runs and gain design."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Any

import click

from .. import kinds
from .app import (
    _FORCE_HELP, _PARAMS_HELP, _design_set_options, _g, _load, _number_list, _out_dir, _out_file, _provenance,
    _run_tag, _stage, main,
)

__all__ = []


# --- closed loop ----------------------------------------------------------------------------

#: exit status of ``sim`` when the MPC run was carried by its fallbacks (see sim's help)
EXIT_FALLBACK = 3
#: the yo band tune pid judges a glide loop's settling against [m] (the bundled 10-100 m)
GLIDE_BAND_M = 90.0


def _flat(d: dict[str, Any], prefix: str = "") -> list[tuple[str, Any]]:
    out: list[tuple[str, Any]] = []
    for k, v in d.items():
        if isinstance(v, dict):
            out += _flat(v, f"{prefix}{k}.")
        elif not isinstance(v, list):
            out.append((f"{prefix}{k}", v))
    return out


def _metrics_table(summary: dict[str, Any]) -> str:
    # the command line speaks degrees: a value in radians is shown in degrees, its key renamed
    rows = [(k[:-4] + "_deg", math.degrees(v)) if k.endswith("_rad") and isinstance(v, (int, float)) else (k, v)
            for k, v in _flat(summary["metrics"])]
    ev = summary.get("events", {})
    rows += [(f"events.{k}", v) for k, v in ev.items() if isinstance(v, (int, float)) and not isinstance(v, bool)]
    width = max(len(k) for k, _ in rows)
    fmt = lambda v: "—" if v is None else (_g(v, 4) if isinstance(v, float) else str(v))  # noqa: E731
    return "\n".join(f"  {k:<{width}s}  {fmt(v)}" for k, v in rows)


@main.command("sim")
@click.argument("scenario")
@click.option("--controller", type=click.Choice(kinds.NAMES), default="pid", show_default=True,
              help="The controller kind to design and fly.")
@click.option("--params", "params_file", type=click.Path(path_type=Path), help=_PARAMS_HELP)
@click.option("--plant-params", "plant_file", type=click.Path(path_type=Path),
              help="Fly a different plant: the controller is designed on --params, the run simulates this file.")
@click.option("--gains", "gains_file", type=click.Path(path_type=Path),
              help="PID gains written by 'petrel-ctrl tune pid --out' (default: tune now).")
@click.option("--schedule", is_flag=True,
              help="Cruise only: schedule the PID gains, or the MPC's model, on the measured speed.")
@click.option("--out", "out_root", type=click.Path(path_type=Path), default=Path("reports/closed_loop"),
              show_default=True, help="Root folder; the run goes into <root>/<scenario>-<controller>[-<input>-<stem>-<hash>...]"
                   "[-schedule][-<T>s]/: a parameter, plant, gains or scenario file given names the folder.")
@click.option("--duration", type=click.FloatRange(min=0.01, max=86400.0), default=None,
              help="Override the scenario's duration [s] (a short look; its own folder, -<T>s).")
@click.option("--sil", "sil_dir", type=click.Path(path_type=Path), default=None,
              help="Software in the loop: fly the C library 'petrel-ctrl export' wrote to this folder (built now "
                   "if need be) instead of the Python controller; its design is its own (no --gains, --schedule).")
@click.option("--compiled-plant", is_flag=True,
              help="Integrate the plant with CasADi's generated C (built once per parameter set, then ~4x faster; "
                   "the interpreted run's results to 1e-12). Needs a C compiler.")
@click.option("--json", "as_json", is_flag=True, help="Print {scenario, controller, metrics, events}.")
def sim_cmd(scenario: str, controller: str, params_file: Path | None, plant_file: Path | None,
            gains_file: Path | None, schedule: bool, out_root: Path, duration: float | None, sil_dir: Path | None,
            compiled_plant: bool, as_json: bool) -> None:
    """Run a closed-loop scenario (a bundled NAME or a scenario FILE) on the nonlinear model.

    Bundled: cruise_depth_step, cruise_heading_step, cruise_depth_heading, cruise_speed_step,
    cruise_infeasible_bounds (an MPC diagnostic), glide_sawtooth, glide_sawtooth_current.
    Writes closed_loop.png, metrics.json and timeseries.csv (every channel, "name [unit]").
    Exit status 3 when an MPC run was carried by its fallbacks (some step had no plan to
    apply and held its input, or a tenth of the QPs or more were not solved).
    """
    from .. import closed_loop, report
    from ..control import autopilot
    from ..scenario import load_scenario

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
    gains = autopilot.load_gains(str(gains_file)) if gains_file else None
    if sil_dir is not None:
        ctrl, sil_prov = _sil_controller(sil_dir, sc, controller, gains_file, schedule)
    else:
        with _stage(f"designing the {controller} for {sc.name}" + (" (from the gains file)" if gains else "")):
            ctrl = kinds.get(controller).build(vehicle, sc, gains=gains, schedule=schedule)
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

        res = closed_loop.run(plant, sc, ctrl, duration=duration, progress=progress,
                              plant_code="compiled" if compiled_plant else None)
    prov = _provenance(scenario=scenario, controller=controller, params=params_file, plant_params=plant_file,
                       gains=gains_file, schedule=schedule, duration_s=duration,
                       compiled_plant=compiled_plant)
    if sil_dir is not None:
        prov["sil"] = sil_prov
    # every input that changes the run names its folder: a robustness run never replaces the nominal one
    tag = _run_tag(prov, ("scenario", "params", "plant_params", "gains", "sil"), ("schedule",))
    out = out_root / (f"{sc.name}-{controller}{tag}" + (f"-{duration:g}s" if duration is not None else ""))
    band = (sc.glide.depth_top, sc.glide.depth_bottom) if sc.glide else None
    title = sc.description + (f" Flown as the C exported to {sil_dir.name}/ (software in the loop)." if sil_dir else "")
    report.write_closed_loop_report(vehicle, res, title, out, band, provenance=prov)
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
        click.echo(f"{sc.name} with {controller}{' (the C in ' + str(sil_dir) + ')' if sil_dir else ''}"
                   f"{' on ' + str(plant_file) if plant_file else ''} "
                   f"(SI units, every angle in degrees):")
        click.echo(_metrics_table(summary))
    click.echo(f"wrote {out}/closed_loop.png, metrics.json and timeseries.csv", err=True)
    if carried:
        click.echo("petrel-ctrl: error: the run was carried by the MPC's fallbacks (exit status 3)", err=True)
        sys.exit(EXIT_FALLBACK)


def _sil_controller(folder: Path, sc: Any, controller: str, gains_file: Path | None,
                    schedule: bool) -> tuple[Any, dict[str, Any]]:
    """The exported controller in ``folder`` for ``sim --sil``, checked against the
    scenario and the other options, and its provenance (the folder, its sources' hash)."""
    from ..export import SILController, check_request

    for flag, given in (("--gains", gains_file is not None), ("--schedule", schedule)):
        if given:
            raise click.BadParameter(f"{flag} with --sil: the exported library's design is built in "
                                     "(export it with that option instead)", param_hint=flag)
    with _stage(f"loading the exported controller in {folder}"):
        ctrl = SILController(folder)
    if controller != ctrl.manifest["kind"]:
        raise click.BadParameter(f"--controller {controller}: the export in {folder} is a {ctrl.manifest['kind']}",
                                 param_hint="--controller")
    check_request(ctrl.manifest, sc)
    return ctrl, {"path": str(folder), "sha256": ctrl.manifest["sources_sha256"]}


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
@click.option("--force", is_flag=True, help=_FORCE_HELP)
@click.option("--robust", "robust_set", default=None, metavar="CAMPAIGN",
              help="Tune for every plant of this campaign's [plant] description (a bundled campaign or a file): "
                   "its nominal sets, --set-samples Latin-hypercube samples and --set-corners corners of its box "
                   "per alternative, drawn from their own stream (not the campaign's). Cruise only; the design "
                   "request is --scenario's.")
@click.option("--scenario", default="cruise_depth_heading", show_default=True,
              help="With --robust: the scenario whose design request (trim, sample time, noise, pitch bound) is tuned.")
@_design_set_options
@click.option("--seed", type=click.IntRange(0, 2**32 - 1), default=0, show_default=True,
              help="With --robust: the design set's and the search's seed.")
@click.option("--restarts", type=click.IntRange(0, 50), default=2, show_default=True,
              help="With --robust: seeded random starts per loop, besides the nominal gains.")
@click.option("--json", "as_json", is_flag=True)
def tune_pid_cmd(mode: str, speed: float, path_angle_deg: float, m0: float, dt: float | None,
                 params_file: Path | None, out: Path | None, force: bool, robust_set: str | None, scenario: str,
                 set_samples: int, set_corners: int, seed: int, restarts: int, as_json: bool) -> None:
    """Tune the PID loops (inner first) to their targets and print what they achieve.

    Targets per loop (CruiseTargets, GlideTargets): every loop PM >= 60 deg (accepted down
    to 59), closed-loop damping >= 0.25; GM >= 6 dB, except the glide heading loops (16 dB:
    reading B's turn gain is 3.3x R1's) and a noise gain <= 2 rad of roll mass per rad of
    heading there; glide pitch damping >= 0.3."""
    from .. import report
    from ..control import autopilot

    for name, v in (("--speed", speed), ("--path-angle-deg", path_angle_deg), ("--m0", m0), ("--dt", dt)):
        if v is not None and not math.isfinite(v):
            raise click.BadParameter(f"{v!r}: expected a finite number", param_hint=name)
    if out is not None:
        _out_file(out, (".json",), {"--params": params_file}, force)
    vehicle = _load(params_file)
    if robust_set is not None:
        _tune_robust(vehicle, mode, robust_set, scenario, set_samples, set_corners, seed, restarts, out, force,
                     as_json, {"--speed": speed != 1.5, "--dt": dt is not None})
        return
    with _stage(f"tuning the {mode} loops"):
        if mode == "cruise":
            design = autopilot.design_cruise(vehicle, speed, dt or 0.1)
        else:
            design = autopilot.design_glide(vehicle, path_angle_deg, m0, dt or 0.5)
    rows = [loop.summary() for loop in design.loops.values()]
    slow_after = None
    if mode == "glide":
        # a loop that settles slower than a dive lasts never settles within a leg: say so
        tp = design.dive
        w = float(tp.outputs["speed"]) * abs(math.sin(float(tp.outputs["path_angle"])))
        slow_after = GLIDE_BAND_M / w
        for r in rows:
            r["settles_within_a_leg"] = bool(r["settling_time_s"] <= slow_after)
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
            if slow_after is not None and not r["settles_within_a_leg"]:
                click.echo(f"  SLOW      settles in {_g(r['settling_time_s'], 3)} s, longer than a {GLIDE_BAND_M:g} m dive "
                           f"lasts at this trim ({_g(slow_after, 3)} s): it will not settle within one leg (its "
                           f"crossover, {_g(r['crossover_radps'], 3)} rad/s, is the highest its targets allow)")
    if out:
        click.echo(f"wrote gains to {out}", err=True)


def _tune_robust(vehicle: Any, mode: str, robust_set: str, scenario: str, samples: int, corners: int, seed: int,
                 restarts: int, out: Path | None, force: bool, as_json: bool, given: dict[str, bool]) -> None:
    """``tune pid --robust``: the multi-model tuner (petrel_ctrl.robust.pidtune)."""
    from .. import report, robust
    from ..control import autopilot
    from ..robust import pidtune
    from ..scenario import load_scenario

    if mode != "cruise":
        raise click.BadParameter("the robust tuner tunes the cruise autopilot (the glide's is not built yet)",
                                 param_hint="--mode")
    for option, was in given.items():
        if was:
            raise click.BadParameter(f"{option} is the nominal tuner's; with --robust the design request is "
                                     "--scenario's (its speed and sample time)", param_hint=option)
    sc = load_scenario(scenario)
    if sc.mode != "cruise":
        raise click.BadParameter(f"scenario {sc.name!r} is a {sc.mode} scenario", param_hint="--scenario")
    side = None if out is None else _out_file(out.with_suffix(".robust.json"), (".json",), {}, force)
    with _stage(f"building the design set of {robust_set}"):
        ds = robust.design_set(robust_set, samples=samples, seed=seed, corners=corners)
    with _stage(f"tuning the cruise loops on {len(ds.members)} plants"):
        res = pidtune.tune_robust_cruise(vehicle, sc, ds, seed=seed, restarts=restarts)
    summary = {**res.summary(), "design_set_members": ds.summary()["members"], "scenario": sc.name}
    if out is not None:
        autopilot.save_gains(res.gains, str(out))
        report.write_json(side, summary)
    if as_json:
        click.echo(json.dumps(report.jsonable(summary), indent=2))
    else:
        click.echo(f"robust cruise PID on {len(ds.members)} plants of {ds.name} (scenario {sc.name}, seed {seed}): "
                   + ("every constraint met" if res.feasible else "NOT every constraint met (see 'binds')"))
        for name, r in res.loops.items():
            g = r.gains
            click.echo(f"{name}: kp {_g(g.kp, 4)}  ki {_g(g.ki, 4)}  kd {_g(g.kd, 4)}  b {_g(g.b, 3)}  "
                       f"worst IAE {_g(r.worst_iae, 3)} s (nominal gains {_g(r.nominal_worst_iae, 3)} s)"
                       + ("" if r.feasible else "  CONSTRAINT NOT MET"))
            for c, b in r.binding.items():
                click.echo(f"  binds  {c:24s} {_g(b['value'], 3):>8s} against {_g(b['limit'], 3)} on {b['member']}")
    if out is not None:
        click.echo(f"wrote gains to {out} and the tuning's record to {side}", err=True)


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

    from .. import mpc_sweep, plotting, report
    from ..scenario import load_scenario

    hs = _number_list(horizons, "--horizons", int, lambda x: 2 <= x <= 400)
    ks = _number_list(effort, "--effort", float, lambda x: 0 < x < 1e6)
    if not math.isfinite(duration):
        raise click.BadParameter(f"{duration!r}: expected a finite number of seconds", param_hint="--duration")
    _out_dir(out_dir)
    vehicle = _load(params_file)
    sc = load_scenario(scenario)
    # the recommendation judges the depth step: a run that ends before it measures nothing
    depth_step = max((t for t, _ in sc.depth_ref[1:]), default=None)
    if sc.mode == "cruise" and depth_step is None:
        raise click.BadParameter(f"scenario {sc.name!r} has no depth step; tune mpc judges tracking by one",
                                 param_hint="--scenario")
    if depth_step is not None and duration <= depth_step:
        raise click.BadParameter(f"--duration {duration:g} s ends at or before {sc.name}'s depth step "
                                 f"(t = {depth_step:g} s): no run would measure its response; give more than "
                                 f"{depth_step:g} s", param_hint="--duration")
    heading_step = max((t for t, _ in sc.heading_ref_deg[1:]), default=-math.inf)
    if duration <= heading_step:
        click.echo(f"petrel-ctrl: note: --duration {duration:g} s ends before the heading step at t = "
                   f"{heading_step:g} s: no heading settling is measured", err=True)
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
                   f"{'rudder travel [deg]':>20s} {'depth RMSE [m]':>15s} {'solve median/p95 [ms]':>22s} {'unsolved':>8s}")
        for r in rows:
            mark = "  <- recommended" if best is not None and r is not best and all(
                r[k] == best[k] for k in ("horizon", "effort_scale")) else ""
            click.echo(f"{r['horizon']:4d} {'x%g' % r['effort_scale']:>7s} {_g(r['depth_settling_s'] or math.nan, 3):>19s} "
                       f"{_g(r['heading_settling_s'] or math.nan, 3):>21s} {math.degrees(r['rudder_travel_rad']):20.3g} "
                       f"{r['depth_rmse_m']:15.3g} {r['median_solve_ms']:10.2g} / {r['p95_solve_ms']:<9.2g} "
                       f"{r['not_solved']:8d}{mark}")
        click.echo(f"recommended: horizon {best['horizon']}, effort x{best['effort_scale']:g}: {best['why']}"
                   if best else "recommended: none (no run solved every QP within a tenth of the sample time)")
    if best is not None and best["tracking"] != "depth_settling_s":
        click.echo(f"petrel-ctrl: warning: not every run's depth step settled in {duration:g} s; the recommendation "
                   "was made on depth RMSE (a longer --duration lets settling decide)", err=True)
    click.echo(f"wrote {out_dir}/mpc_tradeoff.png and mpc_sweep.json", err=True)
