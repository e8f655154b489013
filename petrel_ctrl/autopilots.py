"""The autopilots of a design request: each controller built for a request's mode, trim,
sample time, noise and options (:class:`petrel_ctrl.request.DesignRequest`, made by a
scenario or a mission leg): the wiring between requests and the controllers of
:mod:`petrel_ctrl.control`, which know nothing of them.

The controller's design model is the ``vehicle`` given here; the plant it flies is
whatever :func:`petrel_ctrl.closed_loop.run` is given (the same set, or another: a
perturbed plant, the other reading).

Designs are cached per process (keyed by the design model and what the design depends
on: a campaign's worker flies many cases on one design), and the PID designs also on disk
(:mod:`petrel_ctrl.diskcache`: a glide design is seconds of margin checks, and every
``sim``, ``review``, ``mission`` and ``report`` would tune it again).  A cached
design is immutable; every call returns a new controller with fresh state, so a run never
depends on the runs before it.
"""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np
from threadpoolctl import threadpool_limits

from .control import autopilot, mpc
from .diskcache import persistent
from .errors import GainsError
from .params import Vehicle
from .request import DesignRequest
from .scenario import Noise, Scenario
from .trim import trim_cruise, trim_glide

__all__ = ["pid_autopilot", "mpc_autopilot", "mpc_models", "mpc_weights", "pid_design",
           "noise_vector", "GLIDE_WEIGHTS", "cruise_schedule", "SCHEDULE_SPEEDS"]

#: the scheduled cruise PID's design speeds [m/s] (its nodes; gains interpolated between)
SCHEDULE_SPEEDS = (0.8, 1.2, 1.6, 2.0)


def pid_autopilot(vehicle: Vehicle, req: DesignRequest | Scenario, gains: autopilot.AutopilotGains | None = None,
                  *, schedule: bool = False) -> autopilot.CruiseAutopilot | autopilot.GlideAutopilot:
    """The PID autopilot for a design request (or a scenario's): tuned now at its trim, or
    from given gains.

    ``schedule`` (cruise) gain-schedules over speeds 0.8-2.0 m/s on the measured speed.
    In cruise the depth loop's pitch-command limit is the request's pitch bound (the one
    every controller flies under); a gains file with another limit is refused.
    """
    req = DesignRequest.of(req)
    if gains is not None and gains.mode != req.mode:
        raise GainsError(f"gains are for mode {gains.mode!r}, {req.origin} is {req.mode!r}")
    if req.mode == "cruise":
        bound = req.pitch_bound_deg
        if gains is None:
            design = _cruise_design(vehicle, req.speed, req.dt)
            sched = cruise_schedule(vehicle, req.dt) if schedule else None
            g = design.autopilot_gains()
            g = dataclasses.replace(g, settings=dataclasses.replace(g.settings, theta_max_deg=bound))
            return autopilot.CruiseAutopilot(g, design.trim, sched)
        if gains.settings.theta_max_deg != bound:
            raise GainsError(f"the gains' settings.theta_max_deg = {gains.settings.theta_max_deg!r} deg, "
                             f"{req.origin} flies every controller under a pitch bound of {bound:g} deg "
                             "([limits] pitch_max_deg): make them the same")
        tp = trim_cruise(vehicle, float(gains.trims["cruise"]["speed"]))
        return autopilot.CruiseAutopilot(gains, tp)
    assert req.glide is not None
    g = req.glide
    if gains is None:
        design = _glide_design(vehicle, g.path_angle_deg, g.m0, req.dt)
        return autopilot.GlideAutopilot.from_design(design, g.depth_top, g.depth_bottom)
    dive = trim_glide(vehicle, **gains.trims["dive"])
    climb = trim_glide(vehicle, **gains.trims["climb"])
    return autopilot.GlideAutopilot(gains, dive, climb, g.depth_top, g.depth_bottom)


def pid_design(vehicle: Vehicle, req: DesignRequest | Scenario) -> autopilot.CruiseDesign | autopilot.GlideDesign:
    """The PID design :func:`pid_autopilot` tunes for a design request (or a scenario's);
    cached."""
    req = DesignRequest.of(req)
    if req.mode == "cruise":
        return _cruise_design(vehicle, req.speed, req.dt)
    assert req.glide is not None
    return _glide_design(vehicle, req.glide.path_angle_deg, req.glide.m0, req.dt)


