"""Mutation testing of chosen modules with mutmut and the fast test subset: the score per
module and every surviving mutant that is not listed as equivalent.

    python3 -m pip install -e ".[test,mutation]"
    python analyses/mutation.py [--modules frames,stability_report.verdict,...] [--max-children 2]
                                [--out reports/mutation/summary.json] [--report-only]
                                [--sample N --seed S]

Not run in CI: a mutant runs the tests that reach its function, so a module the whole model
goes through (frames, model) takes hours.  mutmut's settings are in pyproject.toml
([tool.mutmut]); the equivalent mutants (no test can tell them from the original) are in
analyses/mutation_equivalent.toml with the reason, and are left out of the score.

The score is killed / (killed + survived + timeout + no tests + suspicious) per module; "no
tests" (a mutant in code no fast test reaches) counts against it.  mutmut calls a mutant
"suspicious" when its worker fails outside the tests; one that makes importing the package
raise (a module-level default that no longer validates) is caught by every test and counted
as "killed at import" (checked here by importing every module with the mutant active), as is
a "no tests" mutant in code only the import runs that breaks it.

A module of thousands of mutants (trim, control) takes a day on two cores; ``--sample N``
runs N of its undecided mutants drawn at random (seeded), and the score of a module whose
mutants were not all run is an estimate from a simple random sample, printed with its 95 %
Wilson interval.  Later runs with other seeds add to the sample.

mutmut keeps its verdicts between runs (mutants/); this script hands it a module's
undecided mutants by name (a pattern would re-run the decided ones too; --rerun-all does,
after a module's source changed).  Editing a test file resets every verdict
of the functions that file's tests cover; a new test file resets only the survivors of the
functions it reaches.  So a test written to kill survivors goes in a new file (or a file no
cached module depends on), and the next run re-tries just those survivors.

mutmut runs against a mutant only the tests its stats run saw reaching the mutated
function.  The package caches its compiled CasADi functions (functools.lru_cache), so
through a cache only the first test to build one reaches the builder; tests/conftest.py
therefore empties those caches before every test of the stats run (and only there).  After
that fix, delete mutants/mutmut-stats.json once to have the stats collected afresh.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import re
import subprocess
import sys
import tomllib
from collections import defaultdict
from pathlib import Path

from petrel_ctrl.identify.coverage import wilson_interval

ROOT = Path(__file__).resolve().parents[1]
#: the modules the test-suite issue names as the core
CORE = ("frames", "mass", "hydrodynamics", "model", "trim", "linearization", "analysis", "control", "closed_loop",
        "params", "scenario", "stability_report.verdict")
_LINE = re.compile(r"^\s*(petrel_ctrl\.[\w.]+?)\.(x[ǁ_]\S+|\S+__mutmut_\d+): (.+)$")


def _module_of(name: str) -> str:
    """'petrel_ctrl.frames.x_R_nb__mutmut_3' -> 'frames'."""
    head = name.split("__mutmut_")[0]
    parts = head.split(".")[1:]
    # drop the mangled function part (mutmut prefixes it with x_ or xǁClassǁ)
    while parts and (parts[-1].startswith("x_") or parts[-1].startswith("xǁ")):
        parts.pop()
    return ".".join(parts)


def _within(module: str, package: str) -> bool:
    """Whether dotted ``module`` is ``package`` or inside it ('trim.kinds' in 'trim')."""
    return module == package or module.startswith(package + ".")


def _equivalent() -> dict[str, str]:
    return tomllib.loads((ROOT / "analyses" / "mutation_equivalent.toml").read_text("utf-8")).get("equivalent", {})


def _results() -> list[tuple[str, str]]:
    """(mutant name, status) of every mutant mutmut has recorded."""
    out = subprocess.run([sys.executable, "-m", "mutmut", "results", "--all", "true"], cwd=ROOT,
                         capture_output=True, text=True, check=True).stdout
    lines = (re.match(r"^\s*(\S+): (.+)$", line) for line in out.splitlines())
    return [(m.group(1), m.group(2).strip()) for m in lines if m]


def _breaks_import(name: str) -> bool:
    """Whether importing the package with mutant ``name`` active raises (mutmut reports such
    a mutant "suspicious": its worker fails before any test runs, as every user would)."""
    code = ("import importlib, pkgutil, petrel_ctrl\n"
            "for m in pkgutil.walk_packages(petrel_ctrl.__path__, 'petrel_ctrl.'):\n"
            "    importlib.import_module(m.name)\n")
    env = {**os.environ, "MUTANT_UNDER_TEST": name}
    return subprocess.run([sys.executable, "-c", code], cwd=ROOT / "mutants", env=env, capture_output=True,
                          timeout=300).returncode != 0


def _run_before() -> set[str]:
    """Mutants mutmut has run at some time (it keeps their durations when a change to their
    function, or to a test file reaching it, resets the verdict)."""
    out: set[str] = set()
    for meta in (ROOT / "mutants").rglob("*.py.meta"):
        out |= set(json.loads(meta.read_text("utf-8")).get("durations_by_key", {}))
    return out


def _generate(max_children: int) -> None:
    """Have mutmut generate every mutant (and collect its test stats) without running any.

    mutmut has no command that only generates: ``mutmut run`` with a name that matches no
    mutant generates them, collects the stats and then stops on its assertion that nothing
    matched.  A sampled first run on a fresh checkout needs this, or it would draw from an
    empty list and run a whole module's pattern (days) instead."""
    subprocess.run([sys.executable, "-m", "mutmut", "run", "--max-children", str(max_children),
                    "petrel_ctrl.no_such_module.x_none__mutmut_0"], cwd=ROOT, check=False,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    if not (ROOT / "mutants").exists():
        sys.exit("mutmut did not generate the mutants (mutants/ missing): run `python -m mutmut run` to see why")


def _targets(modules: list[str], rerun_all: bool, sample: int | None = None,
             seed: int = 0) -> tuple[list[str], dict[str, list[str]]]:
    """What to hand ``mutmut run``: a module's undecided mutants (not run yet, or survived
    and not listed as equivalent: a new test may kill them) by name, or the module's
    pattern when mutmut has none of its mutants yet (or with ``rerun_all``).

    A mutant named on mutmut's command line (a pattern too) is run again even when it has
    a verdict, so the pattern would re-run every killed mutant of a module; names keep the
    verdicts.  (mutmut itself re-tries the survivors a new test file may kill.)

    With ``sample``, each module's not-yet-run mutants are thinned to ``sample`` drawn at
    random with ``seed``; the survivors, and the mutants run before whose verdict mutmut
    reset (their function or a test file reaching it changed), are always re-run: they
    are the sample drawn so far.  The draw needs the mutants' names, which exist once
    mutmut has generated them (:func:`_generate`); without a sample a first run on a fresh
    checkout (no mutants/ yet) runs the whole pattern.

    Returns the targets and, per module, the names freshly drawn (empty without a sample):
    the run's own estimate is on those alone, as the re-runs were decided before."""
    if rerun_all or not (ROOT / "mutants").exists():
        return [f"petrel_ctrl.{m}.*" for m in modules], {}
    equivalent = _equivalent()
    known: dict[str, list[str]] = defaultdict(list)
    unrun: dict[str, list[str]] = defaultdict(list)
    retry: dict[str, list[str]] = defaultdict(list)
    before = _run_before()
    for name, status in _results():
        if name.startswith("petrel_ctrl."):
            mod = _module_of(name)
            known[mod].append(name)
            if status == "not checked" and name not in before:
                unrun[mod].append(name)
            elif (status == "survived" and name not in equivalent) or (status == "not checked" and name in before):
                retry[mod].append(name)
    out: list[str] = []
    drawn: dict[str, list[str]] = {}
    for mod in modules:
        inside = [k for k in known if _within(k, mod)]
        if not inside:
            out.append(f"petrel_ctrl.{mod}.*")
        pool = sorted(n for k in inside for n in unrun[k])
        if sample is not None and len(pool) > sample:
            pool = sorted(random.Random(f"{seed}:{mod}").sample(pool, sample))
        if sample is not None:
            drawn[mod] = pool
        out += pool + [n for k in inside for n in retry[k]]
    return out, drawn


def _tally(c: dict[str, int]) -> tuple[int, int]:
    """(killed, scored) of a module's verdict counts: equivalents and unrun mutants left out,
    a mutant that broke the import counted as killed."""
    killed = c["killed"] + c["killed at import"]
    return killed, killed + c["survived"] + c["timeout"] + c["no tests"] + c["suspicious"]


def main() -> None:
    ap = argparse.ArgumentParser(description=" ".join(__doc__.split("\n\n")[0].split()))
    ap.add_argument("--modules", default=",".join(CORE),
                    help="petrel_ctrl modules or packages (dotted, without petrel_ctrl.), comma-separated")
    ap.add_argument("--max-children", type=int, default=2)
    ap.add_argument("--out", type=Path, default=Path("reports/mutation/summary.json"))
    ap.add_argument("--report-only", action="store_true",
                    help="score the results mutmut has recorded, without running it (after editing the equivalents)")
    ap.add_argument("--rerun-all", action="store_true",
                    help="run every mutant of the modules again, decided ones too (after editing their source)")
    ap.add_argument("--sample", type=int, default=None,
                    help="run only this many of each module's not-yet-run mutants, drawn at random; the score is then an estimate")
    ap.add_argument("--seed", type=int, default=0, help="the sample's seed")
    args = ap.parse_args()
    if args.sample is not None and args.sample < 1:
        ap.error(f"--sample {args.sample}: expected an integer >= 1")
    modules = [m.strip() for m in args.modules.split(",") if m.strip()]
    drawn: dict[str, list[str]] = {}
    if not args.report_only:
        if args.sample is not None and not (ROOT / "mutants").exists():
            _generate(args.max_children)
        targets, drawn = _targets(modules, args.rerun_all, args.sample, args.seed)
        if targets:
            subprocess.run([sys.executable, "-m", "mutmut", "run", "--max-children", str(args.max_children), *targets],
                           cwd=ROOT, check=False)
    equivalent = _equivalent()
    counts: dict[str, dict[str, int]] = defaultdict(lambda: defaultdict(int))
    survivors: dict[str, list[str]] = defaultdict(list)
    fresh = {n for names in drawn.values() for n in names}
    this_run: dict[str, dict[str, int]] = defaultdict(lambda: defaultdict(int))
    for name, status in _results():
        # scored per module asked for: a package's submodules together (its mutants are
        # sampled together, and the target is the package's)
        of = _module_of(name)
        inside = [w for w in modules if _within(of, w)]
        if not inside:
            continue
        mod = inside[0]
        if name in equivalent:
            counts[mod]["equivalent"] += 1
            if name in fresh:
                this_run[mod]["equivalent"] += 1
            continue
        # "no tests": code only the import runs (a field's metadata), no test reaches it
        if status in ("suspicious", "no tests") and _breaks_import(name):
            status = "killed at import"
        counts[mod][status] += 1
        if name in fresh:
            this_run[mod][status] += 1
        if status in ("survived", "timeout", "no tests", "suspicious"):
            survivors[mod].append(f"{name} ({status})")
    summary = {}
    # "not run": mutants of a module whose run was stopped; the score covers the others only
    print(f"{'module':32s} {'killed':>7s} {'survived':>9s} {'no tests':>9s} {'timeout':>8s} {'equiv.':>7s} "
          f"{'not run':>8s} {'score':>7s}")
    for mod in sorted(counts):
        c = counts[mod]
        killed, denom = _tally(c)
        score = killed / denom if denom else float("nan")
        summary[mod] = {**c, "score": score, "survivors": survivors[mod]}
        interval = ""
        if c["not checked"] and denom:
            # a sample of the module's mutants: the score is an estimate
            lo, hi = wilson_interval(killed, denom)
            summary[mod]["sampled"] = {"run": denom, "of": denom + c["not checked"], "score_95ci": [lo, hi]}
            interval = f"  (sample of {denom}/{denom + c['not checked']}: 95 % CI {100 * lo:.1f}-{100 * hi:.1f}%)"
        print(f"{mod:32s} {killed:7d} {c['survived']:9d} {c['no tests']:9d} {c['timeout']:8d} "
              f"{c['equivalent']:7d} {c['not checked']:8d} {100 * score:6.1f}%{interval}")
    if this_run:
        # the fresh draw alone: the suite's score on mutants no test was written against
        print(f"\nthis sample (seed {args.seed}, the fresh draw only):")
        for mod in sorted(this_run):
            c = this_run[mod]
            killed, denom = _tally(c)
            if denom:
                lo, hi = wilson_interval(killed, denom)
                summary[mod]["this_sample"] = {"seed": args.seed, "killed": killed, "scored": denom,
                                               "equivalent": c["equivalent"], "score_95ci": [lo, hi]}
                print(f"  {mod:30s} {killed} of {denom} killed ({100 * killed / denom:.1f} %, 95 % CI "
                      f"{100 * lo:.1f}-{100 * hi:.1f} %), {c['equivalent']} equivalent")
    for mod, names in sorted((m, n) for m, n in survivors.items() if n):
        print(f"\nsurvivors in {mod}:")
        for n in names:
            print(f"  {n}")
    # modules are run one set at a time (hours each): keep the scores of the modules not run now
    kept = json.loads(args.out.read_text("utf-8")) if args.out.exists() else {}
    kept = {m: v for m, v in kept.items() if m not in summary}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(dict(sorted({**kept, **summary}.items())), indent=2), encoding="utf-8")
    print(f"\n(mutmut show NAME prints a mutant's diff)  wrote {args.out}", file=sys.stderr)


if __name__ == "__main__":
    main()
