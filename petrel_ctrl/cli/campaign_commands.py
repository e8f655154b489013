"""``petrel-ctrl campaign``: robustness campaigns (run, report, rerun, show)."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import click

from ..params import bundled_names
from .app import _controller_files, _out_dir, main

__all__: list[str] = []


@main.group("campaign")
def campaign_group() -> None:
    """Closed-loop Monte Carlo over the model's uncertainty (on Dask)."""


#: a campaign estimated above this much worker time needs --accept-cost [h]
COST_LIMIT_WORKER_H = 8.0


@campaign_group.command("run")
@click.argument("campaign_file")
@click.option("--out", "out_dir", type=click.Path(path_type=Path), default=None,
              help="Results folder (default: reports/campaigns/<name>).")
@click.option("--workers", type=click.IntRange(min=1), default=None,
              help="LocalCluster worker processes (default: one per core).")
@click.option("--scheduler", "address", default=None, help="Run on the Dask cluster at this scheduler address.")
@click.option("--serial", is_flag=True, help="Run in this process, no Dask (debugging).")
@click.option("--resume", is_flag=True, help="Finish the campaign in --out: only the missing cases run.")
@click.option("--limit", type=click.IntRange(min=1), default=None, help="Run at most this many missing cases.")
@click.option("--samples", type=click.IntRange(min=1, max=1_000_000), default=None,
              help="Override the file's samples per scenario (for the saltelli sampler its base sample N, "
                   "a power of 2; recorded with the results).")
@click.option("--gains", "gains_opts", multiple=True, metavar="CONTROLLER=FILE",
              help="Fly CONTROLLER (pid) with these gains (e.g. 'tune pid --robust --out') instead of its nominal "
                   "design; stored with the results (default folder reports/campaigns/<name>-<file stem>).")
@click.option("--sil", "sil_opts", multiple=True, metavar="CONTROLLER=DIR",
              help="Fly CONTROLLER (pid) as the generated C 'petrel-ctrl export' wrote to DIR (software in the loop); "
                   "the folder and its sources' hash are stored with the results (default folder "
                   "reports/campaigns/<name>-sil-<dir name>).")
@click.option("--compiled-plant", is_flag=True,
              help="Integrate the plant with CasADi's generated C (built once per parameter set; the same runs to "
                   "1e-12): sets $PETREL_CTRL_PLANT=compiled for this run's local workers (on a cluster, set it on "
                   "the workers).")
@click.option("--accept-cost", is_flag=True,
              help=f"Fly a campaign estimated at more than {COST_LIMIT_WORKER_H:g} worker-hours (refused otherwise).")