@functools.lru_cache(maxsize=16)
@persistent
def _cruise_design(vehicle: Vehicle, speed: float, dt: float) -> autopilot.CruiseDesign:
    return autopilot.design_cruise(vehicle, speed, dt)


@functools.lru_cache(maxsize=16)
@persistent
def cruise_schedule(vehicle: Vehicle, dt: float) -> autopilot.GainSchedule:
    """The scheduled cruise PID's gain schedule: the nominal cruise design at each of
    :data:`SCHEDULE_SPEEDS` [m/s], sample time ``dt`` [s]."""
    return autopilot.schedule_cruise(vehicle, np.array(SCHEDULE_SPEEDS), dt)


@functools.lru_cache(maxsize=16)
@persistent
def _glide_design(vehicle: Vehicle, path_angle_deg: float, m0: float, dt: float) -> autopilot.GlideDesign:
    return autopilot.design_glide(vehicle, path_angle_deg, m0, dt)


@functools.lru_cache(maxsize=32)
def _mpc_model(vehicle: Vehicle, mode: str, trim_spec: tuple[float, float, float], dt: float,
               bounds: tuple[tuple[str, tuple[float, float]], ...]) -> mpc.MPCModel:
    """The prediction model at a trim (cruise: speed, depth; glide: path angle, m0, depth)."""
    if mode == "cruise":
        speed, depth, _ = trim_spec
        tp = trim_cruise(vehicle, speed, depth=depth)
        return mpc.mpc_model(tp, dt, ("delta_h", "delta_v", "n"), ("z", "psi", "u"), dict(bounds))
    path_angle, m0, depth = trim_spec
    tp = trim_glide(vehicle, path_angle, m0=m0, depth=depth)
    return mpc.mpc_model(tp, dt, ("lp", "gamma_r", "m0"), ("path_angle", "psi", "m0_actual"), dict(bounds))


def noise_vector(noise: Noise, m: mpc.MPCModel) -> np.ndarray:
    """One-sigma noise of each of a prediction model's measured outputs [SI, rad] (the
    actuators' encoders: 1e-4 of the unit, for the filter)."""
    sig = noise.sigmas()
    return np.array([sig.get(n, 1e-4) for n in m.measured])


def mpc_autopilot(vehicle: Vehicle, req: DesignRequest | Scenario,
                  weights: mpc.MPCWeights | None = None) -> mpc.MPCAutopilot:
    """The MPC autopilot for a design request (or a scenario's), built at its trim(s), with
    its ``[mpc]`` options (output bounds, hard bounds, cruise speed scheduling, depth leash).

    Built with one BLAS thread: its dense algebra is small (Riccati equations of ~50
    states), and with the two cores loaded by other work a multithreaded BLAS made the
    build 25 % slower (0.17 against 0.13 s at horizon 40, analyses/bench_mpc.py).
    """
    req = DesignRequest.of(req)
    with threadpool_limits(limits=1, user_api="blas"):
        return _mpc_autopilot(vehicle, req, weights)


#: the glide MPC's weights (the cruise MPC's are MPCWeights' defaults).  The buoyancy pump's
#: move weight is 1e3 (it was 10): at 10 the sensor noise alone moved the pump 1.96x its
#: rate limit per sample (RMS, the review's fail); at 1e3 0.2x (pass; 100 gave 0.37).
#: Measured on glide_sawtooth_current and on glide_sawtooth with seed 7 (neither the review's
#: case), designed on R1 and flown on R1 and reading B for 1500 s: depth RMSE 0.43-0.52 m
#: against 0.46-0.52, glide-angle error the same (0.18-0.21 deg), pump travel 3.3 kg against
#: 6.2-6.4 and buoyancy energy 2.1 kJ against 2.9
GLIDE_WEIGHTS = mpc.MPCWeights(horizon=40, q_y=(400.0, 100.0, 10.0), r_du=(1e3, 30.0, 1e3), r_u=(10.0, 1.0, 0.1))


