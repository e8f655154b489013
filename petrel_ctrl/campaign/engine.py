"""Running a campaign: sample its cases, skip those already recorded (``resume``), run the
rest on an executor, and stream the records to the results folder as they complete."""

from __future__ import annotations

import dataclasses
import sys
import time
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tqdm import tqdm

from ..errors import CampaignError
from .cases import Case, sample_cases
from .executors import SerialExecutor
from .runner import TIMING_PREFIX, case_setup
from .screen import SCREEN_PREFIX, fly_and_screen, run_and_screen, screen_case
from .spec import Campaign, load_vehicle, loads_campaign
from .store import ResultStore, read_meta, read_results, records, rewrite_results

__all__ = ["CampaignRun", "Rerun", "campaign_cases", "run_campaign", "rerun_case", "record_differences",
           "campaign_of_results", "rescreen", "CostEstimate", "cost_estimate"]


@dataclass(frozen=True)
class CostEstimate:
    """What a campaign will cost before it starts: its runs, the simulated time [s] and the
    worker time [s] (each controller kind's measured cost per simulated second,
    :attr:`petrel_ctrl.kinds.ControllerKind.sim_cost_s`)."""

    runs: int
    simulated_s: float
    worker_s: float

    def describe(self) -> str:
        return (f"{self.runs} runs, {self.simulated_s / 3600:.3g} simulated hours, about "
                f"{self.worker_s / 3600:.3g} worker-hours")


def cost_estimate(campaign: Campaign, runs: int | None = None) -> CostEstimate:
    """The campaign's :class:`CostEstimate` (of its first ``runs`` runs, if given: their
    share of the whole), computed from its counts alone (no case is sampled)."""
    from .. import kinds

    sim = work = 0.0
    for j, sv in enumerate(campaign.scenarios):
        dur = campaign.duration if campaign.duration is not None else sv.scenario.duration
        n = campaign.scenario_samples(j)
        sim += n * dur * len(campaign.controllers)
        work += n * dur * sum(kinds.get(c).cost_s(sv.scenario.mode) for c in campaign.controllers)
    total = campaign.n_runs
    share = 1.0 if runs is None or total == 0 else min(runs, total) / total
    return CostEstimate(total if runs is None else min(runs, total), sim * share, work * share)


@dataclass(frozen=True)
class CampaignRun:
    """What :func:`run_campaign` did: cases in the campaign, skipped as already recorded,
    run now, and the statuses of those run now."""

    total: int
    skipped: int
    ran: int
    statuses: dict[str, int]
    wall_s: float
    executor: str


def campaign_cases(campaign: Campaign) -> list[Case]:
    """Every case of a campaign (reproducible from its seed)."""
    nominal = {a: load_vehicle(a) for a in campaign.alternatives}
    return sample_cases(campaign, nominal)


def run_campaign(campaign: Campaign, out_dir: Path, executor: Any = None, *, resume: bool = False,
                 progress: bool = True, batch: int = 32, flush_s: float = 20.0,
                 limit: int | None = None) -> CampaignRun:
    """Run a campaign's cases not yet in ``out_dir`` and stream their records there.

    Parameters
    ----------
    executor : SerialExecutor or DaskExecutor, optional
        Entered here if it is not already (default: serial).
    resume : bool
        Continue the campaign in ``out_dir`` (only missing cases run).
    batch, flush_s
        A part file is written every ``batch`` records or ``flush_s`` seconds [s].
    limit : int, optional
        Run at most this many of the missing cases (a first look; resume for the rest).
    """
    t0 = time.perf_counter()
    cases = campaign_cases(campaign)
    store = ResultStore(Path(out_dir), campaign.text, campaign.origin, resume=resume,
                        effective={"samples": campaign.samples, "duration": campaign.duration})
    done = store.done()
    missing = [c for c in cases if c.case_id not in done]
    todo = missing if limit is None else missing[:limit]
    ex = executor or SerialExecutor()
    statuses: Counter[str] = Counter()
    pending: list[dict[str, Any]] = []
    last = time.perf_counter()
    bar = tqdm(total=len(todo), desc=f"campaign {campaign.name}", unit="run", file=sys.stderr,
               disable=not progress)
    if store.parts_found:
        print(f"resuming {out_dir}: {store.parts_found} parts hold {len(done)} of the {len(cases)} runs; "
              f"flying {len(todo)} of the {len(missing)} missing", file=sys.stderr)
    with ex, store:
        try:
            for rec in ex.map_unordered(run_and_screen, todo, campaign):
                pending.append(rec)
                statuses[rec["status"]] += 1
                bar.update(1)
                bar.set_postfix_str(", ".join(f"{k} {v}" for k, v in sorted(statuses.items())))
                if len(pending) >= batch or time.perf_counter() - last > flush_s:
                    store.write(pending)
                    pending, last = [], time.perf_counter()
        finally:  # an interrupted campaign keeps every run it completed
            store.write(pending)
            store.unify()
            bar.close()
        name = ex.describe()
    return CampaignRun(len(cases), len(cases) - len(missing), len(todo),
                       dict(statuses), time.perf_counter() - t0, name)


