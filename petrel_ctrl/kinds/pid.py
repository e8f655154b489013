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

import math
from typing import Any

import control
import numpy as np

from .. import autopilots
from ..analysis import margins, siso
from ..control import autopilot
from ..control.tuning import close_loop_on
from ..linearization import linearize
from ..params import Vehicle
from ..scenario import Scenario
from ..signals import CONTROL_NAMES
from ..trim import trim_cruise, trim_glide
from ..loops.checks import Check, DesignLoop, Review, loop_checks, plant_trim
from ..loops.lti import ControllerLTI, pid_controller, sampled_plant
from .base import ControllerKind

__all__ = ["KIND", "build", "design_loops", "review", "screen", "fixed_phase", "pid_closed_loop"]

_GLIDE_OUTPUTS = ("phi", "theta", "psi", "u", "q", "r")
_CRUISE_OUTPUTS = ("z", "phi", "theta", "psi", "u", "q", "r")
#: the screen's loops by mode, and each loop's (command, measurement)
_SCREEN_LOOPS = {"cruise": ("pitch", "heading", "speed"), "glide": ("pitch dive", "heading dive")}
_LOOP_SIGNALS = {"pitch": ("delta_h", "theta"), "heading": ("delta_v", "psi"), "speed": ("n", "u"),
                 "pitch dive": ("lp", "theta"), "heading dive": ("gamma_r", "psi")}


def build(vehicle: Vehicle, sc: Scenario, *, gains: autopilot.AutopilotGains | None = None,
          schedule: bool = False) -> autopilot.CruiseAutopilot | autopilot.GlideAutopilot:
    """The PID autopilot for a scenario, tuned on ``vehicle`` at its trim or from ``gains``
    (:func:`petrel_ctrl.autopilots.pid_autopilot`)."""
    return autopilots.pid_autopilot(vehicle, sc, gains, schedule=schedule)


def design_loops(vehicle: Vehicle, sc: Scenario, plant_vehicle: Vehicle) -> list[DesignLoop]:
    """The design's loop per phase, closed on ``plant_vehicle`` (module docstring)."""
    design = autopilots.pid_design(vehicle, sc)
    out: list[DesignLoop] = []
    for ph in ("cruise",) if sc.mode == "cruise" else ("dive", "climb"):
        K = pid_controller(design, ph if sc.mode == "glide" else "dive")
        tp = plant_trim(plant_vehicle, K.trim, sc)
        if sc.mode == "cruise":
            P = sampled_plant(tp, K.h, CONTROL_NAMES, _CRUISE_OUTPUTS)
        else:
            P = sampled_plant(tp, K.h, CONTROL_NAMES, _GLIDE_OUTPUTS, drop=("x", "y", "z"))
        out.append(DesignLoop(ph, P, K))
    return out


def review(vehicle: Vehicle, sc: Scenario, plant_vehicle: Vehicle | None = None) -> Review:
    """The PID design review of a scenario (module docstring)."""
    design = autopilots.pid_design(vehicle, sc)
    checks: list[Check] = []
    for d in design_loops(vehicle, sc, vehicle if plant_vehicle is None else plant_vehicle):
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


def fixed_phase(vehicle: Vehicle, sc: Scenario) -> tuple[Any, ControllerLTI]:
    """The autopilot held in its first phase (the glide's sawtooth band opened, so that it
    never turns the dive), and that phase's LTI form."""
    ap = autopilots.pid_autopilot(vehicle, sc)
    if sc.mode == "glide":
        ap.depth_top, ap.depth_bottom = -math.inf, math.inf
    return ap, pid_controller(autopilots.pid_design(vehicle, sc), "dive")


def pid_closed_loop(design: Any, plant_sys: control.StateSpace, mode: str) -> control.StateSpace:
    """The nominal PID design closed on a plant's linearisation (actuators included)."""
    return _close(plant_sys, design, _SCREEN_LOOPS[mode])


def _close(sys: control.StateSpace, design: Any, loops: tuple[str, ...]) -> control.StateSpace:
    """Close the named nominal loops on sys (cruise: 'pitch' closes the depth cascade too)."""
    L = design.loops
    for name in loops:
        inp, meas = _LOOP_SIGNALS[name]
        sys = close_loop_on(sys, inp, meas, L[name].controller, f"{name}_ref")
        if name == "pitch" and "depth" in L:
            sys = close_loop_on(sys, "pitch_ref", "z", L["depth"].controller, "depth_ref")
    return sys


def _input_margins(design: Any, plant_sys: control.StateSpace, mode: str) -> tuple[float, float]:
    """Smallest disk margin alpha_max [-] and phase margin [deg] over the loops broken at the
    plant input (the other loops closed).  The disk margin, not the gain margin: the depth
    cascade's loop is conditionally stable (two integrators), so its classical gain margin
    is a gain *reduction*, and the smallest of such numbers says little."""
    L = design.loops
    loops = _SCREEN_LOOPS[mode]
    dm_min, pm_min = math.inf, math.inf
    for name in loops:
        sys = _close(plant_sys, design, tuple(n for n in loops if n != name))
        inp, meas = _LOOP_SIGNALS[name]
        if name == "pitch":
            # u = -C_p (theta + C_d z) with the references at zero: the loop is C_p (G_theta + C_d G_z)
            Lg = L["pitch"].controller * (siso(sys, inp, "theta") + L["depth"].controller * siso(sys, inp, "z"))
        else:
            Lg = L[name].controller * siso(sys, inp, meas)
        m = margins(Lg)
        dm_min = min(dm_min, m.disk_margin)
        pm_min = min(pm_min, m.phase_margin)
    return dm_min, pm_min


def screen(design_v: Vehicle, plant: Vehicle, sc: Scenario) -> dict[str, Any]:
    """The linear screen of one plant (module docstring): ``stable``, ``max_real`` [1/s],
    ``disk_margin`` [-], ``phase_margin_deg`` [deg]."""
    design = autopilots.pid_design(design_v, sc)
    if sc.mode == "cruise":
        tp = trim_cruise(plant, sc.initial_speed, depth=sc.initial_depth)
    else:
        tp = trim_glide(plant, -math.radians(sc.glide.path_angle_deg), m0=sc.glide.m0, depth=sc.initial_depth)
    # x, y (and in glide z: the sawtooth supervisor, not a loop, turns the dive) are pure
    # integrators no loop feeds back; kept, they would put eigenvalues at 0
    sys = linearize(tp, drop=("x", "y") if sc.mode == "cruise" else ("x", "y", "z"), actuators=True)
    cl = pid_closed_loop(design, sys, sc.mode)
    ev = np.linalg.eigvals(np.asarray(cl.A))
    stable = bool(np.max(ev.real) < 0.0)
    # an unstable closed loop has no margin (as the MPC's and loops.analyse_loop say): a
    # loop-at-a-time margin of it describes nothing that flies
    dm, pm = _input_margins(design, sys, sc.mode) if stable else (0.0, 0.0)
    return {"stable": stable, "max_real": float(np.max(ev.real)), "disk_margin": dm, "phase_margin_deg": pm}


KIND = ControllerKind(
    name="pid", summary="cascaded PID autopilots tuned from the linear models (PM, GM, damping, noise gain)",
    build=build, design_loops=design_loops, review=review, screen=screen, fixed_phase=fixed_phase,
    scheduled=lambda sc: False, color="tab:blue")
