"""Worst-case analysis of any controller kind over a design set, and the robust stability
margin over its box.

:func:`robust_review` closes the nominal design (designed on the design model for the
scenario's request) on every member's sampled linearisation at the same trim
specification (:meth:`ControllerKind.design_loops`), and per member and phase computes:

* ``spectral_radius`` (stable below 1) and ``least_damping`` of the closed loop;
* ``input_disk_margin``: the smallest loop-at-a-time disk margin at the plant inputs, and
  the multi-loop disk margins at the inputs and outputs (:func:`petrel_ctrl.loops.analyse_loop`);
* the linear closed loop's unit step from each reference the scenario steps (cruise depth
  and heading; glide heading): ``overshoot_pct`` [% of the step] and ``settling_s`` [s,
  into the spec's band; inf if not within the window];
* ``noise_rate_ratio``: the largest RMS command change per sample from the scenario's
  sensor noise over the actuator's rate limit per sample.

Each criterion's worst member is named.  :func:`stability_margin` is the robust stability
margin: the largest scaling ``k`` of the box about its centre that the closed loop stays
stable on (> 1: stable over the whole box), searched as ``wcgain`` does, locally, from the
worst members: along rays from the centre through each start, each start first pushed to
the box's corner that most destabilises it (a coordinate at a time).

Units: SI; margins dimensionless; the box in unit coordinates (:mod:`.designset`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .. import kinds
from ..errors import ParameterError, TrimError
from ..loops.checks import noise_to_command
from ..loops.sensitivity import analyse_loop, closed_loop
from ..params import Vehicle
from ..request import DesignRequest
from ..scenario import Scenario
from ..signals import CONTROL_NAMES
from ..campaign.spec import load_vehicle
from .designset import DesignSet, box_parameters, box_plant
from .loop import _reference_step, unit_step

__all__ = ["MemberResult", "RobustReview", "robust_review", "member_result", "StabilityMargin",
           "stability_margin", "CRITERIA"]

#: criterion -> (the member result's attribute, True if larger is worse)
CRITERIA: dict[str, tuple[str, bool]] = {
    "spectral_radius": ("spectral_radius", True),
    "least_damping": ("least_damping", False),
    "input_disk_margin": ("input_disk_margin", False),
    "multiloop_input_disk_margin": ("multiloop_input_disk_margin", False),
    "multiloop_output_disk_margin": ("multiloop_output_disk_margin", False),
    "noise_rate_ratio": ("noise_rate_ratio", True),
}
#: the references a scenario's steps are judged on, by mode: (reference, output, name)
_STEPS = {"cruise": (("ref:z", "z", "depth"), ("ref:psi", "psi", "heading")),
          "glide": (("ref:psi", "psi", "heading"),)}


@dataclass(frozen=True)
class MemberResult:
    """One member's closed loop in one phase (module docstring); ``error`` says why a
    member could not be analysed (its numbers are then NaN)."""

    label: str
    phase: str
    spectral_radius: float
    least_damping: float
    input_disk_margin: float
    multiloop_input_disk_margin: float
    multiloop_output_disk_margin: float
    noise_rate_ratio: float
    overshoot_pct: dict[str, float] = field(default_factory=dict)
    settling_s: dict[str, float] = field(default_factory=dict)
    error: str = ""

    @property
    def stable(self) -> bool:
        return self.spectral_radius < 1.0

    def summary(self) -> dict[str, object]:
        return {"label": self.label, "phase": self.phase, "stable": self.stable,
                **{k: getattr(self, a) for k, (a, _) in CRITERIA.items()},
                "overshoot_pct": dict(self.overshoot_pct), "settling_s": dict(self.settling_s), "error": self.error}


@dataclass(frozen=True)
class RobustReview:
    """Every member's results and, per criterion, the worst member."""

    controller: str
    scenario: str
    design_set: str
    members: tuple[MemberResult, ...]

    def worst(self) -> dict[str, dict[str, object]]:
        """Per criterion (and per step's overshoot and settling): the worst value and its
        member and phase; members that could not be analysed are listed apart."""
        ok = [m for m in self.members if not m.error]
        out: dict[str, dict[str, object]] = {}
        for name, (attr, larger_worse) in CRITERIA.items():
            vals = [(getattr(m, attr), m) for m in ok if math.isfinite(getattr(m, attr))]
            if vals:
                v, m = (max if larger_worse else min)(vals, key=lambda t: t[0])
                out[name] = {"value": v, "member": m.label, "phase": m.phase}
        for table in ("overshoot_pct", "settling_s"):
            for step in sorted({k for m in ok for k in getattr(m, table)}):
                vals = [(getattr(m, table)[step], m) for m in ok if step in getattr(m, table)]
                v, m = max(vals, key=lambda t: t[0] if math.isfinite(t[0]) else math.inf)
                out[f"{step}_{table}"] = {"value": v, "member": m.label, "phase": m.phase}
        return out

    @property
    def all_stable(self) -> bool | None:
        """True if every member's closed loop is stable; None if any member could not be
        analysed (incomplete, not a pass)."""
        if not self.members or any(m.error for m in self.members):
            return None
        return all(m.stable for m in self.members)

    def summary(self) -> dict[str, object]:
        return {"controller": self.controller, "scenario": self.scenario, "design_set": self.design_set,
                "all_stable": self.all_stable, "members_analysed": sum(not m.error for m in self.members),
                "members_failed": [m.label for m in self.members if m.error],
                "worst": self.worst(), "members": [m.summary() for m in self.members]}


