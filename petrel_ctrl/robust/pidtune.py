"""Multi-model PID tuning: the cruise autopilot's loops tuned for every member of a design
set at once.

Each loop of the topology (:mod:`petrel_ctrl.control.autopilot.topology`) is tuned inner
first, the outer depth loop seeing every member's pitch loop closed by the robust pitch
gains.  A loop's gains (kp, ki, kd, the set-point weight b; the derivative filter
t_f = (kd / kp) / N with the nominal target's N) minimise the worst member's IAE of the
unit step from its reference, subject to, on every member, the discrete loop exactly as
the autopilot runs it (:func:`petrel_ctrl.loops.lti.pid_matrices`, the plant's zero-order
hold at the autopilot's sample time):

* the closed loop stable (every |z| < 1);
* the disk margin at the plant input >= ``disk_floor`` (0.55: the review's pass floor is
  0.5, and the multi-loop loop of every member is checked afterwards);
* the step's overshoot <= ``overshoot_pct`` (8 %: the scenarios' spec is 10 %) and its
  settling into the spec's band within ``settle_max`` [s]; a step disturbance at the
  command (a rudder bias, a current's moment) taken out within ``settle_max`` too (2 % of
  its peak), so that integral action is kept;
* the sensor noise's RMS change of the command per sample <= ``noise_ratio`` (0.3) of the
  actuator's rate limit per sample (actuator loops).

The problem is non-smooth (a max over members): Nelder-Mead on the log-gains with a
penalty for the constraints, from the nominal gains and ``restarts`` seeded random starts
about them; reproducible from ``seed``.  The result names, per loop, the member and
constraint that bind.

Units: SI; gains in the command's unit per the measurement's (rad/rad for the rudders).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.optimize

from .. import autopilots
from ..control.autopilot import AutopilotGains, CruiseDesign, topology
from ..control.pid import PIDGains
from ..errors import InputError
from ..params import Vehicle
from ..request import DesignRequest
from ..scenario import Scenario
from ..validate import integer_in
from .designset import DesignSet
from .loop import LoopEvaluation, LoopPlant, RobustTargets, evaluate_loop, frequency_grid, loop_plants

__all__ = ["LoopResult", "RobustPID", "tune_loop", "tune_robust_cruise", "tradeoff", "MET_TOLERANCE"]


@dataclass(frozen=True)
class LoopResult:
    """A loop's robust gains, the worst member's IAE [s] (and the nominal gains'), every
    member's evaluation, whether every constraint is met (within :data:`MET_TOLERANCE` of
    its limit), and what binds (the member of least slack per constraint)."""

    loop: str
    gains: PIDGains
    worst_iae: float
    nominal_worst_iae: float
    feasible: bool
    nominal_feasible: bool
    evaluations: tuple[LoopEvaluation, ...]
    nominal_evaluations: tuple[LoopEvaluation, ...]
    binding: dict[str, dict[str, object]]
    objective_calls: int

    def summary(self) -> dict[str, object]:
        return {"loop": self.loop, "gains": dataclasses.asdict(self.gains), "worst_iae_s": self.worst_iae,
                "nominal_worst_iae_s": self.nominal_worst_iae, "feasible": self.feasible,
                "nominal_feasible": self.nominal_feasible, "binding": self.binding,
                "objective_calls": self.objective_calls,
                "members": [dataclasses.asdict(e) for e in self.evaluations],
                "nominal_members": [dataclasses.asdict(e) for e in self.nominal_evaluations]}


def _violation(evs: list[LoopEvaluation], t: RobustTargets) -> float:
    unstable = [e.spectral_radius for e in evs if not e.spectral_radius < 1.0]
    if unstable:  # graded, so the search is led toward stability
        return 1e6 + 1e4 * sum(r - 1.0 for r in unstable) + len(unstable)
    v = 0.0
    for e in evs:
        v += max(0.0, (t.disk_floor - e.disk_margin) / t.disk_floor) ** 2
        v += max(0.0, (e.overshoot_pct - t.overshoot_pct) / max(t.overshoot_pct, 1.0)) ** 2
        for st in (e.settling_s, e.disturbance_settling_s):
            v += max(0.0, (st - t.settle_max) / t.settle_max) ** 2 if math.isfinite(st) else 1.0
        if math.isfinite(e.noise_ratio):
            v += max(0.0, (e.noise_ratio - t.noise_ratio) / t.noise_ratio) ** 2
    return v


#: a constraint counts as met within this fraction of its limit (the search's penalty ends
#: on the boundary, a few tenths of a percent either side)
MET_TOLERANCE = 0.01


def _met(evs: tuple[LoopEvaluation, ...], t: RobustTargets) -> bool:
    """Every member stable and every constraint met within :data:`MET_TOLERANCE`."""
    if any(not e.spectral_radius < 1.0 for e in evs):
        return False
    return all(b["slack"] >= -MET_TOLERANCE * b["limit"] for b in _binding(evs, t).values())


def _binding(evs: tuple[LoopEvaluation, ...], t: RobustTargets) -> dict[str, dict[str, object]]:
    """Per constraint, the member of least slack (negative: violated) and its value."""
    rows = {"disk_margin": (lambda e: e.disk_margin - t.disk_floor, "disk_margin", t.disk_floor),
            "overshoot_pct": (lambda e: t.overshoot_pct - e.overshoot_pct, "overshoot_pct", t.overshoot_pct),
            "settling_s": (lambda e: t.settle_max - e.settling_s, "settling_s", t.settle_max),
            "disturbance_settling_s": (lambda e: t.settle_max - e.disturbance_settling_s, "disturbance_settling_s",
                                       t.settle_max),
            "noise_ratio": (lambda e: t.noise_ratio - e.noise_ratio, "noise_ratio", t.noise_ratio)}
    out: dict[str, dict[str, object]] = {}
    for name, (slack, attr, limit) in rows.items():
        vals = [(slack(e), e) for e in evs if math.isfinite(getattr(e, attr))]
        if vals:
            s, e = min(vals, key=lambda x: x[0])
            out[name] = {"member": e.label, "value": getattr(e, attr), "limit": limit, "slack": s}
    return out


def tune_loop(name: str, start: PIDGains, plants: list[LoopPlant], h: float, *, gyro: bool, band: float,
              derivative_filter: float, targets: RobustTargets, seed: int, restarts: int,
              maxiter: int = 250, progress: Callable[[], None] | None = None,
              nominal: PIDGains | None = None) -> LoopResult:
    """One loop's robust gains over ``plants`` (module docstring), searched from ``start``
    and seeded starts about it; ``nominal`` (default ``start``) is the design it is
    compared with."""
    nominal = start if nominal is None else nominal
    omega = frequency_grid(h)
    sign = 1.0 if nominal.kp >= 0 else -1.0
    has_d = nominal.kd != 0.0
    calls = 0

    def gains(x: np.ndarray) -> PIDGains:
        kp, ki = sign * math.exp(x[0]), sign * math.exp(x[1])
        kd = sign * math.exp(x[2]) if has_d else 0.0
        b = float(np.clip(x[-1], 0.0, 1.0))
        t_f = (kd / kp) / derivative_filter if has_d else 0.0
        return PIDGains(kp=kp, ki=ki, kd=kd, t_f=t_f, b=b, t_y=nominal.t_y)

    def evaluate(g: PIDGains) -> list[LoopEvaluation]:
        return [evaluate_loop(g, p, h, gyro, band, targets, omega) for p in plants]

    def cost(x: np.ndarray) -> float:
        nonlocal calls
        calls += 1
        if progress is not None and calls % 25 == 0:
            progress()
        evs = evaluate(gains(x))
        viol = _violation(evs, targets)
        worst = max(e.iae for e in evs)
        return (worst if math.isfinite(worst) else 0.0) + 1e3 * viol + 1e2 * max(0.0, x[-1] - 1.0) ** 2 \
            + 1e2 * max(0.0, -x[-1]) ** 2

    x_nom = np.array([math.log(abs(start.kp)), math.log(abs(start.ki))]
                     + ([math.log(abs(start.kd))] if has_d else []) + [start.b])
    rng = np.random.default_rng(np.random.SeedSequence([seed, sum(map(ord, name))]))
    starts = [x_nom, np.concatenate([x_nom[:-1], [0.5]])]
    for _ in range(restarts):
        starts.append(np.concatenate([x_nom[:-1] + rng.normal(0.0, 0.7, len(x_nom) - 1), [rng.uniform(0.2, 1.0)]]))
    best_x, best_f = x_nom, math.inf
    for x0 in starts:
        r = scipy.optimize.minimize(cost, x0, method="Nelder-Mead",
                                    options={"maxiter": maxiter, "xatol": 1e-3, "fatol": 1e-4, "adaptive": True})
        if r.fun < best_f:
            best_x, best_f = r.x, float(r.fun)
    g = gains(best_x)
    evs, nom = tuple(evaluate(g)), tuple(evaluate(nominal))
    return LoopResult(name, g, max(e.iae for e in evs), max(e.iae for e in nom), _met(evs, targets),
                      _met(nom, targets), evs, nom, _binding(evs, targets), calls)


#: the order the loops are tuned in: inner loops first, the outer depth loop last
_ORDER = ("pitch", "heading", "speed", "depth")


@dataclass(frozen=True)
class RobustPID:
    """The robust cruise gains (a gains file's content) and each loop's result."""

    gains: AutopilotGains
    loops: dict[str, LoopResult]
    design_set: str
    seed: int

    @property
    def feasible(self) -> bool:
        return all(r.feasible for r in self.loops.values())

    def summary(self) -> dict[str, object]:
        return {"design_set": self.design_set, "seed": self.seed, "feasible": self.feasible,
                "loops": {k: r.summary() for k, r in self.loops.items()}}


def tune_robust_cruise(design_vehicle: Vehicle, sc: Scenario | DesignRequest, ds: DesignSet, *,
                       targets: RobustTargets = RobustTargets(), seed: int = 0, restarts: int = 3,
                       maxiter: int = 250, sweeps: int = 1,
                       progress: Callable[[str], None] | None = None) -> RobustPID:
    """The cruise autopilot's gains tuned over ``ds`` at the request's trim (module
    docstring), starting from the nominal design on ``design_vehicle``; its settings (the
    pitch bound, anti-windup) the nominal's."""
    req = DesignRequest.of(sc)
    if req.mode != "cruise":
        raise InputError(f"mode = {req.mode!r}: the robust PID tuner tunes the cruise autopilot "
                         "(the glide's is future work)")
    seed = integer_in("seed", seed, 0, 2**32 - 1)
    restarts = integer_in("restarts", restarts, 0, 50)
    maxiter = integer_in("maxiter", maxiter, 10, 100_000)
    sweeps = integer_in("sweeps", sweeps, 1, 10)
    design: CruiseDesign = autopilots.pid_design(design_vehicle, req)
    h = design.h
    band = 0.02
    current = {k: v.gains for k, v in design.loops.items()}
    results: dict[str, LoopResult] = {}
    for sweep in range(sweeps):
        # inner loops first; each on every member with the others closed by the current gains
        for name in _ORDER:
            lp = topology.loop_named("cruise", name)
            plants = [p.with_response(frequency_grid(h), h) for p in loop_plants(ds, req, name, h, current)]
            tick = (lambda n=name: progress(n)) if progress is not None else None
            results[name] = tune_loop(name, current[name], plants, h, gyro=lp.rate is not None, band=band,
                                      derivative_filter=getattr(design.targets, name).derivative_filter,
                                      targets=targets, seed=seed + sweep, restarts=restarts, maxiter=maxiter,
                                      progress=tick, nominal=design.loops[name].gains)
            current[name] = results[name].gains
    nominal = autopilots.pid_autopilot(design_vehicle, req).gains
    gains = AutopilotGains("cruise", h, nominal.trims, {k: results[k].gains for k in nominal.gains}, nominal.settings)
    return RobustPID(gains, results, ds.name, seed)


def tradeoff(design_vehicle: Vehicle, sc: Scenario | DesignRequest, ds: DesignSet, loop: str,
             floors: tuple[float, ...], *, targets: RobustTargets = RobustTargets(), seed: int = 0,
             restarts: int = 1, maxiter: int = 150) -> list[dict[str, object]]:
    """What robustness costs: the cruise ``loop`` tuned over ``ds`` (the other loops at
    their nominal gains) for each disk-margin floor of ``floors``, the strictest first and
    each next from the last met gains; per floor (ascending) the worst member's IAE [s],
    whether every constraint was met, the worst disk margin reached, and the gains."""
    req = DesignRequest.of(sc)
    design: CruiseDesign = autopilots.pid_design(design_vehicle, req)
    h, lp = design.h, topology.loop_named("cruise", loop)
    current = {k: v.gains for k, v in design.loops.items()}
    plants = [p.with_response(frequency_grid(h), h) for p in loop_plants(ds, req, loop, h, current)]
    rows = []
    start = current[loop]
    # the strictest floor first, each next one started from the last one's gains (met under
    # a laxer floor too): the curve cannot get worse as the floor drops, as a local search
    # from independent starts let it (0.40: 5.14 s against 0.55: 5.03 s, measured)
    for floor in sorted(floors, reverse=True):
        t = dataclasses.replace(targets, disk_floor=float(floor))
        r = tune_loop(loop, start, plants, h, gyro=lp.rate is not None, band=0.02,
                      derivative_filter=getattr(design.targets, loop).derivative_filter, targets=t, seed=seed,
                      restarts=restarts, maxiter=maxiter, nominal=current[loop])
        if r.feasible:
            start = r.gains
        rows.append({"disk_floor": float(floor), "worst_iae_s": r.worst_iae, "feasible": r.feasible,
                     "worst_disk_margin": min(e.disk_margin for e in r.evaluations),
                     "nominal_worst_iae_s": r.nominal_worst_iae, "gains": dataclasses.asdict(r.gains)})
    return sorted(rows, key=lambda row: row["disk_floor"])