@click.option("--no-progress", is_flag=True, help="No progress bar on stderr.")
def run_cmd(campaign_file: str, out_dir: Path | None, workers: int | None, address: str | None, serial: bool,
            resume: bool, limit: int | None, samples: int | None, gains_opts: tuple[str, ...],
            sil_opts: tuple[str, ...], compiled_plant: bool, accept_cost: bool, no_progress: bool) -> None:
    """Run a campaign (a bundled NAME: robust_cruise, robust_glide; or a campaign file) and
    write its results, then its report."""
    from .. import campaign as cp

    c = cp.load_campaign(campaign_file)
    default = Path("reports/campaigns") / c.name
    suffix = ""
    if gains_opts:  # other designs' results are not the campaign's own either
        c = _with_gains(c, gains_opts)
        suffix += "".join(f"-{Path(o.partition('=')[2]).stem}" for o in gains_opts)
    if sil_opts:
        c = _with_sil(c, sil_opts)
        suffix += "".join(f"-sil-{Path(o.partition('=')[2]).name}" for o in sil_opts)
    if compiled_plant:
        _compiled_plant()
    if samples is not None and samples != c.samples:
        c = dataclasses.replace(c, samples=samples)
        suffix += f"-{samples}samples"  # a trial is not the campaign's own results
    default = default.with_name(c.name + suffix)
    cost = cp.cost_estimate(c, limit)
    if cost.worker_s > COST_LIMIT_WORKER_H * 3600 and not accept_cost:
        raise click.UsageError(f"{c.name}: {cost.describe()} (each kind's measured cost per simulated second), "
                               f"more than the {COST_LIMIT_WORKER_H:g} worker-hours a campaign starts without "
                               "asking: pass --accept-cost to fly it (on a cluster: --scheduler), or --limit N or "
                               "--samples N for a first look")
    target = out_dir or default
    if not resume and (target / "report" / "summary.json").exists() and not (target / "campaign.json").exists():
        raise click.BadParameter(f"{target} holds a campaign report but no campaign.json (a curated result, or "
                                 "another tool's): it is not overwritten; give another --out", param_hint="--out")
    out = _out_dir(target)
    if serial and (workers or address):
        raise click.BadParameter("--serial runs in this process: no --workers or --scheduler", param_hint="--serial")
    ex = cp.executor("serial" if serial else "dask", workers, address)
    r = cp.run_campaign(c, out, ex, resume=resume, progress=not no_progress, limit=limit)
    st = ", ".join(f"{k} {v}" for k, v in sorted(r.statuses.items())) or "nothing to run"
    click.echo(f"{c.name}: {r.ran} runs on {r.executor} in {r.wall_s:.1f} s ({st}); "
               f"{r.skipped} already recorded; {r.total} in the campaign")
    summary, written = cp.write_campaign_report(out)
    click.echo(f"results: {out}/runs/; report: {out / 'report' / 'index.html'}")


def _with_gains(c, opts: tuple[str, ...]):
    """The campaign with ``[gains]`` added to its text: each gains file's JSON object
    embedded, so the results folder holds what was flown (resume, rerun, report)."""
    from .. import campaign as cp
    from ..control.autopilot import gains_dict, load_gains

    if c.gains:
        raise click.BadParameter(f"{c.origin} has a [gains] table already: give the gains there or here, not both",
                                 param_hint="--gains")
    lines = ["", "[gains]  # added by campaign run --gains"]
    for ctrl, file in _controller_files(opts, "CONTROLLER=FILE, one per controller, e.g. pid=robust.json"):
        lines.append(f"{ctrl} = '''{json.dumps(gains_dict(load_gains(file)))}'''")
    text = c.text.rstrip("\n") + "\n" + "\n".join(lines) + "\n"
    base = None if c.origin.startswith("bundled:") else Path(c.origin).parent
    return cp.loads_campaign(text, c.origin, base)


def _with_sil(c, opts: tuple[str, ...]):
    """The campaign with ``[sil]`` added to its text: each export folder (absolute) and its
    sources' hash, so a resume refuses an export changed since."""
    from .. import campaign as cp
    from ..export import sources_hash

    if c.sil:
        raise click.BadParameter(f"{c.origin} has a [sil] table already: give the exports there or here, not both",
                                 param_hint="--sil")
    lines = ["", "[sil]  # added by campaign run --sil"]
    for ctrl, folder in _controller_files(opts, "CONTROLLER=DIR, one per controller, e.g. pid=exported_pid",
                                          option="--sil"):
        # sources_hash reads the folder's manifest: a folder that is no export is named there
        lines.append(f"{ctrl} = {{folder = {json.dumps(str(Path(folder).resolve()))}, "
                     f"sources_sha256 = \"{sources_hash(Path(folder))}\"}}")
    text = c.text.rstrip("\n") + "\n" + "\n".join(lines) + "\n"
    base = None if c.origin.startswith("bundled:") else Path(c.origin).parent
    return cp.loads_campaign(text, c.origin, base)


def _compiled_plant() -> None:
    """Fly this command's plants compiled (workers it starts inherit the setting); a
    machine without a C compiler is told now, before any run."""
    import os

    from ..codegen import c_compiler
    from ..errors import ExportError
    from ..flight import PLANT_CODE_ENV

    if c_compiler() is None:
        raise ExportError("--compiled-plant needs a C compiler ($CC, cc, gcc or clang) on the PATH; this machine "
                          "has none (the interpreted plant needs none: leave the option out)")
    os.environ[PLANT_CODE_ENV] = "compiled"


