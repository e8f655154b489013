"""``petrel-ctrl review``: the design review of an autopilot, with its loop analysis."""

from __future__ import annotations

import dataclasses
import json
import sys
from pathlib import Path

import click

from .. import kinds
from ..scenario import load_scenario
from .app import _PARAMS_HELP, _design_set_options, _g, _load, _out_dir, _provenance, _run_tag, _stage, main

__all__: list[str] = []

_DEFAULT_SCENARIO = {"cruise": "cruise_depth_heading", "glide": "glide_sawtooth"}
#: the axis of the trim family --envelope sweeps (loops.ENVELOPE: the stability report's)
_ENVELOPE_LABEL = {"cruise": "cruise speed [m/s]", "glide": "glide path angle [deg]"}
_ENVELOPE_UNIT = {"cruise": "m/s", "glide": "deg"}


@main.command("review")
@click.argument("controller", type=click.Choice(kinds.NAMES))
@click.option("--mode", type=click.Choice(["cruise", "glide"]), default=None,
              help="The mode reviewed, on its bundled scenario (cruise_depth_heading, glide_sawtooth). "
                   "Default: the scenario's mode.")
@click.option("--scenario", default=None, help="Scenario name or TOML file (its trim, sample time, noise, bounds).")
@click.option("--params", "params_file", type=click.Path(path_type=Path), help=_PARAMS_HELP)
@click.option("--plant-params", "plant_file", type=click.Path(path_type=Path),
              help="Close the loops on this plant instead of the design model (e.g. the other reading).")
@click.option("--envelope", is_flag=True, help="Also the disk margins across the trim family, fixed and rescheduled.")
@click.option("--schedule", is_flag=True,
              help="Also the scheduled cruise PID (sim --schedule): every loop break's disk margin across the "
                   "speed envelope, on a grid three times as dense as --envelope's (PID, cruise).")
@click.option("--frequency", is_flag=True,
              help="Also measure each design channel's closed-loop response on the nonlinear model (minutes).")
@click.option("--out", "out_dir", type=click.Path(path_type=Path), default=None,
              help="Folder for review.json and the figures [default: reports/review/<controller>_<mode>].")
@click.option("--robust", "robust_set", default=None, metavar="CAMPAIGN",
              help="Instead: the worst case over this campaign's plants (its nominal sets and --set-samples / "
                   "--set-corners of its box per alternative) and the robust stability margin over its box.")
@click.option("--gains", "gains_file", type=click.Path(path_type=Path), default=None,
              help="With --robust: PID gains to review (e.g. 'tune pid --robust --out') instead of the nominal design.")
@_design_set_options
@click.option("--seed", type=click.IntRange(0, 2**32 - 1), default=1, show_default=True,
              help="With --robust: the design set's seed (review on another seed than you tuned on).")
