"""The MPC controller kind: the OSQP-backed model-predictive autopilot
(:mod:`petrel_ctrl.control.mpc`), as the workbench designs, flies, screens and reviews it.

* **loops**: one per prediction model (cruise, one per scheduled speed, or the glide's
  dive and climb), the controller as it runs while no constraint binds
  (:func:`petrel_ctrl.loops.mpc_controller`: the Kalman disturbance estimator, the target
  calculation and the QP's unconstrained optimum, with the last input as a state) on the
  sampled plant of its own measured outputs;
* **review**: the closed-loop checks of every phase and the model checks of
  :mod:`petrel_ctrl.kinds.mpc_checks`;
* **screen**: that LTI controller closed on the perturbed plant's sampled linearisation
  with the actuators (``max_abs_z``), and, for comparison, its state-feedback part alone
  (the LQR on xi = [x; u_prev] of the nominal prediction model, which the QP returns while
  no constraint binds, its terminal cost being the Riccati solution) on the perturbed
  plant's prediction model (``max_abs_z_state_feedback``: perfect state knowledge).  Judged
  in the z-plane: stable when every |z| < 1.  Its margins are loop-at-a-time at the plant
  input (each command broken, the other loops and the estimator closed; the discrete loop
  judged up to the Nyquist frequency), the smallest over the phases; both 0 when a phase's
  closed loop is unstable.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from typing import Any

import control
import numpy as np

from .. import autopilots
from ..control.mpc import LinearMPC, MPCAutopilot, MPCWeights, augmented_lqr
from ..errors import InputError
from ..loops.checks import Check, DesignLoop, Review, loop_checks, lti_screen, plant_trim
from ..loops.lti import ControllerLTI, mpc_controller, sampled_plant
from ..params import Vehicle
from ..request import DesignRequest
from ..scenario import Scenario
from ..signals import CONTROL_NAMES
from .base import ControllerKind
from .mpc_checks import model_checks

__all__ = ["KIND", "build", "design_loops", "review", "screen", "fixed_phase", "own_metrics"]


def build(vehicle: Vehicle, req: DesignRequest, *, gains: object = None, schedule: bool = False) -> MPCAutopilot:
    """The MPC autopilot for a scenario (:func:`petrel_ctrl.autopilots.mpc_autopilot`);
    ``schedule`` turns on the scenario's cruise speed scheduling.  The MPC is designed from
    the scenario and its weights: a gains file is refused."""
    if gains is not None:
        raise InputError("gains: a gains file holds PID gains; the MPC is designed from the scenario "
                         "(its [mpc] table and weights), so it takes none")
    if schedule:
        if req.mode != "cruise":
            raise InputError(f"schedule = True: {req.origin} is a {req.mode} design; the MPC schedules "
                             "its cruise models over speed only")
        req = dataclasses.replace(req, mpc=dataclasses.replace(req.mpc, schedule=True))
    return autopilots.mpc_autopilot(vehicle, req)


@functools.lru_cache(maxsize=16)
def _mpc_controllers(vehicle: Vehicle, req: DesignRequest) -> tuple[tuple[str, ControllerLTI], ...]:
    """(phase, controller) of the MPC designed on ``vehicle`` for ``req``; cached (the
    request is the key: the references, currents and seeds a campaign varies between cases
    are not in it): a robust screen closes the one nominal design on every sampled plant,
    and building the autopilot (its QP matrices) was two thirds of the MPC screen's time.
    The controllers are immutable, so sharing them is safe."""
    ap = autopilots.mpc_autopilot(vehicle, req)
    return tuple((ph, mpc_controller(mpc, ap.noise_meas, ph)) for ph, mpc in ap.mpcs.items())


def design_loops(vehicle: Vehicle, req: DesignRequest, plant_vehicle: Vehicle, *,
                 gains: object = None) -> list[DesignLoop]:
    """The design's loop per prediction model, closed on ``plant_vehicle`` (module docstring)."""
    if gains is not None:
        raise InputError("gains: a gains file holds PID gains; the MPC is designed from the request")
    out: list[DesignLoop] = []
    for ph, K in _mpc_controllers(vehicle, req):
        tp = plant_trim(plant_vehicle, K.trim, req.mode)
        out.append(DesignLoop(ph, sampled_plant(tp, K.h, CONTROL_NAMES, K.measured), K))
    return out


