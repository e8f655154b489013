"""The report's stability verdict, computed from what was analysed: an empty or failed
analysis is 'incomplete', never 'stable'."""

from __future__ import annotations

from typing import Any

from .. import analysis, trim
from .context import _spec_text

__all__ = ["verdict", "headline"]


def verdict(families: dict[str, trim.Family], modes: dict[str, list[list[analysis.Mode]]],
            unanalysed: dict[str, str] | None = None) -> dict[str, Any]:
    """The stability verdict over what was analysed.

    ``modes[name][i]`` are the modes of ``families[name].points[i]``; ``unanalysed`` maps a
    family of the envelope that has no modes (its trim or its analysis failed) to why.

    ``status`` is 'unstable' when any analysed point has an eigenvalue with re > 0 (an
    integrator, |lambda| < 1e-8, is neither), else 'incomplete' when a family of the
    envelope was not analysed or no point was, else 'stable'.  ``stable_everywhere`` is true
    only for 'stable': an empty or partial analysis never reads as stable.
    """
    unanalysed = dict(unanalysed or {})
    for name in families:
        if name not in modes and name not in unanalysed:
            unanalysed[name] = "not analysed"
    per_family, unstable = {}, []
    least: tuple[float, str, analysis.Mode] | None = None
    n_points = 0
    for name, fam in families.items():
        if name not in modes:
            continue
        fam_least = None
        n_unstable = 0
        for tp, mm in zip(fam.points, modes[name]):
            n_points += 1
            for m in mm:
                if m.integrator:
                    continue
                if not m.stable:
                    n_unstable += 1
                    unstable.append({"point": _spec_text(name, tp), "label": m.label,
                                     "re": m.eigenvalue.real, "im": m.eigenvalue.imag})
                osc = m.eigenvalue.imag > 1e-9
                if osc and (fam_least is None or m.zeta < fam_least[0]):
                    fam_least = (m.zeta, _spec_text(name, tp), m)
        per_family[name] = {"stable": n_unstable == 0, "unstable_modes": n_unstable, "points": len(fam.points),
                            "least_damped_zeta": fam_least[0] if fam_least else None,
                            "least_damped_label": fam_least[2].label if fam_least else None,
                            "least_damped_at": fam_least[1] if fam_least else None,
                            "least_damped_period_s": fam_least[2].period if fam_least else None}
        if fam_least and (least is None or fam_least[0] < least[0]):
            least = fam_least
    n_unstable_points = len({u["point"] for u in unstable})
    missing = ", ".join(f"{name} ({why.split(' (')[0].split(':')[0]})" for name, why in unanalysed.items())
    if unstable:
        status = "unstable"
        text = (f"UNSTABLE: open-loop unstable at {n_unstable_points} of the {n_points} analysed "
                "trim points (listed below).")
    elif unanalysed or n_points == 0:
        status = "incomplete"
        text = ("INCOMPLETE: no trim point could be analysed, so there is no stability verdict."
                if n_points == 0 else
                f"INCOMPLETE: open-loop stable at the {n_points} trim points analysed, but part of "
                "the envelope was not analysed, so there is no verdict for the envelope.")
    else:
        status = "stable"
        text = f"Open-loop stable at every one of the {n_points} trim points of the envelope."
    if unanalysed:
        text += f" Not analysed: {missing}."
    if least:
        text += (f" Least damped: the {least[2].label} mode, zeta = {least[0]:.3g} "
                 f"(period {least[2].period:.3g} s) at {least[1]}.")
    return {"status": status, "stable_everywhere": status == "stable", "points": n_points,
            "unstable_points": n_unstable_points, "unstable": unstable,
            "not_analysed": [{"family": k, "reason": v} for k, v in unanalysed.items()],
            "least_damped_zeta": least[0] if least else None,
            "least_damped_label": least[2].label if least else None,
            "least_damped_at": least[1] if least else None, "per_family": per_family, "text": text}


def headline(open_loop: dict[str, Any], reviews: list[dict[str, Any]] | None) -> dict[str, Any]:
    """The report's one verdict of everything analysed: the open-loop verdict and the
    closed-loop design review of each controller kind in each mode (``reviews`` as the
    closed-loops section gives them, None when that section did not run).

    ``status``: 'fail' when the vehicle is open-loop unstable or any review fails, else
    'incomplete' when the open-loop analysis is incomplete or the reviews are missing, else
    'warn' when any review warns, else 'pass'.  ``failed`` lists every failed review check
    (mode, controller, phase, check, value, limit), so the headline shows each.
    """
    failed = [{"mode": r["mode"], "controller": r["controller"], "phase": c["phase"], "check": c["name"],
               "value": c["value"], "limit": c["limit"]}
              for r in reviews or () for c in r["issues"] if c["status"] == "fail"]
    worst = {st: [f"{r['controller']} {r['mode']}" for r in reviews or () if r["status"] == st]
             for st in ("fail", "warn", "pass")}
    if open_loop["status"] == "unstable" or worst["fail"]:
        status = "fail"
    elif open_loop["status"] == "incomplete" or reviews is None or not reviews:
        status = "incomplete"
    else:
        status = "warn" if worst["warn"] else "pass"
    if reviews is None or not reviews:
        review_text = "Closed-loop design review: not run (its section failed or was left out)."
    else:
        parts = [f"{st.upper()} {', '.join(names)}" for st, names in worst.items() if names]
        review_text = "Closed-loop design review: " + "; ".join(parts) + "."
        if failed:
            review_text += f" {len(failed)} failed check(s), listed first below."
    return {"status": status, "open_loop": open_loop["status"], "reviews": worst, "failed": failed,
            "text": open_loop["text"] + " " + review_text}