def member_result(label: str, phase: str, plant, ctrl, sc: Scenario, vehicle: Vehicle,
                  step_duration: float = 400.0) -> MemberResult:
    """One member's :class:`MemberResult` of the loop (``plant``, ``ctrl``) (module docstring)."""
    a = analyse_loop(plant, ctrl)
    over: dict[str, float] = {}
    settle: dict[str, float] = {}
    noise = math.nan
    if a.stable:
        cl = closed_loop(plant, ctrl)
        A = np.asarray(cl.A)
        for ref, out, name in _STEPS[sc.mode]:
            if ref not in ctrl.references or out not in cl.output_labels:
                continue
            i, o = list(cl.input_labels).index(ref), list(cl.output_labels).index(out)
            y = unit_step(A, np.asarray(cl.B)[:, [i]], np.asarray(cl.C)[[o]], int(round(step_duration / ctrl.h)),
                          float(np.asarray(cl.D)[o, i]))
            over[name], settle[name] = _reference_step(y, ctrl.h, sc.spec.settle_band)
        dn = noise_to_command(plant, ctrl, sc.noise.sigmas())
        rates = dict(zip(CONTROL_NAMES, vehicle.actuators.rate))
        noise = max(v / (rates[c] * ctrl.h) for c, v in dn.items())
    return MemberResult(label, phase, a.spectral_radius, a.least_damping,
                        min(c.disk.alpha for c in a.inputs), a.multiloop_input.alpha, a.multiloop_output.alpha,
                        noise, over, settle)


def robust_review(controller: str, design_vehicle: Vehicle, sc: Scenario, ds: DesignSet, *,
                  progress: Callable[[int, int], None] | None = None, **build: object) -> RobustReview:
    """The design of kind ``controller`` (designed on ``design_vehicle`` for the scenario's
    request; ``build``: the kind's design options, e.g. the PID's ``gains``) closed on every member of
    ``ds`` (module docstring).  A member without a trim or analysis is recorded with the
    reason, never dropped."""
    kind = kinds.get(controller)
    req = DesignRequest.of(sc)
    results: list[MemberResult] = []
    for k, m in enumerate(ds.members):
        try:
            for d in kind.design_loops(design_vehicle, req, m.vehicle, **build):
                results.append(member_result(m.label, d.phase, d.plant, d.controller, sc, design_vehicle))
        except Exception as exc:  # noqa: BLE001  an unanalysable member is reported, not fatal
            nan = math.nan
            results.append(MemberResult(m.label, "", nan, nan, nan, nan, nan, nan,
                                        error=f"{type(exc).__name__}: {exc}"[:300]))
        if progress is not None:
            progress(k + 1, len(ds.members))
    return RobustReview(controller, sc.name, ds.name, tuple(results))


@dataclass(frozen=True)
class StabilityMargin:
    """The robust stability margin (module docstring).

    ``k``: the largest box scaling found stable (if none of the searched points was
    unstable: "at least" ``k``, ``k_max`` or where the rays met an invalid plant first);
    ``q`` and ``parameters``: the destabilising (unstable, within ``tol`` of ``k``)
    point found at the smallest scaling (None if none), ``alternative`` its plant;
    ``evaluations``: the closed loops computed.
    """

    k: float
    k_max: float
    at_least: bool
    alternative: str | None
    q: tuple[float, ...] | None
    parameters: tuple[tuple[str, float], ...] | None
    evaluations: int
    why: str = ""

    def summary(self) -> dict[str, object]:
        return {"k": self.k, "k_max": self.k_max, "at_least": self.at_least, "alternative": self.alternative,
                "q": None if self.q is None else list(self.q),
                "parameters": None if self.parameters is None else dict(self.parameters),
                "evaluations": self.evaluations, "why": self.why}


