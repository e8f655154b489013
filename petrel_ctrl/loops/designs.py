"""A scenario's autopilot designs as linear loops, and their margins across the trim family.

:func:`design_loops` gives, for a scenario and a registered controller kind, one
(plant, controller) pair per phase the autopilot runs: cruise (one per scheduled model for
a speed-scheduled MPC), or the glide's dive and climb.  The controller is designed on
``vehicle``; the plant is ``plant_vehicle``'s sampled linearisation at the same trim
specification (default the design model itself), so the same call analyses the design on
the other reading or on a perturbed plant.

:func:`envelope_margins` analyses the nominal design across the trim family (cruise:
speeds; glide: path angles) with the design fixed (the scenario's, as a fixed-gain
autopilot flies there) or rebuilt at each point (a scheduled design): where a fixed design
loses margin.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import control

from .. import kinds
from ..control.interface import References
from ..params import Vehicle
from ..scenario import Scenario
from ..signals import CONTROL_NAMES, STATE_INDEX
from ..trim import trim_cruise, trim_glide
from .checks import DesignLoop, plant_trim
from .frequency import MeasuredResponse, measure_response
from .lti import ControllerLTI, sampled_plant
from .sensitivity import LoopAnalysis, analyse_loop

__all__ = ["DesignLoop", "design_loops", "envelope_margins", "fixed_phase_autopilot",
           "FREQUENCY_CHANNELS", "measure_design_channels", "ENVELOPE"]

#: the trim families the envelope is judged on (the stability report's, review --envelope's):
#: cruise speeds [m/s], glide path angles [deg]
ENVELOPE: dict[str, tuple[float, ...]] = {"cruise": (0.8, 1.0, 1.25, 1.5, 1.75, 2.0),
                                          "glide": (22.0, 26.0, 30.0, 35.0, 40.0, 45.0)}

# the registry (petrel_ctrl.kinds) imports loops.checks and loops.lti, so this module reads
# it only when called: at import time it may be half built

def design_loops(vehicle: Vehicle, sc: Scenario, controller: str,
                 plant_vehicle: Vehicle | None = None) -> list[DesignLoop]:
    """The loops of ``controller`` (a registered kind's name, :data:`petrel_ctrl.kinds.NAMES`)
    designed on ``vehicle`` for ``sc``, closed on ``plant_vehicle`` (default ``vehicle``);
    one per phase (module docstring)."""
    kind = kinds.get(controller)
    return kind.design_loops(vehicle, sc, vehicle if plant_vehicle is None else plant_vehicle)


def _at(sc: Scenario, value: float) -> Scenario:
    """The scenario moved to another trim of its family (cruise speed [m/s] or glide path
    angle [deg])."""
    if sc.mode == "cruise":
        return dataclasses.replace(sc, initial_speed=float(value), speed_ref=((0.0, float(value)),))
    assert sc.glide is not None
    return dataclasses.replace(sc, glide=dataclasses.replace(sc.glide, path_angle_deg=float(value)))


def envelope_margins(vehicle: Vehicle, sc: Scenario, controller: str, values: Sequence[float], *,
                     scheduled: bool = False, plant_vehicle: Vehicle | None = None) -> list[dict[str, object]]:
    """Loop analysis of ``controller`` at every trim of ``values`` (cruise speeds [m/s] or
    glide path angles [deg]), one row per trim and phase.

    ``scheduled=False``: the scenario's own design (at its trim) closed on each trim's
    plant; True: the design rebuilt at each trim.  A trim that does not exist, or an
    analysis that fails, gives a row with verdict 'incomplete' and the reason.
    """
    rows: list[dict[str, object]] = []
    scenarios = [_at(sc, v) for v in values]  # a value outside the scenario's range: its error, first
    nominal = None if scheduled else design_loops(vehicle, sc, controller)
    pv = vehicle if plant_vehicle is None else plant_vehicle
    for v, here in zip(values, scenarios):
        try:
            if nominal is None:
                pairs = [(d.phase, d.plant, d.controller) for d in design_loops(vehicle, here, controller, pv)]
            else:
                # the fixed design: each nominal phase's controller on this trim's plant (no
                # design here: only the plant at the same phase's trim specification)
                pairs = [(d.phase, _phase_plant(pv, here, d), d.controller) for d in nominal]
            for phase, plant, K in pairs:
                a = analyse_loop(plant, K)
                rows.append({"value": float(v), "phase": phase, "verdict": a.verdict,
                             "spectral_radius": a.spectral_radius,
                             "input_disk_margin": min(c.disk.alpha for c in a.inputs),
                             "multiloop_input_disk_margin": a.multiloop_input.alpha,
                             "multiloop_output_disk_margin": a.multiloop_output.alpha,
                             "min_phase_margin_deg": min(abs(c.phase_margin_deg) for c in a.inputs),
                             "reason": ""})
        except Exception as exc:  # noqa: BLE001  a point without a trim or analysis is reported, not fatal
            rows.append({"value": float(v), "phase": "", "verdict": "incomplete", "spectral_radius": math.nan,
                         "input_disk_margin": math.nan, "multiloop_input_disk_margin": math.nan,
                         "multiloop_output_disk_margin": math.nan, "min_phase_margin_deg": math.nan,
                         "reason": f"{type(exc).__name__}: {exc}"[:300]})
    return rows


def _phase_plant(pv: Vehicle, sc: Scenario, d: DesignLoop) -> control.StateSpace:
    """The sampled plant of ``pv`` at the scenario's trim for the loop's phase (cruise at its
    speed; the glide's dive or climb at its path angle), with the loop's own outputs and
    dropped states."""
    depth = sc.initial_depth
    if sc.mode == "cruise":
        tp = trim_cruise(pv, float(sc.initial_speed), depth=depth)
    else:
        assert sc.glide is not None
        sign = -1.0 if d.phase == "dive" else 1.0
        tp = trim_glide(pv, sign * math.radians(sc.glide.path_angle_deg), m0=sc.glide.m0, depth=depth)
    kept = set(d.plant.state_labels)
    drop = tuple(n for n in ("x", "y", "z") if n not in kept)
    return sampled_plant(tp, d.controller.h, CONTROL_NAMES, list(d.plant.output_labels), drop=drop)

def fixed_phase_autopilot(vehicle: Vehicle, sc: Scenario, controller: str) -> tuple[object, ControllerLTI]:
    """The scenario's autopilot (of the registered kind ``controller``, designed on
    ``vehicle``) held in its first phase (cruise, or the glide's dive: the sawtooth's depth
    band opened so that it never switches to the climb), and that phase's LTI form: for
    measuring a closed-loop frequency response over runs longer than a yo (each kind's
    ``fixed_phase`` says what else it opens)."""
    return kinds.get(controller).fixed_phase(vehicle, sc)


#: the design channels whose closed-loop response :func:`measure_design_channels` measures,
#: by mode: (command excited, outputs)
FREQUENCY_CHANNELS: dict[str, tuple[tuple[str, tuple[str, ...]], ...]] = {
    "cruise": (("delta_h", ("theta", "q")), ("delta_v", ("psi", "r")), ("n", ("u",))),
    "glide": (("lp", ("theta", "q")), ("gamma_r", ("psi", "r"))),
}


def measure_design_channels(vehicle: Vehicle, sc: Scenario, controller: str, analysis: LoopAnalysis, *,
                            fractions: Sequence[float] = (0.02, 0.1, 0.3, 0.7),
                            factors: Sequence[float] = (0.5, 1.0, 2.0), periods: int = 3,
                            max_run_s: float = 4000.0, channels: Sequence[str] | None = None,
                            plant_vehicle: Vehicle | None = None) -> dict[str, MeasuredResponse]:
    """The closed-loop response of each design channel (:data:`FREQUENCY_CHANNELS`) of the
    scenario's first phase, measured on the nonlinear plant: a sinusoidal input disturbance
    on the command at ``factors`` times the loop's gain crossover at that input (from
    ``analysis``; frequencies whose run would exceed ``max_run_s`` [s], or reach Nyquist,
    are left out), with amplitudes ``fractions`` of the distance from the trim to the nearer
    Table 3 limit of the command."""
    ap, lti = fixed_phase_autopilot(vehicle, sc, controller)
    pv = vehicle if plant_vehicle is None else plant_vehicle
    tp = plant_trim(pv, lti.trim, sc.mode)
    crossover = {c.channel: c.gain_crossover for c in analysis.inputs}
    out: dict[str, MeasuredResponse] = {}
    refs = None
    if sc.mode == "glide":
        refs = References(depth=math.nan, heading=float(tp.x[STATE_INDEX["psi"]]), speed=math.nan)
    for inp, outs in FREQUENCY_CHANNELS[sc.mode]:
        if channels is not None and inp not in channels:
            continue
        wc = crossover.get(inp, math.nan)
        if not math.isfinite(wc) or wc <= 0:
            continue
        w = [f * wc for f in factors if f * wc < 0.9 * math.pi / lti.h
             and periods * 2 * math.pi / (f * wc) <= max_run_s]
        if not w:
            continue
        k = CONTROL_NAMES.index(inp)
        lo, hi = tp.vehicle.limits.bounds(inp)
        if inp == "n":
            lo = 0.0  # forward thrust only, as the controllers
        room = min(hi - tp.u[k], tp.u[k] - lo)
        amps = [f * room for f in fractions]
        out[inp] = measure_response(tp, inp, outs, w, amps, h=lti.h, controller=ap, lti=lti, refs=refs,
                                    periods=periods, max_settle=max_run_s)
    return out
