"""Campaign results on disk: Parquet parts written as runs complete, read back as one table.

A results folder holds ``campaign.json`` (the campaign's text, origin, and the sample
count and duration it ran with, so ``report`` and ``rerun`` need nothing else) and
``runs/part-NNNNN.parquet``, each a batch of records.  A part is written whole to a
temporary name and renamed, so an interrupted campaign leaves only complete parts;
``--resume`` reads their case ids and runs the rest.
Records with different columns (PID and MPC events, a diverged run without metrics)
share one table with nulls where a record has no value.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from ..errors import CampaignError

__all__ = ["ResultStore", "read_results", "read_meta", "records", "rewrite_results"]

_META = "campaign.json"


class ResultStore:
    """Append-only Parquet results of one campaign (see the module docstring)."""

    def __init__(self, out_dir: Path, campaign_text: str, origin: str, *, resume: bool = False,
                 effective: dict[str, Any] | None = None) -> None:
        self.dir = Path(out_dir)
        self.runs = self.dir / "runs"
        meta = self.dir / _META
        existing = sorted(self.runs.glob("part-*.parquet")) if self.runs.is_dir() else []
        if existing and not resume:
            raise CampaignError(f"{self.dir} already holds results ({len(existing)} parts); use --resume to "
                                "finish that campaign, or another --out folder")
        if resume and meta.exists():
            old = json.loads(meta.read_text("utf-8"))
            if old.get("text") != campaign_text:
                raise CampaignError(f"--resume: {self.dir} holds results of a different campaign "
                                    f"({old.get('origin')!r}); its cases would not match")
            if old.get("effective") != (effective or {}):
                raise CampaignError(f"--resume: {self.dir} was run with {old.get('effective')}, not {effective}")
        self.runs.mkdir(parents=True, exist_ok=True)
        # effective: the values the run used where a caller overrode the file's (samples, duration)
        meta.write_text(json.dumps({"origin": origin, "text": campaign_text, "effective": effective or {}},
                                   indent=1), "utf-8")
        self._next = len(existing)

    def done(self) -> set[str]:
        """Case ids already recorded."""
        ids: set[str] = set()
        for p in sorted(self.runs.glob("part-*.parquet")):
            ids |= set(pq.read_table(p, columns=["case_id"]).column("case_id").to_pylist())
        return ids

    def write(self, batch: list[dict[str, Any]]) -> Path | None:
        """Write one batch of records as a part (atomically); None for an empty batch."""
        if not batch:
            return None
        path = self.runs / f"part-{self._next:05d}.parquet"
        _write_part(path, batch)
        self._next += 1
        return path


def _write_part(path: Path, batch: list[dict[str, Any]]) -> None:
    # every record's columns (from_pylist alone takes the first record's), nulls where absent
    keys = list(dict.fromkeys(k for rec in batch for k in rec))
    tmp = path.with_suffix(".tmp")
    pq.write_table(pa.Table.from_pylist([{k: rec.get(k) for k in keys} for rec in batch]), tmp)
    os.replace(tmp, path)


def rewrite_results(out_dir: Path, recs: list[dict[str, Any]], batch: int = 256) -> None:
    """Replace a results folder's runs by ``recs`` (e.g. with a column recomputed): written
    to a new folder, then swapped in, so an interruption leaves the old runs whole."""
    runs = Path(out_dir) / "runs"
    new, old = runs.with_name("runs.new"), runs.with_name("runs.old")
    shutil.rmtree(new, ignore_errors=True)
    new.mkdir()
    for k in range(0, len(recs), batch):
        _write_part(new / f"part-{k // batch:05d}.parquet", recs[k:k + batch])
    os.replace(runs, old)
    os.replace(new, runs)
    shutil.rmtree(old)


def _parts(out_dir: Path) -> list[Path]:
    parts = sorted((out_dir / "runs").glob("part-*.parquet"))
    if not (out_dir / _META).exists() or not parts:
        raise CampaignError(f"{out_dir}: not a campaign results folder (expected {_META} and runs/part-*.parquet)")
    return parts


def read_meta(out_dir: Path) -> dict[str, Any]:
    """The campaign metadata of a results folder (its text, origin, effective values)."""
    out_dir = Path(out_dir)
    _parts(out_dir)
    return json.loads((out_dir / _META).read_text("utf-8"))


def read_results(out_dir: Path) -> tuple[dict[str, Any], pa.Table]:
    """The campaign metadata and every recorded run (one table, nulls where absent)."""
    out_dir = Path(out_dir)
    table = pa.concat_tables([pq.read_table(p) for p in _parts(out_dir)], promote_options="permissive")
    return read_meta(out_dir), table


def records(table: pa.Table) -> list[dict[str, Any]]:
    """The table's rows as records, sorted by case id."""
    return sorted(table.to_pylist(), key=lambda r: r["case_id"])