def review(vehicle: Vehicle, sc: Scenario, plant_vehicle: Vehicle | None = None, *,
           weights: MPCWeights | None = None, estimator_gain: np.ndarray | None = None,
           mpcs: dict[str, LinearMPC] | None = None) -> Review:
    """The MPC design review for a scenario: ``weights`` replace the mode's;
    ``plant_vehicle`` is the plant the loops are closed on (default the design model);
    ``estimator_gain`` and ``mpcs`` replace the design's (to review a variant)."""
    ap = autopilots.mpc_autopilot(vehicle, sc, weights)
    mpcs = ap.mpcs if mpcs is None else mpcs
    checks: list[Check] = []
    req = DesignRequest.of(sc)
    loops = {d.phase: d for d in design_loops(vehicle, req, vehicle if plant_vehicle is None else plant_vehicle)}
    for phase, m in mpcs.items():
        checks += model_checks(phase, m, ap.noise_meas, sc, mpcs, estimator_gain)
        try:
            K = mpc_controller(m, ap.noise_meas, phase, estimator_gain)
            lc, _ = loop_checks(phase, loops[phase].plant, K, sc, vehicle)
        except Exception as exc:  # noqa: BLE001
            lc = [Check("closed loop stable", phase, "fail", None, "", f"no LTI form: {type(exc).__name__}: {exc}")]
        checks += lc
    return Review(KIND.name, sc.mode, sc.name, tuple(checks))


def fixed_phase(vehicle: Vehicle, req: DesignRequest) -> tuple[MPCAutopilot, ControllerLTI]:
    """The autopilot held in its first model (cruise, or the glide's dive), and its LTI form.
    In glide the depth bounds are opened too (0-1000 m, their widest): a dive of the length a
    slow heading sinusoid needs would otherwise ride the soft bottom bound, a constraint and
    not the loop being measured.  A speed-scheduled MPC switches models: refused."""
    if req.mode == "glide":
        req = dataclasses.replace(req, mpc=dataclasses.replace(req.mpc, depth_min=0.0, depth_max=1000.0))
    ap = autopilots.mpc_autopilot(vehicle, req)
    if req.mode == "glide":
        ap.depth_band = (-math.inf, math.inf)
    phase = next(iter(ap.mpcs)) if req.mode == "cruise" else "dive"
    if ap.schedule:
        raise InputError("fixed_phase_autopilot: a speed-scheduled MPC switches models; give a scenario without "
                         "[mpc] schedule")
    return ap, mpc_controller(ap.mpcs[phase], ap.noise_meas, phase)


def screen(design_v: Vehicle, plant: Vehicle, req: DesignRequest, *, gains: object = None) -> dict[str, Any]:
    """The linear screen of one plant (module docstring): ``stable``, ``max_abs_z``,
    ``max_abs_z_state_feedback``, ``disk_margin`` [-], ``phase_margin_deg`` [deg]."""
    if gains is not None:
        raise InputError("gains: a gains file holds PID gains; the MPC is designed from the request")
    w = autopilots.mpc_weights(req)
    nominal, perturbed = autopilots.mpc_models(design_v, req), autopilots.mpc_models(plant, req)
    state_feedback = 0.0
    for phase, m in nominal.items():
        mp = perturbed[phase]
        if mp.states != m.states or mp.inputs != m.inputs:
            raise ValueError(f"MPC screen: the plant's model ({mp.states}) is not the design's ({m.states})")
        A, B, Q, R, _ = augmented_lqr(m, w)
        # symmetric to the last bit (python-control checks): C'QC + q I rounds unevenly
        K, _, _ = control.dlqr(A, B, 0.5 * (Q + Q.T), R)
        Ap, Bp, _, _, _ = augmented_lqr(mp, w)
        state_feedback = max(state_feedback, float(np.max(np.abs(np.linalg.eigvals(Ap - Bp @ K)))))
    # the controller as it runs on the perturbed plant's full sampled linearisation with the
    # actuators (the prediction model is a reduced one)
    scr = lti_screen(design_loops(design_v, req, plant))
    return {"stable": scr["stable"], "max_abs_z": scr["max_abs_z"], "max_abs_z_state_feedback": state_feedback,
            "disk_margin": scr["disk_margin"], "phase_margin_deg": scr["phase_margin_deg"]}


def own_metrics(sc: Scenario, result: Any) -> dict[str, float]:
    """``m.pitch_past_soft_bound_deg``: the run's largest |pitch| past the soft pitch bound
    [deg], 0 if it never went past."""
    pitch_max = float(np.degrees(np.max(np.abs(result["theta"]))))
    return {"m.pitch_past_soft_bound_deg": max(0.0, pitch_max - sc.pitch_bound_deg)}


KIND = ControllerKind(
    name="mpc", summary="OSQP model-predictive control with soft output bounds and an offset-free estimator",
    build=build, design_loops=design_loops, review=review, screen=screen, fixed_phase=fixed_phase,
    scheduled=lambda req: bool(req.mpc.schedule), metrics=frozenset({"m.pitch_past_soft_bound_deg"}),
    own_metrics=own_metrics,
    color="tab:orange", sim_cost_s=(0.0097, 0.0045))