def stability_margin(controller: str, design_vehicle: Vehicle, sc: Scenario, ds: DesignSet, *,
                     starts: int = 4, k_max: float = 3.0, tol: float = 0.02,
                     review: RobustReview | None = None, **build: object) -> StabilityMargin:
    """The robust stability margin of the nominal design over ``ds``'s box (module
    docstring): from the ``starts`` members of largest spectral radius (of ``review``, or
    of a new :func:`robust_review`), each pushed to its most destabilising corner, the
    smallest scaling along each ray that is unstable, to ``tol``; searched up to ``k_max``.
    A scaled plant that is no valid vehicle (a factor past its parameter's range) ends its
    ray there (the margin is then of the valid box)."""
    kind = kinds.get(controller)
    req = DesignRequest.of(sc)
    d = len(ds.uncertain)
    evaluations = 0

    def rho(alt: str, q: np.ndarray) -> float:
        nonlocal evaluations
        evaluations += 1
        try:
            loops = kind.design_loops(design_vehicle, req, box_plant(ds, alt, q), **build)
            return max(float(np.max(np.abs(np.linalg.eigvals(np.asarray(closed_loop(lp.plant, lp.controller).A)))))
                       for lp in loops)
        except (ParameterError, TrimError):
            return math.nan  # not a valid plant, or no trim: the edge of what can be analysed

    if d == 0:
        return StabilityMargin(math.inf, k_max, True, None, None, None, 0, "no uncertain parameters")
    review = review or robust_review(controller, design_vehicle, sc, ds, **build)
    by_member = {m.label: m for m in ds.members}
    ranked = sorted((r for r in review.members if not r.error), key=lambda r: -r.spectral_radius)
    picks: list[tuple[str, np.ndarray]] = []  # (alternative, unit coordinates) to start from
    picked: set[str] = set()  # a glide member has a result per phase: started from once
    for r in ranked:
        m = by_member[r.label]
        if len(picks) < starts and m.label not in picked and any(abs(x - 0.5) > 1e-12 for x in m.q):
            picked.add(m.label)
            picks.append((m.alternative, np.asarray(m.q)))
    # too few members off the box's centre (a set of nominals): seeded random corners too,
    # so that the margin is always searched for, never claimed from nothing
    rng = np.random.default_rng(np.random.SeedSequence([ds.seed, 104729]))
    for k in range(starts - len(picks)):
        picks.append((ds.alternatives[k % len(ds.alternatives)], rng.integers(0, 2, d).astype(float)))
    best_k, best, searched = k_max, None, k_max
    for alt, q0 in picks:
        corner = _worst_corner(lambda q, a=alt: rho(a, q), q0)
        direction = corner - 0.5  # unit box: |direction|_inf = 0.5 at k = 1
        t, reach, t_bad = _first_unstable(lambda t, a=alt: rho(a, 0.5 + t * direction), best_k, tol)
        if t is not None and t < best_k:
            best_k, best = t, (alt, 0.5 + t_bad * direction)
        elif t is None:
            searched = min(searched, reach)
    if best is None:
        why = (f"no instability found up to {searched:g} times the box" if searched == k_max else
               f"no instability found on the valid plants, up to {searched:g} times the box (beyond it a scaled "
               "parameter left its valid range)")
        return StabilityMargin(searched, k_max, True, None, None, None, evaluations, why)
    alt, q = best
    nominal = load_vehicle(alt)
    return StabilityMargin(best_k, k_max, False, alt, tuple(map(float, q)),
                           box_parameters(ds.uncertain, nominal, q), evaluations)


def _worst_corner(f: Callable[[np.ndarray], float], q0: np.ndarray) -> np.ndarray:
    """The corner of the unit box nearest ``q0``, then each coordinate flipped where that
    raises ``f`` (one sweep, in the order of |q0 - 0.5|, smallest first)."""
    q = np.where(q0 >= 0.5, 1.0, 0.0)
    best = f(q)
    for i in np.argsort(np.abs(q0 - 0.5)):
        trial = q.copy()
        trial[i] = 1.0 - trial[i]
        v = f(trial)
        if math.isfinite(v) and (not math.isfinite(best) or v > best):
            q, best = trial, v
    return q


def _first_unstable(f: Callable[[float], float], k_max: float,
                    tol: float) -> tuple[float | None, float, float | None]:
    """Along a ray, by bisection to ``tol`` after a coarse scan (steps of 0.25): the largest
    scaling found stable below the first with f >= 1 (None if none is unstable up to
    k_max), how far the ray was searched (k_max, or the last scaling before f was NaN: no
    valid plant, the ray's end), and the unstable scaling (None)."""
    lo = 0.0
    hi = None
    for t in np.arange(0.25, k_max + 1e-9, 0.25):
        v = f(float(t))
        if not math.isfinite(v):
            return None, lo, None
        if v >= 1.0:
            hi = float(t)
            break
        lo = float(t)
    if hi is None:
        return None, k_max, None
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        v = f(mid)
        if math.isfinite(v) and v >= 1.0:
            hi = mid
        else:
            lo = mid
    return lo, lo, hi
