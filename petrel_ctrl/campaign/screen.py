"""The linear robust screen: each sampled plant's linearisation closed by the nominal
controller, for every sample in a fraction of a nonlinear run's time.

* **PID**: the nominal design's continuous PIDs (the ``controller`` of each tuned loop)
  closed one loop at a time on the perturbed plant's linearisation at its own trim (cruise:
  the scenario's speed and depth; glide: the dive at the scenario's path angle and m0),
  actuators included: pitch inside depth, heading, speed (cruise); pitch and heading
  (glide).  Stable: every eigenvalue Re < 0 (x, y, and in glide z, dropped: no loop feeds
  them back).  The
  margins are loop-at-a-time at the plant input (each actuator's loop broken, the others
  closed): the smallest disk margin and phase margin over the loops, both 0 when the closed
  loop is unstable.  The sample-and-hold's half-sample delay is
  neglected (h / 2 = 0.05 s in cruise, 0.25 s in glide, against crossovers below 1 rad/s:
  a few degrees of phase).
* **MPC**: the nominal controller as it runs while no constraint binds, as one discrete LTI
  system (:func:`petrel_ctrl.loops.mpc_controller`: the Kalman disturbance estimator, the
  target calculation and the QP's unconstrained optimum, with the last input as a state)
  closed on the perturbed plant's sampled linearisation with the actuators
  (``screen.max_abs_z``); and, for comparison, its state-feedback part alone (the LQR on
  xi = [x; u_prev] of the nominal prediction model, which the QP returns while no constraint
  binds, its terminal cost being the Riccati solution) on the perturbed plant's prediction
  model (``screen.max_abs_z_state_feedback``: perfect state knowledge).  Judged in the
  z-plane: stable when every |z| < 1.  Its margins are loop-at-a-time at the plant input
  too (each command broken, the other loops and the estimator closed; the discrete loop
  judged up to the Nyquist frequency), the smallest over the phases; both 0 when a
  phase's closed loop is unstable.  The loop review (``petrel-ctrl loops``) adds the multi-loop
  and output margins.

What it cannot see: saturation, the constraints, the reference governor, mode switches,
large-signal nonlinearity; the campaign report compares its verdict with the nonlinear runs.
"""

from __future__ import annotations

import math
import time
from typing import Any

import control
import numpy as np
from threadpoolctl import threadpool_limits

from .. import autopilots
from ..analysis import margins, siso
from ..control.mpc import augmented_lqr
from ..control.tuning import close_loop_on
from ..linearization import linearize
from ..loops import design_loops
from ..loops.sensitivity import broken_loop, closed_loop, frequency_grid, phase_and_disk_margins
from ..trim import trim_cruise, trim_glide
from .cases import Case
from .runner import TIMING_PREFIX, case_setup, fly_case
from .spec import Campaign

__all__ = ["pid_closed_loop", "screen_case", "run_and_screen", "fly_and_screen", "SCREEN_PREFIX"]

SCREEN_PREFIX = "screen."


def pid_closed_loop(design: Any, plant_sys: control.StateSpace, mode: str) -> control.StateSpace:
    """The nominal PID design closed on a plant's linearisation (actuators included)."""
    return _close(plant_sys, design, ("pitch", "heading", "speed") if mode == "cruise" else
                  ("pitch dive", "heading dive"))


def _close(sys: control.StateSpace, design: Any, loops: tuple[str, ...]) -> control.StateSpace:
    """Close the named nominal loops on sys (cruise: 'pitch' closes the depth cascade too)."""
    L = design.loops
    spec = {"pitch": ("delta_h", "theta"), "heading": ("delta_v", "psi"), "speed": ("n", "u"),
            "pitch dive": ("lp", "theta"), "heading dive": ("gamma_r", "psi")}
    for name in loops:
        inp, meas = spec[name]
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
    loops = ("pitch", "heading", "speed") if mode == "cruise" else ("pitch dive", "heading dive")
    spec = {"pitch": ("delta_h", "theta"), "heading": ("delta_v", "psi"), "speed": ("n", "u"),
            "pitch dive": ("lp", "theta"), "heading dive": ("gamma_r", "psi")}
    dm_min, pm_min = math.inf, math.inf
    for name in loops:
        sys = _close(plant_sys, design, tuple(n for n in loops if n != name))
        inp, meas = spec[name]
        if name == "pitch":
            # u = -C_p (theta + C_d z) with the references at zero: the loop is C_p (G_theta + C_d G_z)
            Lg = L["pitch"].controller * (siso(sys, inp, "theta") + L["depth"].controller * siso(sys, inp, "z"))
        else:
            Lg = L[name].controller * siso(sys, inp, meas)
        m = margins(Lg)
        dm_min = min(dm_min, m.disk_margin)
        pm_min = min(pm_min, m.phase_margin)
    return dm_min, pm_min


