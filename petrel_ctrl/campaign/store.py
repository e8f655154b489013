"""Campaign results on disk: Parquet parts written as runs complete, read back as one table.

A results folder holds ``campaign.json`` (the campaign's text, origin, the sample count and
duration it ran with, so ``report`` and ``rerun`` need nothing else, and the campaign's
hash) and ``runs/part-NNNNN.parquet``, each a batch of records.  The store protects what it
holds:

* **one writer**: a run holds ``runs/.writer.lock`` (its pid, host and start); a second
  run into the same folder is refused while that process lives;
* **whole parts, never overwritten**: a part is written to a temporary name and linked to
  a part name no part has (the next after the highest), so an interrupted campaign leaves
  only complete parts, and a missing part is never written over;
* **checked parts**: each part carries, in its Parquet metadata, the campaign's hash
  (:func:`campaign_hash`: its text, the effective sample count and duration, the code
  version) and a SHA-256 of its records; reading or resuming names a part that cannot be
  read, has no ``case_id``, fails its checksum, belongs to another campaign, or repeats a
  case another part holds;
* **one schema**: records with different columns (PID and MPC events, a diverged run
  without metrics) are nulls where a record has no value, and when a run ends every part
  is brought to the one schema, so ``pyarrow.parquet.read_table("<folder>/runs")`` (and
  ``pandas.read_parquet``) read the campaign as :func:`read_results` does.

Parts written before the checks existed (no metadata) are read as they are.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
import shutil
import socket
import time
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from ..errors import CampaignError

__all__ = ["ResultStore", "read_results", "read_meta", "records", "rewrite_results", "campaign_hash",
           "unify_parts"]

_META = "campaign.json"
_LOCK = ".writer.lock"
_HASH_KEY, _SUM_KEY = b"petrel_ctrl.campaign_hash", b"petrel_ctrl.records_sha256"
_PART = re.compile(r"^part-(\d+)\.parquet$")


def campaign_hash(text: str, effective: dict[str, Any] | None) -> str:
    """What makes a campaign's records: its text, the effective values it ran with (samples,
    duration) and the code version, as a SHA-256 hex digest."""
    from .. import __version__

    blob = json.dumps({"text": text, "effective": effective or {}, "version": __version__}, sort_keys=True)
    return hashlib.sha256(blob.encode("utf-8")).hexdigest()


def _digest(table: pa.Table) -> str:
    """SHA-256 of a table's records (canonical JSON of its rows, floats by repr)."""
    rows = table.to_pylist()
    blob = json.dumps(rows, sort_keys=True, default=repr, allow_nan=True)
    return hashlib.sha256(blob.encode("utf-8")).hexdigest()


def _atomic_text(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text, "utf-8")
    os.replace(tmp, path)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process: alive
        return True
    return True


