"""``petrel-ctrl mission`` (fly a hybrid mission) and ``petrel-ctrl plan`` (the mode planner)."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import click

from .. import kinds
from .app import _PARAMS_HELP, _g, _load, _out_dir, _provenance, _run_tag, main

__all__: list[str] = []


@main.command("mission")
@click.argument("mission_file")
@click.option("--controller", type=click.Choice(kinds.NAMES), default=None,
              help="Fly every leg with this controller. Default: each leg's own (the file's).")
@click.option("--params", "params_file", type=click.Path(path_type=Path), help=_PARAMS_HELP)
@click.option("--plant-params", "plant_file", type=click.Path(path_type=Path),
              help="Fly this plant instead of the design model (e.g. the other reading).")
@click.option("--max-duration", type=click.FloatRange(1.0, 172800.0), default=36000.0, show_default=True,
              help="Stop with an error if the mission is not done by then [s].")
@click.option("--out", "out_dir", type=click.Path(path_type=Path), default=None,
              help="Folder for index.html, metrics.json, timeseries.csv and the figures "
                   "[default: reports/missions/<name>_<controller>[-<input>-<file stem>-<hash>...]].")
@click.option("--json", "as_json", is_flag=True, help="Print the metrics as JSON on stdout.")
@click.option("--no-progress", is_flag=True, help="No progress bar on stderr.")
def mission_cmd(mission_file: str, controller: str | None, params_file: Path | None, plant_file: Path | None,
                max_duration: float, out_dir: Path | None, as_json: bool, no_progress: bool) -> None:
    """Fly a mission: a bundled one (survey_lawnmower, transit_against_current,
    glide_then_sprint) or a mission TOML file."""
    from tqdm import tqdm

    from .. import report
    from ..mission import STATES, load_mission, run_mission

    m = load_mission(mission_file)
    vehicle = _load(params_file)
    plant = _load(plant_file) if plant_file else None
    tag = controller or "+".join(sorted({lg.controller for lg in m.legs}))
    prov = _provenance(mission=mission_file, controller=controller, params=params_file, plant_params=plant_file,
                       max_duration_s=max_duration)
    tag += _run_tag(prov, ("mission", "params", "plant_params"))  # another plant never replaces the nominal run
    out_dir = _out_dir(out_dir or Path("reports/missions") / f"{m.name}_{tag}")
    with tqdm(desc=m.name, unit="s sim", file=sys.stderr, leave=False, disable=no_progress,
              bar_format="{desc}: {n:.0f} s simulated [{elapsed}]") as bar:
        res = run_mission(vehicle, m, plant=plant, controller=controller, max_duration=max_duration,
                          progress=None if no_progress else lambda t, _: bar.update(t - bar.n))
    written = report.write_mission_report(res, m, out_dir, STATES, provenance=prov)
    mt = res.metrics
    if as_json:
        click.echo(json.dumps(report.jsonable(report.mission_summary(res, m)), indent=2))
    else:
        e = mt["energy_J"]
        click.echo(f"mission {m.name} ({res.controller}): {_g(mt['duration_s'], 5)} s, "
                   f"{_g(mt['distance_over_ground_m'], 4)} m over ground, {_g(e['total'] / 1000, 4)} kJ "
                   f"({_g(mt['cost_of_transport_J_per_m'], 3)} J/m; {_g(mt['range_on_battery_km'], 3)} km on the battery)")
        click.echo("  energy [kJ]: " + ", ".join(f"{k} {_g(v / 1000, 3)}" for k, v in e.items() if k != "total"))
        for mode, v in mt["by_mode"].items():
            per_km = v["energy_per_km_J"]
            click.echo(f"  {mode:8s} {_g(v['duration_s'], 5):>7s} s  {_g(v['distance_m'], 4):>6s} m  "
                       f"{'—' if not math.isfinite(per_km) else _g(per_km / 1000, 3):>6s} kJ/km")
        for c in mt["mode_changes"]:
            click.echo(f"  {c['kind']:18s} at {_g(c['t_start'], 5):>6s} s: {_g(c['duration_s'], 3)} s, "
                       f"depth {c['depth_change_m']:+.1f} m, {_g(c['energy_J'], 3)} J"
                       + ("  (timed out)" if c.get("timed_out") else ""))
        for w in mt["waypoints"]:
            click.echo(f"  waypoint {w['waypoint']} ({w['label']}): " + _waypoint_verdict(w))
        g = mt["surface_guard"]
        if g["min_depth_m"] > 0:
            click.echo(f"  surface guard ({_g(g['min_depth_m'], 3)} m): " + (
                f"ABOVE IT {g['excursions']} time(s), {_g(g['time_above_s'], 4)} s in all, shallowest "
                f"{_g(g['shallowest_m'], 3)} m" if g["excursions"] else
                f"held, shallowest {_g(g['shallowest_m'], 3)} m outside ascents and surface holds"))
        c = mt["current_estimate_ne"]
        click.echo(f"  current estimate N {c[0]:+.3f}, E {c[1]:+.3f} m/s from {len(mt['current_intervals'])} "
                   "underwater interval(s)")
        for ev in res.events:
            click.echo(f"  event at {_g(ev['t'], 5)} s: {ev['event']}")
    click.echo(f"wrote {len(written)} files to {out_dir}/", err=True)


def _waypoint_verdict(w: dict) -> str:
    """A waypoint's line: reached (the true track inside its radius) or missed by how much,
    and what the navigation estimate said."""
    r, c, e = _g(w["acceptance_radius_m"], 3), _g(w["closest_true_m"], 3), _g(w["navigation_error_m"], 3)
    if w["reached"]:
        return f"reached at {_g(w['t'], 5)} s (closest true approach {c} m, inside its {r} m radius)"
    said = "called it reached" if w["reached_by_navigation"] else "passed it abeam"
    return (f"MISSED by {c} m (closest true approach; its radius is {r} m): the navigation estimate, {e} m off, "
            f"{said} at {_g(w['t'], 5)} s")


@main.command("plan")
@click.option("--current", "current_speed", type=float, default=0.0, show_default=True,
              help="Current speed [m/s], 0 to 1.")
@click.option("--current-direction-deg", type=float, default=180.0, show_default=True,
              help="Direction the current flows toward [deg, clockwise from north].")
@click.option("--heading-deg", type=float, default=0.0, show_default=True,
              help="The course to make good over ground [deg].")
@click.option("--depth-top", type=float, default=10.0, show_default=True, help="Glide yo band top [m].")
@click.option("--depth-bottom", type=float, default=100.0, show_default=True, help="Glide yo band bottom [m].")
@click.option("--params", "params_file", type=click.Path(path_type=Path), help=_PARAMS_HELP)
@click.option("--out", "out_dir", type=click.Path(path_type=Path), default=None,
              help="Also write plan.json and the energy-per-km map (head currents 0-0.4 m/s) to this folder.")
@click.option("--json", "as_json", is_flag=True, help="Print the plan as JSON on stdout.")
def plan_cmd(current_speed: float, current_direction_deg: float, heading_deg: float, depth_top: float,
             depth_bottom: float, params_file: Path | None, out_dir: Path | None, as_json: bool) -> None:
    """The mode (glide or thrust) and setting with the least energy per km over ground."""
    from .. import report
    from ..mission.planner import plan

    vehicle = _load(params_file)
    p = plan(vehicle, current_speed, current_direction_deg, heading_deg, depth_top=depth_top,
             depth_bottom=depth_bottom)
    if out_dir is not None:
        _out_dir(out_dir)
        report.write_plan_report(vehicle, p, out_dir, depth_top, depth_bottom)
    if as_json:
        click.echo(json.dumps(report.jsonable(p.as_dict()), indent=2))
        return
    click.echo(f"current {_g(current_speed, 3)} m/s toward {_g(current_direction_deg, 4)} deg, course "
               f"{_g(heading_deg, 4)} deg, glide band {_g(depth_top, 4)}-{_g(depth_bottom, 4)} m")
    if p.best is None:
        click.echo("recommendation: none: no mode makes way against this current")
        sys.exit(1)

    def line(o) -> str:
        what = (f"cruise at {_g(o.setting, 3)} m/s" if o.mode == "cruise"
                else f"glide at {_g(o.setting, 3)} deg, m0 {_g(o.m0, 2)} kg")
        e = "no way made" if not o.feasible else f"{_g(o.energy_per_km_J / 1000, 4)} kJ/km"
        return (f"{what}: {_g(o.speed_water, 3)} m/s through the water, {_g(o.ground_speed, 3)} m/s made good, "
                f"{_g(o.power_W, 3)} W, {e}")

    click.echo(f"recommendation: {line(p.best)}")
    for label, o in (("best cruise", p.best_cruise), ("best glide", p.best_glide)):
        click.echo(f"  {label}: {line(o) if o else 'none makes way'}")
    x = p.crossover_head_current
    click.echo("  thrust beats glide against head currents above "
               + ("0 m/s (always)" if x == 0 else "1 m/s (never below it)" if math.isnan(x) else f"{x:.3f} m/s"))