@click.option("--json", "as_json", is_flag=True, help="Print the checks as JSON on stdout.")
def review_cmd(controller: str, mode: str | None, scenario: str | None, params_file: Path | None,
               plant_file: Path | None, envelope: bool, schedule: bool, frequency: bool, out_dir: Path | None,
               robust_set: str | None,
               gains_file: Path | None, set_samples: int, set_corners: int, seed: int, as_json: bool) -> None:
    """Review a controller kind's design (PID, MPC, LQI): checks with pass/warn/fail and the numbers.

    Exit status 1 if any check fails, or with --robust if any plant's closed loop is
    unstable or could not be analysed (2 for a usage or input error).
    """
    from .. import loops, report

    if scenario is None:
        sc = load_scenario(_DEFAULT_SCENARIO[mode or "cruise"])
    else:
        sc = load_scenario(scenario)
        if mode is not None and mode != sc.mode:
            raise click.BadParameter(f"the scenario {sc.name!r} is {sc.mode}, not {mode}", param_hint="--mode")
    vehicle = _load(params_file)
    prov = _provenance(scenario=scenario or sc.name, controller=controller, params=params_file, plant_params=plant_file,
                       gains=gains_file, robust=robust_set, seed=seed if robust_set else None)
    tag = _run_tag(prov, ("scenario", "params", "plant_params", "gains"))  # other inputs, another folder
    if gains_file is not None and robust_set is None:
        raise click.BadParameter("--gains goes with --robust (sim --gains flies gains)", param_hint="--gains")
    if robust_set is not None:
        for option, given in (("--plant-params", plant_file), ("--envelope", envelope), ("--schedule", schedule),
                              ("--frequency", frequency)):
            if given:
                raise click.BadParameter(f"{option} is the single-plant review's; --robust closes the loops on "
                                         "every plant of the set", param_hint=option)
        out_dir = _out_dir(out_dir or Path("reports/review") / f"{controller}_{sc.mode}_robust{tag}")
        _robust_review(controller, vehicle, sc, robust_set, gains_file, set_samples, set_corners, seed, out_dir,
                       as_json, {**prov, "set_samples": set_samples, "set_corners": set_corners})
        return
    if schedule and (controller != "pid" or sc.mode != "cruise"):
        raise click.BadParameter(f"the gain schedule is the cruise PID's, not the {controller} {sc.mode}'s",
                                 param_hint="--schedule")
    out_dir = _out_dir(out_dir or Path("reports/review") / f"{controller}_{sc.mode}{tag}")
    plant = _load(plant_file) if plant_file else None
    with _stage(f"designing and reviewing the {controller} ({sc.mode}, {sc.name})"):
        rev = loops.review(vehicle, sc, controller, plant_vehicle=plant)
        analyses = {f"{controller} {d.phase}": d.analyse() for d in loops.design_loops(vehicle, sc, controller, plant)}
    env = None
    if envelope:
        values, label = loops.ENVELOPE[sc.mode], _ENVELOPE_LABEL[sc.mode]
        env = {}
        for how, scheduled in (("fixed", False), ("rescheduled", True)):
            with _stage(f"{how} design across the {label} family ({len(values)} points)"):
                env[f"{controller.upper()} {how}"] = loops.envelope_margins(vehicle, sc, controller, values,
                                                                            scheduled=scheduled, plant_vehicle=plant)
        # the fixed design is what flies: its margins across the family are judged like the point's
        rev = dataclasses.replace(rev, checks=rev.checks + tuple(
            loops.envelope_checks(env[f"{controller.upper()} fixed"], _ENVELOPE_UNIT[sc.mode])))
    if schedule:
        rev = dataclasses.replace(rev, checks=rev.checks + (_schedule_check(controller, vehicle, sc, plant, out_dir),))
    measured = None
    if frequency:
        first = next(iter(analyses.values()))
        with _stage("measuring the design channels' nonlinear frequency response"):
            measured = loops.measure_design_channels(vehicle, sc, controller, first, plant_vehicle=plant)
    written = report.write_review_report(rev, analyses, out_dir, envelope=env,
                                         envelope_label=_ENVELOPE_LABEL[sc.mode], measured=measured,
                                         provenance={**prov, "envelope": envelope, "schedule": schedule,
                                                     "frequency": frequency})
    written += [out_dir / "schedule.json"] if schedule else []
    _print_review(rev, controller, sc, env, measured, as_json)
    click.echo(f"wrote {len(written)} files to {out_dir}/", err=True)
    if rev.status == "fail":
        sys.exit(1)


def _print_review(rev, controller: str, sc, env: dict | None, measured: dict | None, as_json: bool) -> None:
    """The review's checks (and the envelope and measured responses asked for) on stdout."""
    from .. import report

    if as_json:
        click.echo(json.dumps(report.jsonable(rev.summary()), indent=2))
    else:
        click.echo(f"{controller} design review, {sc.mode} ({sc.name}): {rev.status}")
        w = max(len(c.name) for c in rev.checks)
        for c in rev.checks:
            v = "" if c.value is None else _g(c.value, 4)
            click.echo(f"  {c.status:4s}  {c.phase:9s} {c.name:<{w}s}  {v:>10s}  {c.limit}")
            if c.status != "pass":
                click.echo(f"  {'':4s}  {'':9s} {'':<{w}s}  {'':>10s}  {c.detail}")
        for design, rows in (env or {}).items():
            click.echo(f"  envelope, {design} ({_ENVELOPE_LABEL[sc.mode]}; disk margins: loop-at-a-time inputs / "
                       "all inputs / all outputs)" + ("" if design.endswith("fixed") else ", not judged: a what-if"))
            for r in rows:
                dm = " / ".join(_g(float(r[k]), 3) for k in ("input_disk_margin", "multiloop_input_disk_margin",
                                                             "multiloop_output_disk_margin"))
                click.echo(f"    {_g(r['value'], 4):>6s}  {r['phase'] or '-':9s} {r['verdict']:10s}  {dm}"
                           + (f"  ({r['reason']})" if r["reason"] else ""))
        for inp, r in (measured or {}).items():
            lim = ", ".join(f"{o}: {'beyond ' + _g(max(r.amplitudes), 3) if a is None else _g(a, 3)}"
                            for o, a in r.amplitude_limit().items())
            click.echo(f"  measured response to {inp}: 10 % departure from linear at amplitude {lim}")


