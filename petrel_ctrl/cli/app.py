"""The ``petrel-ctrl`` group: errors turned into one-line messages, output-path checks, and
the ``paper`` and ``report`` commands."""

from __future__ import annotations

import json
import math
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import click

from .. import params
from ..errors import PetrelError

__all__ = ["main"]


_PARAMS_HELP = "Parameter file (TOML, layout of the bundled petrel.toml). Default: the bundled PETREL set."


def _load(params_file: Path | None) -> params.Vehicle:
    return params.load(params_file)


class _Group(click.Group):
    """Turn petrel-ctrl's own errors into a one-line message and exit status 2 (with
    ``--verbose``, the solver's account too); a command that fails leaves none of the
    output folders it created empty behind."""

    def invoke(self, ctx: click.Context) -> object:
        _CREATED.clear()
        try:
            return super().invoke(ctx)
        except PetrelError as exc:
            _remove_empty_created()
            click.echo(f"petrel-ctrl: error: {exc}", err=True)
            details = getattr(exc, "details", None)
            if details:
                if ctx.params.get("verbose"):
                    click.echo(f"petrel-ctrl: solver: {details}", err=True)
                else:
                    click.echo("petrel-ctrl: (run with --verbose for what the solver tried)", err=True)
            sys.exit(2)
        except BaseException as exc:  # a failure of any other kind (a success exits 0)
            if not (isinstance(exc, SystemExit) and exc.code in (0, None)):
                _remove_empty_created()
            raise
        finally:
            _CREATED.clear()


#: output folders this command created (``_out_dir``), outermost first
_CREATED: list[Path] = []


def _remove_empty_created() -> None:
    """Remove the folders this command created that are still empty (innermost first);
    a folder holding anything, or one that existed before, is left as it is."""
    for p in reversed(_CREATED):
        try:
            if p.is_dir() and not any(p.iterdir()):
                p.rmdir()
        except OSError:
            pass


@click.group(cls=_Group)
@click.version_option(package_name="petrel-ctrl")
@click.option("--verbose", is_flag=True, help="On a failure, also print what the solvers tried.")
def main(verbose: bool) -> None:
    """Control-design and linear-analysis workbench for the PETREL underwater glider.

    Units on the command line: SI, with every angle in degrees (options ending -deg);
    JSON output is SI with angles in radians, as the Python API, except where a key ends
    in _deg (degrees, as it says).
    """


@main.command("paper")
@click.option("--params", "params_file", type=click.Path(path_type=Path), help=_PARAMS_HELP)
@click.option("--out", "out_dir", type=click.Path(path_type=Path), default=Path("reports/paper"),
              show_default=True, help="Folder for figures and the validation table.")
@click.option("--json", "as_json", is_flag=True, help="Print the validation list as JSON on stdout.")
def paper_cmd(params_file: Path | None, out_dir: Path, as_json: bool) -> None:
    """Reproduce the paper's section-4 simulations and write the validation table."""
    from .. import paper, report

    _out_dir(out_dir)
    vehicle = _load(params_file)
    with _stage("simulating the paper's section-4 cases"):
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
@click.option("--sections", default=None, metavar="NAMES",
              help="Build only these sections (comma-separated names, e.g. 'trim families,modes'); the verdict "
                   "then says what was not analysed.")
@click.option("--gains", "gains_opts", multiple=True, metavar="pid=FILE",
              help="Show this PID gains file's design (e.g. 'tune pid --robust --out') beside the nominal one, "
                   "in the PID and closed-loop sections.")
@click.option("--no-progress", is_flag=True, help="No progress bar on stderr.")
def report_cmd(params_file: Path | None, out_dir: Path, quick: bool, sections: str | None,
               gains_opts: tuple[str, ...], no_progress: bool) -> None:
    """Trim across the envelope, linearise, analyse and write the stability report."""
    from .. import stability_report
    from ..control.autopilot import load_gains

    gains = {Path(file).stem: load_gains(file)
             for _, file in _controller_files(gains_opts, "pid=FILE (a PID gains file)", kinds=("pid",), unique=False)}

    chosen = None if sections is None else stability_report.sections_named(
        [n.strip() for n in sections.split(",") if n.strip()])
    _out_dir(out_dir)
    vehicle = _load(params_file)
    res = stability_report.build(vehicle, out_dir, quick=quick, progress=not no_progress, sections=chosen,
                                 gains=gains)
    head = res.summary.get("headline")
    click.echo(f"{head['status'].upper()}: {head['text']}" if head else "no verdict (see failures)")
    for f in (head or {}).get("failed", []):
        value = "not computed" if f["value"] is None else _g(f["value"], 3)
        click.echo(f"  failed: {f['controller']} {f['mode']}, {f['phase']}: {f['check']} = {value} (limit: {f['limit']})")
    click.echo(f"report: {out_dir / 'index.html'} ({len(res.written)} files, "
               f"{res.summary['build_time_s']:.1f} s)")
    if res.failures:
        for f in res.failures:
            click.echo(f"petrel-ctrl: error: section '{f['section']}' failed: {f['error']}", err=True)
        sys.exit(1)