def mpc_weights(req: DesignRequest | Scenario, weights: mpc.MPCWeights | None = None) -> mpc.MPCWeights:
    """The MPC weights a request's mode uses (``weights`` if given)."""
    req = DesignRequest.of(req)
    return weights or (mpc.MPCWeights() if req.mode == "cruise" else GLIDE_WEIGHTS)


def _model_specs(req: DesignRequest) -> dict[str, tuple]:
    """The arguments of each phase's prediction model after the vehicle (mode, trim spec,
    sample time, output bounds): all a model, and its QP, depend on in a request."""
    d2r = math.radians
    o = req.mpc
    pitch = d2r(req.pitch_bound_deg)
    bounds = (("theta", (-pitch, pitch)), ("z", (o.depth_min, o.depth_max)))
    if req.mode == "cruise":
        speeds = o.schedule_speeds if o.schedule else (req.speed,)
        return {f"cruise@{v:g}" if o.schedule else "cruise": ("cruise", (v, req.depth, 0.0), req.dt, bounds)
                for v in speeds}
    g = req.glide
    assert g is not None
    return {ph: ("glide", (sign * d2r(g.path_angle_deg), g.m0, req.depth), req.dt, bounds)
            for ph, sign in (("dive", -1.0), ("climb", 1.0))}


def mpc_models(vehicle: Vehicle, req: DesignRequest | Scenario) -> dict[str, mpc.MPCModel]:
    """The MPC's prediction models for a design request (or a scenario's), by phase ('cruise', 'cruise@<speed>' when
    scheduled; 'dive' and 'climb' in glide), with its ``[mpc]`` output bounds."""
    req = DesignRequest.of(req)
    return {ph: _mpc_model(vehicle, *spec) for ph, spec in _model_specs(req).items()}


# Built once per model, weights and bound option, and handed out as fresh() copies (a new
# solver on the same matrices): a campaign worker flies thousands of runs on one design, each
# case its own scenario (steps, current, seed), and building the QP's matrices and
# unconstrained maps was ~50 ms of each 1.4 s MPC run.
@functools.lru_cache(maxsize=32)
def _linear_mpc(vehicle: Vehicle, spec: tuple, w: mpc.MPCWeights, hard_bounds: bool,
                backend: str = "osqp") -> mpc.LinearMPC:
    """A phase's QP with its mode's solver settings and slack unit (``spec``: see
    _model_specs) and its constrained steps' solver (``[mpc] qp_backend``)."""
    m = _mpc_model(vehicle, *spec)
    if spec[0] == "cruise":
        return mpc.LinearMPC(m, w, hard_bounds=hard_bounds, backend=backend)
    return mpc.LinearMPC(m, w, dict(mpc.OSQP_SETTINGS_GLIDE), hard_bounds=hard_bounds,
                         slack_unit=mpc.SLACK_UNIT_GLIDE, backend=backend)


def _hashable(x: object) -> bool:
    try:
        hash(x)
    except TypeError:
        return False
    return True


def _mpc_autopilot(vehicle: Vehicle, req: DesignRequest, weights: mpc.MPCWeights | None) -> mpc.MPCAutopilot:
    o = req.mpc
    w = mpc_weights(req, weights)
    # weights given as lists are not hashable: their QPs are built for this autopilot alone
    build = (lambda *a: _linear_mpc(*a).fresh()) if _hashable(w) else _linear_mpc.__wrapped__
    mpcs = {ph: build(vehicle, spec, w, o.hard_bounds, o.qp_backend) for ph, spec in _model_specs(req).items()}
    if req.mode == "cruise":
        first = next(iter(mpcs.values())).model
        schedule = tuple(zip(o.schedule_speeds, mpcs)) if o.schedule else ()
        return mpc.MPCAutopilot(mpcs, noise_vector(req.noise, first), "cruise", schedule=schedule,
                                phase=next(iter(mpcs)), depth_leash=o.depth_leash,
                                heading_leash=math.radians(o.heading_leash_deg),
                                heading_leash_level=None if o.heading_leash_level_deg is None else
                                math.radians(o.heading_leash_level_deg))
    g = req.glide
    assert g is not None
    nm = noise_vector(req.noise, mpcs["dive"].model)
    return mpc.MPCAutopilot(mpcs, nm, "glide", (g.depth_top, g.depth_bottom))