def _schedule_check(controller: str, vehicle, sc, plant, out_dir: Path):
    """``review --schedule``: the gain schedule across the envelope, as one check (its rows
    printed and written to schedule.json)."""
    from .. import report
    from ..loops import ENVELOPE
    from ..loops.checks import Check
    from ..request import DesignRequest
    from ..robust import schedule as rsched

    req = DesignRequest.of(sc)
    speeds = rsched.dense_speeds(ENVELOPE["cruise"], 3)
    with _stage(f"the gain schedule at {len(speeds)} speeds"):
        c = rsched.check_schedule(vehicle, rsched.nominal_schedule(vehicle, req), req, speeds, plant_vehicle=plant)
    report.write_json(out_dir / "schedule.json", c.summary())
    w = c.worst
    click.echo(f"  gain schedule (nodes {', '.join(_g(v, 3) for v in c.nodes)} m/s): smallest loop-break disk "
               "margin / all inputs / all outputs", err=True)
    for r in c.rows:
        nums = " / ".join(_g(x, 3) for x in (r.min_break_margin, r.multiloop_input, r.multiloop_output))
        click.echo(f"    {_g(r.speed, 4):>6s} m/s  {r.verdict:10s}  {nums}  {r.min_break or r.reason}", err=True)
    detail = ("no speed analysed" if w is None else
              f"worst at {_g(w.speed, 4)} m/s, {w.min_break}; {len(c.rows)} speeds from {_g(c.rows[0].speed, 3)} "
              f"to {_g(c.rows[-1].speed, 3)} m/s")
    status = {"pass": "pass", "fail": "fail", "incomplete": "fail"}[c.verdict]
    if c.verdict == "incomplete":
        detail += "; incomplete: " + "; ".join(f"{_g(r.speed, 4)} m/s: {r.reason}" for r in c.rows
                                               if r.verdict == "incomplete")
    return Check("gain schedule: disk margin at every loop break", "cruise", status,
                 None if w is None else w.min_break_margin, f">= {c.floor} at every speed", detail)


def _robust_review(controller: str, vehicle, sc, robust_set: str, gains_file: Path | None, samples: int,
                   corners: int, seed: int, out_dir: Path, as_json: bool, prov: dict | None = None) -> None:
    """``review --robust``: the worst case over a design set and the robust stability margin."""
    from .. import report, robust
    from ..control.autopilot import load_gains

    build = {} if gains_file is None else {"gains": load_gains(str(gains_file))}
    with _stage(f"building the design set of {robust_set}"):
        ds = robust.design_set(robust_set, samples=samples, seed=seed, corners=corners)
    with _stage(f"closing the {controller} on {len(ds.members)} plants"):
        rv = robust.robust_review(controller, vehicle, sc, ds, **build)
    with _stage("searching the box for the robust stability margin"):
        sm = robust.stability_margin(controller, vehicle, sc, ds, review=rv, **build)
    summary = {**rv.summary(), "stability_margin": sm.summary(), "design": str(gains_file or "nominal"),
               "design_set_members": ds.summary()["members"], "provenance": prov}
    path = report.write_json(out_dir / "robust.json", summary)
    if as_json:
        click.echo(json.dumps(report.jsonable(summary), indent=2))
    else:
        verdict = {True: "stable on every plant", False: "UNSTABLE on some plant", None: "incomplete"}[rv.all_stable]
        click.echo(f"{controller} ({gains_file or 'nominal design'}) over {len(ds.members)} plants of {ds.name}, "
                   f"{sc.mode} ({sc.name}): {verdict}")
        for name, w in rv.worst().items():
            click.echo(f"  worst {name:32s} {_g(float(w['value']), 4):>10s}  on {w['member']} ({w['phase']})")
        k = ("at least " if sm.at_least else "") + _g(sm.k, 3)
        click.echo(f"  robust stability margin: {k} times the box"
                   + ("" if sm.at_least else f" (unstable at {sm.alternative} with the box scaled {_g(sm.k, 3)}x)")
                   + f"; {sm.evaluations} closed loops searched")
        for label in summary["members_failed"]:
            click.echo(f"  not analysed: {label}")
    click.echo(f"wrote {path}", err=True)
    if rv.all_stable is not True:
        sys.exit(1)