class ResultStore:
    """Append-only Parquet results of one campaign (see the module docstring); a context
    manager that releases its writer's lock on exit (:meth:`close`)."""

    def __init__(self, out_dir: Path, campaign_text: str, origin: str, *, resume: bool = False,
                 effective: dict[str, Any] | None = None) -> None:
        self.dir = Path(out_dir)
        self.runs = self.dir / "runs"
        self.hash = campaign_hash(campaign_text, effective)
        self._lock: Path | None = None
        meta = self.dir / _META
        existing = _part_paths(self.runs)
        if existing and not resume:
            raise CampaignError(f"{self.dir} already holds results ({len(existing)} parts); use --resume to "
                                "finish that campaign, or another --out folder")
        self.runs.mkdir(parents=True, exist_ok=True)
        self._acquire()
        try:
            if resume and meta.exists():
                old = _load_meta(self.dir)
                if old.get("text") != campaign_text:
                    raise CampaignError(f"--resume: {self.dir} holds results of a different campaign "
                                        f"({old.get('origin')!r}); its cases would not match")
                if old.get("effective") != (effective or {}):
                    raise CampaignError(f"--resume: {self.dir} was run with {old.get('effective')}, not {effective}")
            self._ids = _check_parts(existing, self.hash)[0]
            # effective: the values the run used where a caller overrode the file's (samples, duration)
            _atomic_text(meta, json.dumps({"origin": origin, "text": campaign_text, "effective": effective or {},
                                           "hash": self.hash}, indent=1))
        except BaseException:
            self.close()
            raise
        self._next = 1 + max((int(_PART.match(p.name).group(1)) for p in existing), default=-1)
        self.parts_found = len(existing)

    def _acquire(self) -> None:
        lock = self.runs / _LOCK
        mine = json.dumps({"pid": os.getpid(), "host": socket.gethostname(), "since": time.time()})
        for _ in range(2):
            try:
                fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                try:
                    held = json.loads(lock.read_text("utf-8"))
                    pid, host = int(held["pid"]), str(held["host"])
                except (OSError, ValueError, KeyError, TypeError):
                    held, pid, host = {}, -1, "?"
                if host == socket.gethostname() and pid > 0 and not _alive(pid):
                    lock.unlink(missing_ok=True)  # its writer is gone (killed): the lock is stale
                    continue
                since = held.get("since")
                when = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(since)) if isinstance(since, (int, float)) \
                    and math.isfinite(since) else "an unknown time"
                raise CampaignError(f"{self.dir} is being written by another campaign run (pid {pid} on {host}, "
                                    f"since {when}); wait for it to end, or remove {lock} if no run is alive") from None
            with os.fdopen(fd, "w", encoding="utf-8") as f:
                f.write(mine)
            self._lock = lock
            return
        raise CampaignError(f"{lock}: could not take the writer's lock")

    def close(self) -> None:
        """Release the writer's lock (idempotent)."""
        if self._lock is not None:
            self._lock.unlink(missing_ok=True)
            self._lock = None

    def __enter__(self) -> ResultStore:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def done(self) -> set[str]:
        """Case ids already recorded (in parts that passed their checks)."""
        return set(self._ids)

    def write(self, batch: list[dict[str, Any]]) -> Path | None:
        """Write one batch of records as a new part (atomically, under a name no part has);
        None for an empty batch."""
        if not batch:
            return None
        path = self.runs / f"part-{self._next:05d}.parquet"
        _write_part(path, batch, self.hash, clobber=False)
        self._next += 1
        self._ids |= {r["case_id"] for r in batch}
        return path

    def unify(self) -> int:
        """Bring every part to one schema (:func:`unify_parts`); the parts rewritten."""
        return unify_parts(self.runs, self.hash)


def _part_paths(runs: Path) -> list[Path]:
    if not runs.is_dir():
        return []
    return sorted((p for p in runs.iterdir() if _PART.match(p.name)), key=lambda p: int(_PART.match(p.name).group(1)))


def _write_table(path: Path, table: pa.Table, chash: str | None, *, clobber: bool) -> None:
    meta = {_SUM_KEY: _digest(table).encode()}
    if chash is not None:
        meta[_HASH_KEY] = chash.encode()
    table = table.replace_schema_metadata(meta)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    pq.write_table(table, tmp)
    if clobber:
        os.replace(tmp, path)
        return
    try:
        os.link(tmp, path)  # fails if a part of that name exists: never written over
    except FileExistsError:
        tmp.unlink(missing_ok=True)
        raise CampaignError(f"{path} exists: a part is never written over (another run writes this folder?)") from None
    tmp.unlink()


def _write_part(path: Path, batch: list[dict[str, Any]], chash: str | None = None, *, clobber: bool = True) -> None:
    # every record's columns (from_pylist alone takes the first record's), nulls where absent
    keys = list(dict.fromkeys(k for rec in batch for k in rec))
    _write_table(path, pa.Table.from_pylist([{k: rec.get(k) for k in keys} for rec in batch]), chash, clobber=clobber)


def _read_part(path: Path, chash: str | None) -> pa.Table:
    """A part read and checked (module docstring); a CampaignError names what is wrong."""
    try:
        table = pq.read_table(path)
    except Exception as exc:  # noqa: BLE001  pyarrow's errors for a broken file are many
        raise CampaignError(f"{path}: not a readable Parquet part ({type(exc).__name__}: {exc})") from None
    if "case_id" not in table.column_names:
        raise CampaignError(f"{path}: a part without a case_id column (columns: {table.column_names[:8]})")
    if not pa.types.is_string(table.schema.field("case_id").type) and not pa.types.is_large_string(
            table.schema.field("case_id").type):
        raise CampaignError(f"{path}: its case_id column is {table.schema.field('case_id').type}, not text")
    meta = table.schema.metadata or {}
    if _SUM_KEY in meta and meta[_SUM_KEY].decode() != _digest(table.replace_schema_metadata(None)):
        raise CampaignError(f"{path}: its records fail their checksum (the part was changed or damaged)")
    if chash is not None and _HASH_KEY in meta and meta[_HASH_KEY].decode() != chash:
        raise CampaignError(f"{path}: the records of another campaign (hash {meta[_HASH_KEY].decode()[:12]}, "
                            f"this campaign's {chash[:12]}: another text, sample count, duration or code version)")
    return table