def rescreen(out_dir: Path, executor: Any = None, progress: bool = True) -> int:
    """Run the linear screen again over every recorded case (after a change to it) and
    rewrite the records' ``screen.`` columns; the number of records rescreened."""
    _, table = read_results(out_dir)
    campaign = campaign_of_results(out_dir)
    by_id = {c.case_id: c for c in campaign_cases(campaign)}
    recs = records(table)
    ex = executor or SerialExecutor()
    todo = [by_id[r["case_id"]] for r in recs if r["case_id"] in by_id]
    fresh = {}
    with ex, tqdm(total=len(todo), desc="screen", unit="case", file=sys.stderr, disable=not progress) as bar:
        for scr in ex.map_unordered(screen_case, todo, campaign):
            fresh[scr.pop("case_id")] = scr
            bar.update(1)
    out = [{**{k: v for k, v in r.items() if not k.startswith(SCREEN_PREFIX)}, **fresh.get(r["case_id"], {})}
           for r in recs]
    rewrite_results(out_dir, out)
    return len(fresh)


def campaign_of_results(out_dir: Path) -> Campaign:
    """The campaign a results folder was made by (from its stored text)."""
    meta = read_meta(out_dir)
    origin = meta["origin"]
    base = None if origin.startswith("bundled:") else Path(origin).parent
    c = loads_campaign(meta["text"], origin, base)
    return dataclasses.replace(c, **meta.get("effective", {}))


@dataclass(frozen=True)
class Rerun:
    """A recorded case flown again: its record then and now, their differences (outside
    the timings), the closed-loop result (None if the run failed) and what it flew."""

    case: Case
    campaign: Campaign
    recorded: dict[str, Any]
    record: dict[str, Any]
    differences: dict[str, tuple[Any, Any]]
    result: Any
    plant: Any
    scenario: Any


def record_differences(a: dict[str, Any], b: dict[str, Any]) -> dict[str, tuple[Any, Any]]:
    """The values two records of a case differ in, timings (``time.``) aside; a column one
    record lacks counts as null."""
    keys = {k for k in set(a) | set(b) if not k.startswith(TIMING_PREFIX)}
    return {k: (a.get(k), b.get(k)) for k in sorted(keys) if a.get(k) != b.get(k)}


def rerun_case(out_dir: Path, case_id: str) -> Rerun:
    """Re-run one recorded case exactly (same plant, scenario, seed and design)."""
    _, table = read_results(out_dir)
    campaign = campaign_of_results(out_dir)
    ids = table.column("case_id").to_pylist()
    if case_id not in ids:
        near = sorted(ids)[:3]
        raise CampaignError(f"case {case_id!r} is not in {out_dir} ({len(ids)} runs, e.g. {near})")
    old = table.slice(ids.index(case_id), 1).to_pylist()[0]
    case = next(c for c in campaign_cases(campaign) if c.case_id == case_id)
    new, res = fly_and_screen(campaign, case)
    _, plant, sc = case_setup(campaign, case)
    return Rerun(case, campaign, old, new, record_differences(old, new), res, plant, sc)
