"""Building the report: run the sections, judge, write summary.json and the HTML page."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .. import analysis, report
from ..errors import InputError
from ..params import Vehicle
from .context import SENSORS, VALIDITY_THRESHOLD, _Context, _Run, format_number
from .sections import SECTIONS
from .verdict import headline, verdict

__all__ = ["ReportResult", "build", "sections_named"]


def sections_named(names: Sequence[str]) -> tuple[tuple[str, Callable[[_Context], None]], ...]:
    """The report's sections of these names (:data:`SECTIONS`' names), in the report's order:
    a part of the report, for a first look or a smoke test.  An :class:`InputError` names
    an unknown one and the sections there are."""
    known = [n for n, _ in SECTIONS]
    unknown = [n for n in names if n not in known]
    if unknown or not names:
        raise InputError(f"sections = {list(names)}: expected one or more of {known}")
    return tuple((n, f) for n, f in SECTIONS if n in names)


@dataclass
class ReportResult:
    """What :func:`build` produced: the summary, the files and any failed sections."""

    out_dir: Path
    summary: dict[str, Any]
    written: list[Path] = field(default_factory=list)
    failures: list[dict[str, str]] = field(default_factory=list)


def build(vehicle: Vehicle, out_dir: Path, *, quick: bool = False, progress: bool = True,
          sections: tuple[tuple[str, Callable[[_Context], None]], ...] | None = None,
          gains: dict[str, Any] | None = None) -> ReportResult:
    """Build the stability report into ``out_dir`` (see the module docstring).

    ``quick`` uses short families and fewer validity steps (for tests and a first look).
    ``gains`` (label -> a PID gains file, :class:`~petrel_ctrl.control.autopilot.AutopilotGains`,
    e.g. the robust design of ``tune pid --robust``): shown beside the nominal designs, in the
    PID section (its gains) and the closed loops (its loops at the bundled scenario's trim).
    ``sections`` replaces :data:`SECTIONS` (e.g. a subset).  A failing section is recorded in
    ``failures`` (and in the report); the rest is kept.
    """
    t_start = time.perf_counter()
    out_dir.mkdir(parents=True, exist_ok=True)
    run = _Run(out_dir, progress, total=10)
    S: dict[str, Any] = {
        "title": f"Stability report: {vehicle.name}, reading {vehicle.reading}",
        "vehicle": {"name": vehicle.name, "reading": vehicle.reading,
                    "description": vehicle.description,
                    "source": "Wang et al. (2011), China Ocean Eng. 25(1) 97-112, as reconstructed in docs/model.md"},
        "quick": quick, "sensors": list(SENSORS), "figures": {}, "families_failed": [],
        "reachability_scales": ", ".join(f"{v:g} {u}" for u, v in analysis.STATE_SCALES.items()),
        "validity_threshold_pct": 100 * VALIDITY_THRESHOLD,
    }
    ctx = _Context(vehicle, quick, out_dir, run, S, gains=dict(gains or {}))
    for name, section in SECTIONS if sections is None else sections:
        with run.section(name):
            section(ctx)
    # The verdict is computed from what was analysed, whatever failed above.
    S["verdict"] = verdict(ctx.families, ctx.points_modes, ctx.unanalysed)
    S["headline"] = headline(S["verdict"], S["loops"]["reviews"] if "loops" in S else None)
    S["failures"] = run.failures
    S["build_time_s"] = time.perf_counter() - t_start
    S["section_times_s"] = dict(run.times)
    run.bar.close()
    run.written.append(report.write_json(out_dir / "summary.json", S))
    run.written.append(_write_html(S, out_dir / "index.html"))
    return ReportResult(out_dir, S, run.written, run.failures)


def _write_html(summary: dict[str, Any], path: Path) -> Path:
    return report.render_html("stability.html", summary, path, {"num": format_number}, trim_blocks=True,
                              lstrip_blocks=True)