def _check_parts(parts: list[Path], chash: str | None) -> tuple[set[str], list[pa.Table]]:
    """The case ids of ``parts`` and their tables, every part checked and no case in two parts."""
    seen: dict[str, Path] = {}
    tables = []
    for p in parts:
        t = _read_part(p, chash)
        for cid in t.column("case_id").to_pylist():
            if cid in seen:
                raise CampaignError(f"{p}: case {cid!r} is also in {seen[cid].name}: a record twice (two runs wrote "
                                    "this folder?); keep one of the parts")
            seen[cid] = p
        tables.append(t.replace_schema_metadata(None))
    return set(seen), tables


def unify_parts(runs: Path, chash: str | None = None) -> int:
    """Rewrite the parts in ``runs`` that lack a column another part has, or hold it with
    another type, to the one (permissively promoted) schema; the number rewritten."""
    parts = _part_paths(Path(runs))
    if len(parts) < 2:
        return 0
    schemas = [pq.read_schema(p).remove_metadata() for p in parts]
    target = pa.unify_schemas(schemas, promote_options="permissive")
    n = 0
    for p, sch in zip(parts, schemas):
        if sch.equals(target):
            continue
        t = pq.read_table(p)
        meta = t.schema.metadata or {}
        cols = [t.column(f.name).cast(f.type) if f.name in t.column_names else pa.nulls(len(t), f.type)
                for f in target]
        h = meta.get(_HASH_KEY)
        _write_table(p, pa.Table.from_arrays(cols, schema=target), h.decode() if h else chash, clobber=True)
        n += 1
    return n


def rewrite_results(out_dir: Path, recs: list[dict[str, Any]], batch: int = 256) -> None:
    """Replace a results folder's runs by ``recs`` (e.g. with a column recomputed): written
    to a new folder, then swapped in, so an interruption leaves the old runs whole.  The
    temporary folders have names of their own (a folder of the user's beside ``runs/`` is
    never touched: ``runs.new`` and ``runs.old`` once were, and deleted)."""
    import tempfile

    runs = Path(out_dir) / "runs"
    chash = _load_meta(Path(out_dir)).get("hash")
    new = Path(tempfile.mkdtemp(prefix=".runs-new-", dir=out_dir))
    old = new.with_name(new.name.replace(".runs-new-", ".runs-old-"))
    for k in range(0, len(recs), batch):
        _write_part(new / f"part-{k // batch:05d}.parquet", recs[k:k + batch], chash)
    unify_parts(new, chash)
    os.replace(runs, old)
    os.replace(new, runs)
    shutil.rmtree(old)


def _parts(out_dir: Path) -> list[Path]:
    parts = _part_paths(out_dir / "runs")
    if not (out_dir / _META).exists() or not parts:
        raise CampaignError(f"{out_dir}: not a campaign results folder (expected {_META} and runs/part-*.parquet)")
    return parts


def _load_meta(out_dir: Path) -> dict[str, Any]:
    path = out_dir / _META
    try:
        meta = json.loads(path.read_text("utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise CampaignError(f"{path}: not a readable campaign.json ({type(exc).__name__}: {exc})") from None
    if not isinstance(meta, dict) or not isinstance(meta.get("text"), str) or not isinstance(meta.get("origin"), str):
        raise CampaignError(f"{path}: expected an object with the campaign's 'text' and 'origin'")
    return meta


def read_meta(out_dir: Path) -> dict[str, Any]:
    """The campaign metadata of a results folder (its text, origin, effective values, hash)."""
    out_dir = Path(out_dir)
    _parts(out_dir)
    return _load_meta(out_dir)


def read_results(out_dir: Path) -> tuple[dict[str, Any], pa.Table]:
    """The campaign metadata and every recorded run (one table, nulls where absent), each
    part checked (module docstring)."""
    out_dir = Path(out_dir)
    parts = _parts(out_dir)
    meta = _load_meta(out_dir)
    _, tables = _check_parts(parts, meta.get("hash"))
    return meta, pa.concat_tables(tables, promote_options="permissive")


def records(table: pa.Table) -> list[dict[str, Any]]:
    """The table's rows as records, sorted by case id."""
    return sorted(table.to_pylist(), key=lambda r: r["case_id"])
