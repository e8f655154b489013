"""The ``petrel-ctrl`` command line (the only code that touches argv, paths and cwd)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import click

from . import paper, params, report
from .errors import PetrelError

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


if __name__ == "__main__":  # pragma: no cover
    main()
