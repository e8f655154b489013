"""``petrel-ctrl export``: a designed controller as a self-contained C99 library."""

from __future__ import annotations

import json
from importlib import resources
from pathlib import Path

import click

from .. import kinds
from ..request import DesignRequest
from ..scenario import Scenario
from .app import _PARAMS_HELP, _load, _provenance, _stage, main

__all__ = []

#: the scenario whose design request an export takes when only --mode is given
_DEFAULT_SCENARIO = {"cruise": "cruise_depth_heading", "glide": "glide_sawtooth"}
#: the kinds the C export covers so far
EXPORTED = ("pid", "lqi")


@main.command("export")
@click.argument("kind", type=click.Choice(kinds.NAMES))
@click.option("--mode", type=click.Choice(["cruise", "glide"]), default=None,
              help="Cruise or glide: the design request of the bundled cruise_depth_heading or glide_sawtooth "
                   "(default: the --scenario's mode).")
@click.option("--scenario", default=None,
              help="Scenario name or TOML file whose design request (trim, sample time, limits, glide band) "
                   "the exported controller is designed for.")
@click.option("--params", "params_file", type=click.Path(path_type=Path), help=_PARAMS_HELP)
@click.option("--gains", "gains_file", type=click.Path(path_type=Path),
              help="PID gains written by 'petrel-ctrl tune pid --out' (default: tune now).")
@click.option("--schedule", is_flag=True, help="Cruise only: the PID gain-scheduled on the measured speed.")
@click.option("--out", "out", type=click.Path(path_type=Path), required=True,
              help="The library's folder: new, empty, or an earlier export (replaced); never another folder.")
@click.option("--json", "as_json", is_flag=True, help="Print the manifest.")
def export_cmd(kind: str, mode: str | None, scenario: str | None, params_file: Path | None,
               gains_file: Path | None, schedule: bool, out: Path, as_json: bool) -> None:
    """Export a designed controller as C99 (CMake, no dynamic allocation) and build it.

    The folder gets include/petrel_autopilot.h (petrel_init, petrel_start, petrel_step:
    measurements and references in SI units and radians in, the six commands out),
    src/, CMakeLists.txt and manifest.json (the design, the parameter file's SHA-256, the
    code size and static memory measured by the build). Fly it in the workbench with
    'petrel-ctrl sim SCENARIO --sil DIR'. Needs cmake and a C compiler.
    """
    from ..control import autopilot
    from ..errors import ExportError
    from ..export import export_controller, toolchain
    from ..scenario import load_scenario

    if kind not in EXPORTED:
        raise ExportError(f"the C export covers {', '.join(EXPORTED)} so far; {kind} is not exported yet")
    if scenario is None:
        scenario = _DEFAULT_SCENARIO[mode or "cruise"]
    sc = load_scenario(scenario)
    if mode is not None and sc.mode != mode:
        raise click.BadParameter(f"scenario {sc.name} is a {sc.mode} scenario, not {mode}", param_hint="--mode")
    if schedule and sc.mode != "cruise":
        raise click.BadParameter("--schedule is for cruise (the glide autopilots switch their dive and climb "
                                 "designs)", param_hint="--schedule")
    if out.exists() and not out.is_dir():
        raise click.BadParameter(f"{out} is a file, not a folder", param_hint="--out")
    toolchain()  # before any design work: a machine without a compiler is told at once
    vehicle = _load(params_file)
    gains = autopilot.load_gains(str(gains_file)) if gains_file else None
    with _stage(f"designing the {kind} for {sc.name}" + (" (from the gains file)" if gains else "")):
        ctrl = kinds.get(kind).build(vehicle, sc, gains=gains, schedule=schedule)
    bundled = resources.files("petrel_ctrl") / "data" / "petrel.toml"
    prov = _provenance(kind=kind, scenario=scenario, params=params_file or Path(str(bundled)), gains=gains_file,
                       schedule=schedule)
    prov["design_request"] = {"mode": sc.mode, "dt_s": sc.dt, "pitch_bound_deg": _pitch_bound(sc)}
    with _stage(f"writing and building the C library in {out}"):
        built = export_controller(ctrl, out, prov)
    manifest = json.loads((out / "manifest.json").read_text("utf-8"))
    if as_json:
        click.echo(json.dumps(manifest, indent=2))
        return
    code, mem = built["code_bytes"], built["static_memory_bytes"]
    click.echo(f"{kind} {sc.mode} autopilot for {sc.name}, sample time {sc.dt:g} s, loops {', '.join(manifest['loops'])}")
    click.echo(f"  code: {code['text']} B text, {code['data']} B data, {code['bss']} B bss (static library, -O3)")
    click.echo(f"  static memory: {mem['controller_state']} B of controller state (the caller's struct), "
               f"{mem['design_constants']} B of design constants")
    click.echo(f"  dynamic allocation: {'none' if not built['dynamic_allocation'] else built['dynamic_allocation']}")
    click.echo(f"wrote {out}/ (include/, src/, CMakeLists.txt, manifest.json; built in {out}/build)", err=True)


def _pitch_bound(sc: Scenario) -> float:
    """The pitch bound [deg] every controller of ``sc`` flies under (the cruise depth loop's
    pitch-command limit; the glide's is not a loop's)."""
    return float(DesignRequest.of(sc).pitch_bound_deg)
