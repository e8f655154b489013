"""A scenario's autopilot designs as linear loops, and their margins across the trim family.

:func:`design_loops` gives, for a scenario and a controller ('pid' or 'mpc'), one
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
import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import control

from .. import autopilots
from ..errors import InputError
from ..params import Vehicle
from ..scenario import Scenario
from ..signals import CONTROL_NAMES, STATE_INDEX
from ..trim import TrimPoint, trim_cruise, trim_glide
from .frequency import MeasuredResponse, measure_response
from .lti import ControllerLTI, mpc_controller, pid_controller, sampled_plant
from .sensitivity import LoopAnalysis, analyse_loop

__all__ = ["CONTROLLERS", "DesignLoop", "design_loops", "envelope_margins", "fixed_phase_autopilot",
           "FREQUENCY_CHANNELS", "measure_design_channels"]

CONTROLLERS = ("pid", "mpc")
_PID_GLIDE_OUTPUTS = ("phi", "theta", "psi", "u", "q", "r")
_PID_CRUISE_OUTPUTS = ("z", "phi", "theta", "psi", "u", "q", "r")


@dataclass(frozen=True)
class DesignLoop:
    """One phase's loop: the sampled plant and the LTI controller (see the module docstring)."""

    phase: str
    plant: control.StateSpace
    controller: ControllerLTI

    def analyse(self) -> LoopAnalysis:
        return analyse_loop(self.plant, self.controller)


def _plant_trim(plant_vehicle: Vehicle, tp: TrimPoint, sc: Scenario) -> TrimPoint:
    """The plant's trim at the design trim's specification (speed and depth, or path angle,
    m0 and depth)."""
    depth = float(tp.x[STATE_INDEX["z"]])
    if sc.mode == "cruise":
        return trim_cruise(plant_vehicle, float(tp.outputs["speed"]), depth=depth)
    return trim_glide(plant_vehicle, float(tp.outputs["path_angle"]), m0=abs(float(tp.u[0])), depth=depth)


def design_loops(vehicle: Vehicle, sc: Scenario, controller: str,
                 plant_vehicle: Vehicle | None = None) -> list[DesignLoop]:
    """The loops of ``controller`` ('pid' or 'mpc') designed on ``vehicle`` for ``sc``,
    closed on ``plant_vehicle`` (default ``vehicle``); one per phase (module docstring).

    The glide PID's plant leaves out the depth (no loop feeds it back: the sawtooth
    supervisor, not a loop, turns the dive); the MPC measures it and keeps it.
    """
    if controller not in CONTROLLERS:
        raise InputError(f"controller = {controller!r}: expected one of {CONTROLLERS}")
    pv = vehicle if plant_vehicle is None else plant_vehicle
    out: list[DesignLoop] = []
    if controller == "pid":
        design = autopilots.pid_design(vehicle, sc)
        phases = ("cruise",) if sc.mode == "cruise" else ("dive", "climb")
        for ph in phases:
            K = pid_controller(design, ph if sc.mode == "glide" else "dive")
            tp = _plant_trim(pv, K.trim, sc)
            if sc.mode == "cruise":
                P = sampled_plant(tp, K.h, CONTROL_NAMES, _PID_CRUISE_OUTPUTS)
            else:
                P = sampled_plant(tp, K.h, CONTROL_NAMES, _PID_GLIDE_OUTPUTS, drop=("x", "y", "z"))
            out.append(DesignLoop(ph, P, K))
        return out
    for ph, K in _mpc_controllers(_MPCDesign(vehicle, sc.mode, sc.dt, sc.initial_speed, sc.initial_depth, sc.glide,
                                             sc.noise, sc.mpc, sc)):
        tp = _plant_trim(pv, K.trim, sc)
        out.append(DesignLoop(ph, sampled_plant(tp, K.h, CONTROL_NAMES, K.measured), K))
    return out


@dataclass(frozen=True)
class _MPCDesign:
    """What the MPC's design reads from a scenario (autopilots.mpc_autopilot), as a cache
    key: the references, currents and seeds a campaign varies between cases are not in it."""

    vehicle: Vehicle
    mode: str
    dt: float
    speed: float
    depth: float
    glide: object
    noise: object
    options: object
    scenario: Scenario = dataclasses.field(compare=False, hash=False, repr=False)


@functools.lru_cache(maxsize=16)
def _mpc_controllers(key: _MPCDesign) -> tuple[tuple[str, ControllerLTI], ...]:
    """(phase, controller) of the MPC designed on ``key.vehicle`` for ``key.scenario``;
    cached: a robust screen closes the one nominal design on every sampled plant, and
    building the autopilot (its QP matrices) was two thirds of the MPC screen's time.  The
    controllers are immutable, so sharing them is safe."""
    ap = autopilots.mpc_autopilot(key.vehicle, key.scenario)
    return tuple((ph, mpc_controller(mpc, ap.noise_meas, ph)) for ph, mpc in ap.mpcs.items())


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
    """The scenario's autopilot (PID or MPC, designed on ``vehicle``) held in its first
    phase (cruise, or the glide's dive: the sawtooth's depth band opened so that it never
    switches to the climb), and that phase's LTI form: for measuring a closed-loop frequency
    response over runs longer than a yo.  In glide the MPC's depth bounds are opened too
    (0-1000 m, their widest): a dive of the length a slow heading sinusoid needs would
    otherwise ride the soft bottom bound, a constraint and not the loop being measured."""
    if controller not in CONTROLLERS:
        raise InputError(f"controller = {controller!r}: expected one of {CONTROLLERS}")
    if controller == "pid":
        ap = autopilots.pid_autopilot(vehicle, sc)
        if sc.mode == "glide":
            ap.depth_top, ap.depth_bottom = -math.inf, math.inf
        return ap, pid_controller(autopilots.pid_design(vehicle, sc), "dive")
    if sc.mode == "glide":
        sc = dataclasses.replace(sc, mpc=dataclasses.replace(sc.mpc, depth_min=0.0, depth_max=1000.0))
    ap = autopilots.mpc_autopilot(vehicle, sc)
    if sc.mode == "glide":
        ap.depth_band = (-math.inf, math.inf)
    phase = next(iter(ap.mpcs)) if sc.mode == "cruise" else "dive"
    if ap.schedule:
        raise InputError("fixed_phase_autopilot: a speed-scheduled MPC switches models; give a scenario without "
                         "[mpc] schedule")
    return ap, mpc_controller(ap.mpcs[phase], ap.noise_meas, phase)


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
    tp = _plant_trim(pv, lti.trim, sc)
    crossover = {c.channel: c.gain_crossover for c in analysis.inputs}
    out: dict[str, MeasuredResponse] = {}
    refs = None
    if sc.mode == "glide":
        from ..control.interface import References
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
