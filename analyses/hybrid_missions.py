"""Fly the bundled hybrid missions and ask the mode planner about head currents: the
figures and metrics of each mission, and one summary (energy per km by mode, the mode
changes, the waypoints, the current estimate; the planner's choice at each head current).

    python analyses/hybrid_missions.py [--missions survey_lawnmower,...] [--controllers pid,mpc]
                                       [--currents 0,0.2,0.4] [--out reports/missions]

Writes OUT/<mission>_<controller>/ (as `petrel-ctrl mission`), OUT/plan/ (the energy-per-km
map) and OUT/summary.json, and prints the summary as Markdown.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from petrel_ctrl import params, report
from petrel_ctrl.mission import BUNDLED_MISSIONS, STATES, load_mission, run_mission
from petrel_ctrl.mission.planner import plan


def _mission_row(res) -> dict:
    m = res.metrics
    return {"mission": res.mission, "controller": res.controller, "duration_s": m["duration_s"],
            "distance_m": m["distance_over_ground_m"], "energy_J": m["energy_J"]["total"],
            "cost_of_transport_J_per_m": m["cost_of_transport_J_per_m"],
            "energy_per_km_J": {k: v["energy_per_km_J"] for k, v in m["by_mode"].items()},
            "mode_changes": [{k: c[k] for k in ("kind", "t_start", "duration_s", "depth_change_m", "energy_J")}
                             for c in m["mode_changes"]],
            "waypoints_closest_m": [w["closest_true_m"] for w in m["waypoints"]],
            "waypoints_reached": [w["reached"] for w in m["waypoints"]],
            "surface_guard": m["surface_guard"],
            "current_estimate_ne": m["current_estimate_ne"], "events": [e["event"] for e in res.events]}


def _km(v: float) -> str:
    return "—" if not math.isfinite(v) else f"{v / 1000:.1f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--missions", default=",".join(BUNDLED_MISSIONS), help="bundled names or files, comma-separated")
    ap.add_argument("--controllers", default="pid", help="pid, mpc or both, comma-separated")
    ap.add_argument("--currents", default="0,0.2,0.4", help="head currents for the planner [m/s]")
    ap.add_argument("--params", type=Path, default=None)
    ap.add_argument("--out", type=Path, default=Path("reports/missions"))
    args = ap.parse_args()
    vehicle = params.load(args.params)
    rows = []
    for name in args.missions.split(","):
        mission = load_mission(name.strip())
        for ctrl in args.controllers.split(","):
            res = run_mission(vehicle, mission, controller=ctrl.strip())
            report.write_mission_report(res, mission, args.out / f"{mission.name}_{ctrl.strip()}", STATES)
            rows.append(_mission_row(res))
    plans = []
    for c in (float(x) for x in args.currents.split(",")):
        p = plan(vehicle, c, 180.0, 0.0)
        plans.append({"head_current": c, "best": p.as_dict()["best"], "best_cruise": p.as_dict()["best_cruise"],
                      "best_glide": p.as_dict()["best_glide"], "crossover_head_current": p.crossover_head_current})
    report.write_plan_report(vehicle, plan(vehicle, 0.0, 180.0, 0.0), args.out / "plan", 10.0, 100.0)
    report.write_json(args.out / "summary.json", {"vehicle": vehicle.name, "reading": vehicle.reading,
                                                  "missions": rows, "planner": plans})
    print("| mission | controller | time [s] | distance [m] | energy [kJ] | J/m | glide kJ/km | cruise kJ/km |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        e = r["energy_per_km_J"]
        print(f"| {r['mission']} | {r['controller']} | {r['duration_s']:.0f} | {r['distance_m']:.0f} | "
              f"{r['energy_J'] / 1000:.1f} | {r['cost_of_transport_J_per_m']:.1f} | {_km(e.get('glide', math.nan))} | "
              f"{_km(e.get('cruise', math.nan))} |")
    print("\n| head current [m/s] | choice | made good [m/s] | kJ/km | best glide kJ/km | best cruise kJ/km |")
    print("|---|---|---|---|---|---|")
    for p in plans:
        b, g, k = p["best"], p["best_glide"], p["best_cruise"]
        what = f"{b['mode']} {b['setting']:g}" + (" deg" if b["mode"] == "glide" else " m/s")
        print(f"| {p['head_current']:g} | {what} | {b['ground_speed']:.3f} | {_km(b['energy_per_km_J'])} | "
              f"{_km(g['energy_per_km_J']) if g else '—'} | {_km(k['energy_per_km_J']) if k else '—'} |")
    print(f"\ncrossover head current (thrust beats glide above): {plans[0]['crossover_head_current']:.3f} m/s")


if __name__ == "__main__":
    main()