@campaign_group.command("report")
@click.argument("results", type=click.Path(path_type=Path, exists=True, file_okay=False))
@click.option("--out", "out_dir", type=click.Path(path_type=Path), default=None,
              help="Report folder (default: RESULTS/report).")
@click.option("--json", "as_json", is_flag=True, help="Print the summary's counts and groups as JSON.")
def report_cmd(results: Path, out_dir: Path | None, as_json: bool) -> None:
    """Write the report of a campaign's results folder."""
    from .. import campaign as cp
    from .. import report

    if out_dir is not None:
        _out_dir(out_dir)
    summary, written = cp.write_campaign_report(results, out_dir)
    if as_json:
        click.echo(json.dumps(report.jsonable({k: summary[k] for k in ("counts", "groups", "complete")}), indent=2))
        return
    c = summary["counts"]
    click.echo(f"{summary['campaign']['name']}: {c['recorded']}/{c['expected']} runs: {c['ok']} completed, "
               f"{c['diverged']} diverged, {c['error']} errors")
    for g in summary["groups"]:
        click.echo(f"  {g['scenario']:<22s} {g['controller']:<4s} {g['plant']:<24s} meets spec "
                   f"{100 * g['meets_spec_fraction']:5.1f} % of {g['runs']}; diverged {g['diverged']}")
    click.echo(f"report: {written[-1]}")


@campaign_group.command("rerun")
@click.argument("results", type=click.Path(path_type=Path, exists=True, file_okay=False))
@click.argument("case_id")
@click.option("--out", "out_dir", type=click.Path(path_type=Path), default=None,
              help="Folder for the run's figures and metrics (default: RESULTS/rerun/CASE_ID).")
def rerun_cmd(results: Path, case_id: str, out_dir: Path | None) -> None:
    """Re-run one recorded case exactly, compare with its record and write its figures."""
    from .. import campaign as cp
    from .. import report

    r = cp.rerun_case(results, case_id)
    out = _out_dir(out_dir or results / "rerun" / case_id)
    new, diff = r.record, r.differences
    if r.result is not None:
        g = r.scenario.glide
        report.write_closed_loop_report(r.plant, r.result, f"campaign case {case_id} (plant {r.case.plant})", out,
                                        (g.depth_top, g.depth_bottom) if g else None)
    report.write_json(out / "record.json", {"recorded": r.recorded, "rerun": new, "differences": diff})
    click.echo(f"{case_id}: {new['status']}; {new['spec_failures'] or 'met the spec'}")
    click.echo("the re-run reproduces the record exactly" if not diff else
               f"the re-run differs from the record in {len(diff)} values: {sorted(diff)[:5]}")
    click.echo(f"wrote {out}/")


@campaign_group.command("screen")
@click.argument("results", type=click.Path(path_type=Path, exists=True, file_okay=False))
@click.option("--serial", is_flag=True, help="Run in this process, no Dask.")
@click.option("--workers", type=click.IntRange(min=1), default=None, help="LocalCluster worker processes.")
def screen_cmd(results: Path, serial: bool, workers: int | None) -> None:
    """Run the linear screen again over every recorded case and update the records and report."""
    from .. import campaign as cp

    n = cp.rescreen(results, cp.executor("serial" if serial else "dask", workers))
    cp.write_campaign_report(results)
    click.echo(f"rescreened {n} cases; report: {results / 'report' / 'index.html'}")


@campaign_group.command("show")
@click.argument("name", type=click.Choice(bundled_names("campaigns")))
def show_cmd(name: str) -> None:
    """Print a bundled campaign file (to copy and edit)."""
    from .. import campaign as cp

    click.echo(cp.bundled_campaign_text(name), nl=False)
