"""A design review of an autopilot (like the MPC Toolbox's ``review``): checks with a
status, the number behind it and the limit it is judged against.

Statuses: 'pass', 'warn', 'fail'; a check that could not be computed is 'fail' with the
reason (never a silent pass).  Every check is of one phase's design (cruise, a scheduled
model, the glide's dive or climb) closed on the plant given.

Every kind's review (its ``review`` in :mod:`petrel_ctrl.kinds`, e.g.
:func:`petrel_ctrl.kinds.mpc.review` with a variant's weights or estimator gain) has the closed-loop checks
of :func:`petrel_ctrl.loops.checks.loop_checks` for each phase:

* **closed loop stable**: the LTI controller on the sampled plant
  (:func:`petrel_ctrl.loops.analyse_loop`), in the z-plane;
* **disk margins**: loop-at-a-time at every plant input and output, and multi-loop at the
  inputs, against a floor (pass >= 0.5: +-4.4 dB, +-28 deg; warn >= 0.3: +-2.6 dB,
  +-17 deg; else fail); multi-loop at the outputs (every measurement at once) warned
  below 0.3;
* **noise to actuator**: the RMS change per sample of each command from the scenario's
  white measurement noise, through the closed loop, against the actuator's rate limit per
  sample (pass <= 0.3x, warn <= 1x, else fail: noise alone would ride the rate limit);

and its own design checks (the MPC's per model in :mod:`petrel_ctrl.kinds.mpc_checks`; the
PID's sampling lag and cascade separation in :mod:`petrel_ctrl.kinds.pid`).

Every kind, in cruise (:func:`review`): the design fixed at the scenario's initial speed stays
stable at every other speed its references fly (the cruise MPC designed at 1.5 m/s is
unstable at 0.8 m/s, spectral radius 1.0008: a heading oscillation growing e-fold in
125 s, as the nonlinear run shows).
"""

from __future__ import annotations

import dataclasses

from .. import kinds
from ..params import Vehicle
from ..scenario import Scenario
from .checks import DISK_FLOOR, STATUSES, Check, Review, grade, noise_to_command
from .designs import envelope_margins

__all__ = [
    "speed_range_checks",
    "envelope_checks",
    "DISK_FLOOR",
    "STATUSES",
    "Check",
    "Review",
    "noise_to_command",
    "review",
]


def speed_range_checks(vehicle: Vehicle, sc: Scenario, controller: str,
                       plant_vehicle: Vehicle | None = None) -> list[Check]:
    """Cruise: the design, fixed at the scenario's initial speed, closed on the plant at every
    other speed its references fly (a speed step takes an unscheduled autopilot off its
    design trim).  A scheduled MPC flies each speed on its nearest model: not checked."""
    if sc.mode != "cruise":
        return []
    speeds = sorted({float(v) for _, v in sc.speed_ref} - {float(sc.initial_speed)})
    if not speeds:
        return []
    if kinds.get(controller).scheduled(sc):
        return [Check("stable at every speed flown", "cruise", "pass", None, "scheduled",
                      f"speeds {speeds} m/s each fly the nearest of the scheduled models")]
    rows = envelope_margins(vehicle, sc, controller, speeds, plant_vehicle=plant_vehicle)
    out = []
    for r in rows:
        ok = r["verdict"] == "stable"
        out.append(Check(f"stable at {r['value']:g} m/s (a speed the scenario flies)", "cruise",
                         "pass" if ok else "fail", float(r["spectral_radius"]), "spectral radius < 1",
                         f"the design at {sc.initial_speed:g} m/s closed on the {r['value']:g} m/s plant: "
                         + (f"{r['verdict']}, input disk margin {r['input_disk_margin']:.3g}" if r["verdict"] != "incomplete"
                            else f"not analysed: {r['reason']}")))
    return out


def review(vehicle: Vehicle, sc: Scenario, controller: str, *, plant_vehicle: Vehicle | None = None) -> Review:
    """The design review of ``controller`` (a registered kind's name) for a scenario (with,
    in cruise, :func:`speed_range_checks`)."""
    rev = kinds.get(controller).review(vehicle, sc, plant_vehicle)
    extra = speed_range_checks(vehicle, sc, controller, plant_vehicle)
    return dataclasses.replace(rev, checks=rev.checks + tuple(extra)) if extra else rev


def envelope_checks(rows: list[dict[str, object]], unit: str) -> list[Check]:
    """The design review's disk-margin checks at every trim of an envelope
    (:func:`petrel_ctrl.loops.envelope_margins` rows of the fixed design, the one that
    flies), judged as at the design point: the smallest loop-at-a-time input margin and the
    multi-loop input margin against :data:`DISK_FLOOR` (pass, warn, fail), the multi-loop
    output margin warned below the warn floor; an unstable point fails, a point that could
    not be analysed fails with the reason.  ``unit`` names the family's value ('m/s',
    'deg')."""
    p, w = DISK_FLOOR
    out: list[Check] = []
    for r in rows:
        at = f"{r['value']:g} {unit}"
        if r["verdict"] == "incomplete":
            out.append(Check(f"envelope at {at}: analysed", r["phase"] or "envelope", "fail", None, "",
                             f"not analysed: {r['reason']}"))
            continue
        stable = r["verdict"] == "stable"
        out.append(Check(f"envelope at {at}: closed loop stable", r["phase"], "pass" if stable else "fail",
                         float(r["spectral_radius"]), "spectral radius < 1",
                         "the design fixed at the scenario's trim, closed on this trim's plant"))
        if not stable:
            continue
        for key, name in (("input_disk_margin", "disk margin at the inputs, loop at a time"),
                          ("multiloop_input_disk_margin", "multi-loop disk margin at the inputs")):
            v = float(r[key])
            out.append(Check(f"envelope at {at}: {name}", r["phase"], grade(v, p, w), v,
                             f">= {p} pass, >= {w} warn", "the smallest over the inputs"))
        v = float(r["multiloop_output_disk_margin"])
        out.append(Check(f"envelope at {at}: multi-loop disk margin at the outputs", r["phase"],
                         "pass" if v >= w else "warn", v, f">= {w} pass, else warn", "all measurements at once"))
    return out
