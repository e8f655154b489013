"""|pitch| past the MPC's soft bound is the MPC's metric: the runner records it for MPC
runs only, and a report of older results that carry it for PID runs too shows it for
the MPC alone (distributions, rank correlations)."""

from __future__ import annotations

import dataclasses

import numpy as np

from petrel_ctrl import campaign as cp
from petrel_ctrl.campaign import report


def test_the_runner_records_the_soft_bound_excess_for_the_mpc_only():
    c = cp.load_campaign("robust_cruise")
    c = dataclasses.replace(c, samples=1, duration=5.0)
    recs = {r["controller"]: r for r in (cp.run_case(c, k) for k in cp.campaign_cases(c))}
    assert set(recs) == {"pid", "mpc"} and all(r["status"] == "ok" for r in recs.values())
    assert "m.pitch_past_soft_bound_deg" not in recs["pid"]
    mpc = recs["mpc"]
    # the cruise bound, 20 deg, is every controller's, and each record says so
    assert mpc["m.pitch_past_soft_bound_deg"] == max(0.0, mpc["m.pitch_max_deg"] - 20.0)
    assert recs["pid"]["m.pitch_bound_deg"] == mpc["m.pitch_bound_deg"] == 20.0


def _runs(n=12):
    rng = np.random.default_rng(2)
    out = []
    for ctrl in ("pid", "mpc"):
        for i in range(n):
            out.append({"controller": ctrl, "plant": "petrel", "status": "ok", "p.viscous.Z_alpha": rng.uniform(0.7, 1.3),
                        "m.pitch_max_deg": 25.0 + i, "m.pitch_past_soft_bound_deg": max(0.0, i - 5.0)})
    return out


def test_a_report_of_older_results_shows_the_metric_for_the_mpc_alone():
    runs = _runs()
    d = report._distributions(runs)
    assert set(d["m.pitch_past_soft_bound_deg"]["by_controller"]) == {"mpc"}
    assert set(d["m.pitch_max_deg"]["by_controller"]) == {"mpc", "pid"}
    assert d["m.pitch_past_soft_bound_deg"]["by_controller"]["mpc"]["max"] == 6.0
    s = report._sensitivity(runs)["by_controller"]
    assert "m.pitch_past_soft_bound_deg" in s["mpc"] and "m.pitch_past_soft_bound_deg" not in s["pid"]
    assert "m.pitch_max_deg" in s["pid"]
