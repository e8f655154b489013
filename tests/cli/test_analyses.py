"""Every script in analyses/ runs, as a user runs it, in a temporary folder on a short
horizon (STYLE.md point 10)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ANALYSES = Path(__file__).resolve().parents[2] / "analyses"

# script -> (arguments for a short run, files it must write relative to the run folder)
RUNS = {
    "paper_scenarios.py": (["--out", "out", "--json"], ["out/validation.json", "out/fig_4_4.png"]),
    "trim_families.py": (["--quick", "--out", "out"], ["out/trim_families.json", "out/trim_glide.png"]),
    "bench_simulate.py": (["--quick", "--repeat", "1"], []),
    "bench_trim.py": (["--quick"], []),
    # a smoke run of the report (two sections): the whole report is built by tests/stability_report/test_report.py
    "bench_report.py": (["--quick", "--sections", "trim families,modes"], []),
    "bench_mpc.py": (["--quick"], []),
    "bench_export.py": (["--quick"], []),
    "stability_report.py": (["--quick", "--sections", "trim families,modes", "--out", "out", "--no-progress"],
                            ["out/index.html", "out/summary.json"]),
    "design_channels.py": (["glide", "--speed", "0.4"], []),
    "synthetic_dive.py": (["--out", "sd", "--duration", "20"], ["sd/synthetic_dive.toml", "sd/synthetic_dive.csv"]),
    "behaviour_snapshot.py": (["--duration", "20", "--scenarios", "cruise_depth_step,glide_sawtooth", "--sections",
                              "trim families,modes", "--out", "snap.json"], ["snap.json"]),
    "bench_campaign.py": (["--quick"], []),
    # mutation testing takes hours and the mutation extra: here only that it starts and says how to use it
    "mutation.py": (["--help"], []),
    # the README's timings: here the cheapest one (the others are the report and the suites)
    "readme_timings.py": (["--only", "help"], []),
    "identify_coverage.py": (["--seeds", "2", "--duration", "30", "--serial", "--out", "cov.json"], ["cov.json"]),
    "hybrid_missions.py": (["--missions", "glide_then_sprint", "--currents", "0.3", "--out", "hm"],
                           ["hm/summary.json", "hm/glide_then_sprint_pid/index.html", "hm/plan/fig_energy_per_km.png"]),
    "robust_design.py": (["--set-samples", "0", "--set-corners", "0", "--restarts", "0", "--samples", "1",
                          "--schedule-density", "1", "--floors",
                          "0.5,0.8",
                          "--workers", "1", "--out", "r", "--campaigns", "c"],
                         ["r/robust_cruise_pid.json", "r/review_robust.json", "r/summary.json", "r/tradeoff.json",
                          "r/index.html", "r/fig_members.png", "r/fig_tradeoff.png", "r/fig_campaign.png",
                          "r/schedule.json", "r/fig_schedule.png"]),
    "robustness_campaigns.py": (["--samples", "1", "--duration", "20", "--workers", "1", "--out", "c"],
                                ["c/robust_cruise/report/index.html", "c/robust_glide/report/summary.json"]),
}
#: scripts that take more than a few seconds even on their short horizon
SLOW = {"identify_coverage.py", "trim_families.py", "paper_scenarios.py", "bench_report.py", "bench_mpc.py", "bench_export.py", "stability_report.py", "behaviour_snapshot.py",
        "bench_campaign.py", "robustness_campaigns.py", "synthetic_dive.py", "hybrid_missions.py", "robust_design.py"}


def test_every_script_is_covered():
    assert {p.name for p in ANALYSES.glob("*.py")} == set(RUNS)


@pytest.mark.parametrize("script", [pytest.param(k, marks=pytest.mark.slow) if k in SLOW else k for k in sorted(RUNS)])
def test_script_runs(tmp_path, script):
    args, outputs = RUNS[script]
    res = subprocess.run([sys.executable, str(ANALYSES / script), *args], cwd=tmp_path,
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr[-3000:]
    for rel in outputs:
        assert (tmp_path / rel).stat().st_size > 0, rel
    if script.startswith("bench_"):
        json.loads(res.stdout.strip().splitlines()[-1])  # the machine-readable last line