def _pid_screen(design_v, plant, sc) -> dict[str, Any]:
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
    # an unstable closed loop has no margin (as the MPC's below and loops.analyse_loop say):
    # a loop-at-a-time margin of it describes nothing that flies
    dm, pm = _input_margins(design, sys, sc.mode) if stable else (0.0, 0.0)
    return {"stable": stable, "max_real": float(np.max(ev.real)), "disk_margin": dm, "phase_margin_deg": pm}


def _mpc_screen(design_v, plant, sc) -> dict[str, Any]:
    w = autopilots.mpc_weights(sc)
    nominal, perturbed = autopilots.mpc_models(design_v, sc), autopilots.mpc_models(plant, sc)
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
    # the controller as it runs: the nominal design's Kalman disturbance estimator, target
    # and unconstrained optimum (loops.mpc_controller) on the perturbed plant's full sampled
    # linearisation with the actuators (the prediction model is a reduced one)
    worst, dm_min, pm_min = 0.0, math.inf, math.inf
    for loop in design_loops(design_v, sc, "mpc", plant_vehicle=plant):
        A_cl = np.asarray(closed_loop(loop.plant, loop.controller).A)
        if not np.all(np.isfinite(A_cl)):
            raise ValueError(f"MPC screen: the {loop.phase} closed loop has non-finite entries")
        rho = float(np.max(np.abs(np.linalg.eigvals(A_cl))))
        worst = max(worst, rho)
        if rho >= 1.0:
            dm_min = pm_min = 0.0  # an unstable loop has no margin (as loops.analyse_loop says)
            continue
        w = frequency_grid(loop.controller.h)
        for command in loop.controller.commands:
            L = broken_loop(loop.plant, loop.controller, "input", command)
            # the crossings bracketed on the 800-point grid and refined by Brent's method on the
            # discrete loop (control.stability_margins' polynomial method loses the phase of
            # these 40-state loops); the same margins to 1e-12 as on 4000 points, 6x faster
            pm, dm = phase_and_disk_margins(L, w)
            dm_min, pm_min = min(dm_min, dm), min(pm_min, pm)
    return {"stable": worst < 1.0, "max_abs_z": worst, "max_abs_z_state_feedback": state_feedback,
            "disk_margin": dm_min, "phase_margin_deg": pm_min}


def screen_case(campaign: Campaign, case: Case) -> dict[str, Any]:
    """The screen of one case's plant and controller: ``screen.stable``, ``screen.max_real``
    [1/s] (PID) or ``screen.max_abs_z`` and ``screen.max_abs_z_state_feedback`` (MPC, with
    and without its estimator), and the smallest input margins screen.disk_margin [-] and
    ``screen.phase_margin_deg`` [deg]; or
    ``screen.error`` when the plant has no trim or linearisation there."""
    out: dict[str, Any] = {"case_id": case.case_id}
    try:
        design_v, plant, sc = case_setup(campaign, case)
        # one BLAS thread, as the run itself and Dask's workers: a threaded BLAS sums in
        # another order, and the serial executor's screen of a case differed from a
        # worker's in the last bits (an MPC state-feedback radius, 1e-15)
        with threadpool_limits(limits=1, user_api="blas"):
            r = _pid_screen(design_v, plant, sc) if case.controller == "pid" else _mpc_screen(design_v, plant, sc)
        out.update({SCREEN_PREFIX + k: v for k, v in r.items()})
        out[SCREEN_PREFIX + "error"] = ""
    except Exception as exc:  # noqa: BLE001  a plant the screen cannot judge is recorded, not fatal
        out.update({SCREEN_PREFIX + "stable": None, SCREEN_PREFIX + "error": f"{type(exc).__name__}: {exc}"[:300]})
    return out


def fly_and_screen(campaign: Campaign, case: Case) -> tuple[dict[str, Any], Any]:
    """The nonlinear run's record with the case's screen merged in, and the closed-loop
    result (None if the run failed)."""
    rec, res = fly_case(campaign, case)
    t0 = time.perf_counter()
    scr = screen_case(campaign, case)
    scr.pop("case_id")
    rec.update(scr)
    rec[TIMING_PREFIX + "screen_s"] = time.perf_counter() - t0
    return rec, res


def run_and_screen(campaign: Campaign, case: Case) -> dict[str, Any]:
    """A campaign task: :func:`fly_and_screen`'s record (the result stays on the worker)."""
    return fly_and_screen(campaign, case)[0]
