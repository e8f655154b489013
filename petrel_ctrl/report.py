"""Report writers: results in, files out (JSON metrics, Markdown/HTML, PNG figures).

Each writer takes a destination folder and returns the paths it wrote.  Nothing here
reads argv or the working directory (that is :mod:`petrel_ctrl.cli`'s business).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from . import plotting
from .paper import CASES, CaseResult, ValidationRow, validation_markdown
from .params import Vehicle

__all__ = ["write_json", "write_paper_report"]


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        if not np.isfinite(v):
            raise ValueError(f"non-finite number {v} cannot be written to JSON")
        return v
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def write_json(path: Path, data: Any) -> Path:
    """Write ``data`` as indented JSON (numpy scalars and arrays converted; NaN refused)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(_jsonable(data), indent=2) + "\n", encoding="utf-8")
    return path


def write_paper_report(
    vehicle: Vehicle, results: dict[str, CaseResult], rows: list[ValidationRow], out_dir: Path
) -> list[Path]:
    """Write the paper-reproduction report into ``out_dir``.

    Files: ``fig_<case>.png`` (time histories and 3-D track of each case as published),
    ``validation.json`` (a list of ``{case, quantity, unit, paper, model, rel_error, kind,
    reason}``) and ``validation.md`` (the same as a table).
    """
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for case, res in results.items():
        fig = plotting.sim_time_histories(vehicle, res.sim, f"Paper sec. {case}: {CASES[case].title}")
        path = out_dir / f"fig_{case.replace('.', '_')}.png"
        fig.savefig(path, dpi=110)
        plotting.close(fig)
        written.append(path)
    written.append(write_json(out_dir / "validation.json", [r.to_dict() for r in rows]))
    md = out_dir / "validation.md"
    md.write_text(validation_markdown(vehicle, rows), encoding="utf-8")
    written.append(md)
    return written
