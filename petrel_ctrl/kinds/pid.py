"""The PID controller kind: the cascaded PID autopilots tuned from the linear models
(:mod:`petrel_ctrl.control.autopilot`), as the workbench designs, flies, screens and
reviews them.

* **loops**: one per phase (cruise; the glide's dive and climb), every loop of the design
  together (:func:`petrel_ctrl.loops.pid_controller`); the glide's plant leaves out the
  depth (no loop feeds it back: the sawtooth supervisor, not a loop, turns the dive);
* **review**: the closed-loop checks of every phase, the zero-order hold's phase lag
  w_c h / 2 at each loop's crossover (warn above 10 deg), and the cruise cascade's
  separation (depth crossover at most pitch crossover / separation);
* **screen**: the nominal design's continuous PIDs closed one loop at a time on the
  perturbed plant's linearisation at its own trim (cruise: the scenario's speed and depth;
  glide: the dive at the scenario's path angle and m0), actuators included: pitch inside
  depth, heading, speed (cruise); pitch and heading (glide).  Stable: every eigenvalue
  Re < 0 (x, y, and in glide z, dropped: no loop feeds them back).  The margins are
  loop-at-a-time at the plant input (each actuator's loop broken, the others closed): the
  smallest disk margin and phase margin over the loops, both 0 when the closed loop is
  unstable.  The sample-and-hold's half-sample delay is neglected (h / 2 = 0.05 s in
  cruise, 0.25 s in glide, against crossovers below 1 rad/s: a few degrees of phase).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import control
import numpy as np

from .. import autopilots
from ..analysis import margins, siso
from ..control import autopilot
from ..control.autopilot import topology
from ..control.tuning import close_loop_on
from ..control.tuning.loop import pid_tf
from ..errors import GainsError
from ..linearization import linearize
from ..params import Vehicle
from ..request import DesignRequest
from ..scenario import Scenario
from ..signals import CONTROL_NAMES
from ..trim import trim_cruise, trim_glide
from ..loops.checks import Check, DesignLoop, Review, loop_checks, plant_trim
from ..loops.lti import ControllerLTI, pid_controller, sampled_plant
from .base import ControllerKind

__all__ = ["KIND", "build", "design_loops", "design_with_gains", "review", "screen", "fixed_phase", "pid_closed_loop"]

_GLIDE_OUTPUTS = ("phi", "theta", "psi", "u", "q", "r")
_CRUISE_OUTPUTS = ("z", "phi", "theta", "psi", "u", "q", "r")
#: the phase whose loops the screen closes, by mode (the glide's dive)
_SCREEN_PHASE = {"cruise": "cruise", "glide": "dive"}


def build(vehicle: Vehicle, req: DesignRequest, *, gains: autopilot.AutopilotGains | None = None,
          schedule: bool = False) -> autopilot.CruiseAutopilot | autopilot.GlideAutopilot:
    """The PID autopilot for a scenario, tuned on ``vehicle`` at its trim or from ``gains``
    (:func:`petrel_ctrl.autopilots.pid_autopilot`)."""
    return autopilots.pid_autopilot(vehicle, req, gains, schedule=schedule)


def design_loops(vehicle: Vehicle, req: DesignRequest, plant_vehicle: Vehicle, *,
                 gains: autopilot.AutopilotGains | None = None) -> list[DesignLoop]:
    """The design's loop per phase, closed on ``plant_vehicle`` (module docstring); with
    ``gains`` (a gains file at the request's trims) the loops those gains fly."""
    design = autopilots.pid_design(vehicle, req) if gains is None else design_with_gains(vehicle, req, gains)
    out: list[DesignLoop] = []
    for ph in ("cruise",) if req.mode == "cruise" else ("dive", "climb"):
        K = pid_controller(design, ph if req.mode == "glide" else "dive")
        tp = plant_trim(plant_vehicle, K.trim, req.mode)
        if req.mode == "cruise":
            P = sampled_plant(tp, K.h, CONTROL_NAMES, _CRUISE_OUTPUTS)
        else:
            P = sampled_plant(tp, K.h, CONTROL_NAMES, _GLIDE_OUTPUTS, drop=("x", "y", "z"))
        out.append(DesignLoop(ph, P, K))
    return out


def design_with_gains(vehicle: Vehicle, req: DesignRequest, gains: autopilot.AutopilotGains) -> Any:
    """The request's PID design with every loop's gains replaced by ``gains``' (a gains
    file tuned at the request's trims: another mode or trim is refused, naming both)."""
    if gains.mode != req.mode:
        raise GainsError(f"gains are for mode {gains.mode!r}, {req.origin} is {req.mode!r}")
    if req.mode == "cruise":
        here = {"cruise": {"speed": float(req.speed)}}
    else:
        pa = math.radians(req.glide.path_angle_deg)
        here = {"dive": {"path_angle": -pa, "m0": req.glide.m0}, "climb": {"path_angle": pa, "m0": req.glide.m0}}
    given = {ph: {k: float(v) for k, v in t.items()} for ph, t in gains.trims.items()}
    if any(not math.isclose(given.get(ph, {}).get(k, math.nan), v, rel_tol=1e-9, abs_tol=1e-12)
           for ph, t in here.items() for k, v in t.items()):
        raise GainsError(f"the gains were tuned at {given}; {req.origin}'s design is at {here}: tune them there")
    design = autopilots.pid_design(vehicle, req)  # tuned only for gains that can replace its own
    missing = sorted(set(design.loops) - set(gains.gains))
    if missing:
        raise GainsError(f"the gains have no loop {missing[0]!r} (a {req.mode} design's loops: {sorted(design.loops)})")
    def swapped(v: Any, g: Any) -> Any:
        # the loop's controller and loop transfer functions follow the gains (the screen
        # closes them); its achieved margins, step and poles are the nominal tuning's record
        C = pid_tf(g)
        return dataclasses.replace(v, gains=g, controller=C, loop=v.plant * C,
                                   explanation=f"gains from a gains file (the nominal tuning: {v.explanation})")

    return dataclasses.replace(design, loops={k: swapped(v, gains.gains[k]) for k, v in design.loops.items()})


def review(vehicle: Vehicle, sc: Scenario, plant_vehicle: Vehicle | None = None) -> Review:
    """The PID design review of a scenario (module docstring)."""
    design = autopilots.pid_design(vehicle, sc)
    checks: list[Check] = []
    for d in design_loops(vehicle, DesignRequest.of(sc), vehicle if plant_vehicle is None else plant_vehicle):
        checks += loop_checks(d.phase, d.plant, d.controller, sc, vehicle)[0]
    for name, loop in design.loops.items():
        lag = math.degrees(loop.crossover * design.h / 2)
        checks.append(Check(f"sampling of the {name} loop", name.split()[-1] if sc.mode == "glide" else "cruise",
                            "pass" if lag <= 10 else "warn", lag, "w_c h / 2 <= 10 deg",
                            f"crossover {loop.crossover:.3g} rad/s at h = {design.h:g} s"))
    if sc.mode == "cruise":
        ratio = design.loops["pitch"].crossover / design.loops["depth"].crossover
        sep = design.targets.separation
        checks.append(Check("cascade separation", "cruise", "pass" if ratio >= sep * (1 - 1e-9) else "warn", ratio,
                            f">= {sep:g}", "pitch crossover over depth crossover"))
    return Review(KIND.name, sc.mode, sc.name, tuple(checks))


def fixed_phase(vehicle: Vehicle, req: DesignRequest) -> tuple[Any, ControllerLTI]:
    """The autopilot held in its first phase (the glide's sawtooth band opened, so that it
    never turns the dive), and that phase's LTI form."""
    ap = autopilots.pid_autopilot(vehicle, req)
    if req.mode == "glide":
        ap.depth_top, ap.depth_bottom = -math.inf, math.inf
    return ap, pid_controller(autopilots.pid_design(vehicle, req), "dive")


def pid_closed_loop(design: Any, plant_sys: control.StateSpace, mode: str) -> control.StateSpace:
    """The nominal PID design closed on a plant's linearisation (actuators included)."""
    return _close(plant_sys, design, mode, topology.actuator_loops(mode))


def _close(sys: control.StateSpace, design: Any, mode: str,
           loops: tuple[topology.PIDLoop, ...]) -> control.StateSpace:
    """Close the given loops of the nominal design on sys, each with its outer loop (cruise
    pitch: the depth cascade), in the topology's wiring (control.autopilot.topology)."""
    L, phase = design.loops, _SCREEN_PHASE[mode]
    for lp in loops:
        sys = close_loop_on(sys, lp.command, lp.sensor, L[topology.gains_key(lp, phase)].controller, f"{lp.name}_ref")
        outer = topology.outer_loop(mode, lp)
        if outer is not None:
            sys = close_loop_on(sys, f"{lp.name}_ref", outer.sensor, L[topology.gains_key(outer, phase)].controller,
                                f"{outer.name}_ref")
    return sys


def _input_margins(design: Any, plant_sys: control.StateSpace, mode: str) -> tuple[float, float]:
    """Smallest disk margin alpha_max [-] and phase margin [deg] over the loops broken at the
    plant input (the other loops closed).  The disk margin, not the gain margin: the depth
    cascade's loop is conditionally stable (two integrators), so its classical gain margin
    is a gain *reduction*, and the smallest of such numbers says little."""
    L, phase = design.loops, _SCREEN_PHASE[mode]
    loops = topology.actuator_loops(mode)
    dm_min, pm_min = math.inf, math.inf
    for lp in loops:
        sys = _close(plant_sys, design, mode, tuple(o for o in loops if o is not lp))
        C = L[topology.gains_key(lp, phase)].controller
        outer = topology.outer_loop(mode, lp)
        if outer is not None:
            # u = -C_i (y_i + C_o y_o) with the references at zero: the loop is C_i (G_i + C_o G_o)
            C_o = L[topology.gains_key(outer, phase)].controller
            Lg = C * (siso(sys, lp.command, lp.sensor) + C_o * siso(sys, lp.command, outer.sensor))
        else:
            Lg = C * siso(sys, lp.command, lp.sensor)
        m = margins(Lg)
        dm_min = min(dm_min, m.disk_margin)
        pm_min = min(pm_min, m.phase_margin)
    return dm_min, pm_min


def screen(design_v: Vehicle, plant: Vehicle, req: DesignRequest, *,
           gains: autopilot.AutopilotGains | None = None) -> dict[str, Any]:
    """The linear screen of one plant (module docstring): ``stable``, ``max_real`` [1/s],
    ``disk_margin`` [-], ``phase_margin_deg`` [deg]; of the design ``gains`` give, if given."""
    design = autopilots.pid_design(design_v, req) if gains is None else design_with_gains(design_v, req, gains)
    if req.mode == "cruise":
        tp = trim_cruise(plant, req.speed, depth=req.depth)
    else:
        tp = trim_glide(plant, -math.radians(req.glide.path_angle_deg), m0=req.glide.m0, depth=req.depth)
    # x, y (and in glide z: the sawtooth supervisor, not a loop, turns the dive) are pure
    # integrators no loop feeds back; kept, they would put eigenvalues at 0
    sys = linearize(tp, drop=("x", "y") if req.mode == "cruise" else ("x", "y", "z"), actuators=True)
    cl = pid_closed_loop(design, sys, req.mode)
    ev = np.linalg.eigvals(np.asarray(cl.A))
    stable = bool(np.max(ev.real) < 0.0)
    # an unstable closed loop has no margin (as the MPC's and loops.analyse_loop say): a
    # loop-at-a-time margin of it describes nothing that flies
    dm, pm = _input_margins(design, sys, req.mode) if stable else (0.0, 0.0)
    return {"stable": stable, "max_real": float(np.max(ev.real)), "disk_margin": dm, "phase_margin_deg": pm}


KIND = ControllerKind(
    name="pid", summary="cascaded PID autopilots tuned from the linear models (PM, GM, damping, noise gain)",
    build=build, design_loops=design_loops, review=review, screen=screen, fixed_phase=fixed_phase,
    scheduled=lambda req: False, color="tab:blue", sim_cost_s=(0.0034, 0.0022))