@contextmanager
def _stage(what: str) -> Iterator[None]:
    """Say on stderr what a long step is doing, and how long it took (a command's progress
    where no bar can count: a design, a fit, a review)."""
    click.echo(f"petrel-ctrl: {what} ...", err=True)
    t0 = time.perf_counter()
    yield
    click.echo(f"petrel-ctrl: {what}: done in {time.perf_counter() - t0:.1f} s", err=True)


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


_FORCE_HELP = "Replace the --out file if it exists (without it, an existing file is refused)."


def _design_set_options(f):
    """The design set's size options of ``tune pid --robust`` and ``review --robust``."""
    f = click.option("--set-corners", type=click.IntRange(0, 1000), default=2, show_default=True,
                     help="With --robust: box corners per alternative.")(f)
    return click.option("--set-samples", type=click.IntRange(0, 1000), default=8, show_default=True,
                        help="With --robust: box samples per alternative.")(f)


def _controller_files(opts: tuple[str, ...], expected: str, *, kinds: tuple[str, ...] | None = None,
                      unique: bool = True, option: str = "--gains") -> list[tuple[str, str]]:
    """``--gains CONTROLLER=FILE`` options as (controller, file) pairs: each well formed, a
    controller among ``kinds`` (if given), and (``unique``) one per controller; else the
    option is refused, saying ``expected``."""
    out: list[tuple[str, str]] = []
    for o in opts:
        ctrl, eq, file = o.partition("=")
        if (not eq or not ctrl or not file or (unique and ctrl in dict(out))
                or (kinds is not None and ctrl not in kinds)):
            raise click.BadParameter(f"{o!r}: expected {expected}", param_hint=option)
        out.append((ctrl, file))
    return out


def _out_file(path: Path, suffixes: tuple[str, ...], inputs: dict[str, Any] | None = None,
              force: bool = False) -> Path:
    """Check an output file name before any work: its suffix, a folder it can go in, that it
    is none of the command's ``inputs`` (option name -> path or None: an output never
    overwrites what the command reads, even with ``force``), and that it does not exist
    unless ``force`` (the one convention of every command that writes a file)."""
    for option, given in (inputs or {}).items():
        # the same existing file (path exists, and resolves to the input's path)
        if given is not None and path.exists() and path.resolve() == Path(given).resolve():
            raise click.BadParameter(f"{path} is the command's {option} input: the output would overwrite it; "
                                     "give another file name", param_hint="--out")
    if path.suffix not in suffixes:
        raise click.BadParameter(f"{path}: expected a file name ending {' or '.join(suffixes)}", param_hint="--out")
    if path.is_dir():
        raise click.BadParameter(f"{path} is a folder; give a file name", param_hint="--out")
    if path.exists() and not force:
        raise click.BadParameter(f"{path} exists: it is not replaced without --force", param_hint="--out")
    _out_dir(path.parent)
    return path


def _out_dir(path: Path) -> Path:
    """Check (and make) an output folder before any work: not a file, nor under one."""
    for p in (path, *path.parents):
        if p.exists() and not p.is_dir():
            raise click.BadParameter(f"{path}: {p} is a file, not a folder", param_hint="--out")
    missing = [p for p in (path, *path.parents) if not p.exists()]
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise click.BadParameter(f"{path}: cannot create the folder: {exc.strerror}", param_hint="--out") from None
    _CREATED.extend(reversed(missing))  # outermost first
    return path


def _provenance(**inputs: Path | str | bool | float | None) -> dict[str, Any]:
    """What produced an output: each input file (option -> its path and SHA-256; a bundled
    name as given; None where the default was used), the flags and values given, and the
    code version.  Written into the output's metadata (metrics.json, review.json)."""
    import hashlib

    from .. import __version__

    out: dict[str, Any] = {"code_version": __version__}
    for name, value in inputs.items():
        if isinstance(value, Path) or (isinstance(value, str) and Path(value).is_file()):
            path = Path(value)
            # a file that is not there is the command's own error to give, after this
            digest = hashlib.sha256(path.read_bytes()).hexdigest() if path.is_file() else None
            out[name] = {"path": str(path), "sha256": digest}
        else:
            out[name] = value
    return out


def _run_tag(prov: dict[str, Any], files: tuple[str, ...], flags: tuple[str, ...] = ()) -> str:
    """A folder-name suffix that tells runs with other inputs apart: ``-<option>-<file
    stem>-<6 hex of its hash>`` per input file given, ``-<flag>`` per flag set; '' for the
    defaults (so the nominal run keeps its plain name)."""
    tag = ""
    for name in files:
        v = prov.get(name)
        if isinstance(v, dict) and v["sha256"] is not None:
            tag += f"-{name.replace('_', '-')}-{Path(v['path']).stem}-{v['sha256'][:6]}"
    for name in flags:
        if prov.get(name):
            tag += f"-{name.replace('_', '-')}"
    return tag


def _g(v: float, digits: int = 5) -> str:
    """A number to the model's precision: |v| below 1e-9 (round-off of a symmetric trim,
    far below any tolerance of the model) is 0, with no '-0'."""
    if abs(v) < 1e-9:
        return "0"
    return f"{v:.{digits}g}"
