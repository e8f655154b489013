"""The cruise MPC beyond its comfortable case (issue 10): large depth steps at several
speeds, on the design model and on plants that are not the design model.

Before the reference governor (the depth target kept within ``[mpc] depth_leash`` of the
estimated depth) a 60 m step at 1.5 m/s pitched the vehicle past 85 deg at t = 28.8 s.
Every run here must complete with the pitch within the scenario's soft bound (20 deg, the
pitch bound every controller flies under) plus 0.5 deg,
every command inside Table 3 and its rate limit, nothing non-finite, every QP solved, and
the depth moving towards the target.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from petrel_ctrl import autopilots
from petrel_ctrl import closed_loop as cl
from petrel_ctrl import params
from petrel_ctrl.errors import SimulationError
from petrel_ctrl.scenario import load_scenario

PITCH_TOL_DEG = 0.5  # the soft bound's measured excess is <= 0.15 deg on these runs
T_STEP, DURATION = 20.0, 150.0

pytestmark = pytest.mark.slow


def _scenario(speed: float, step: float):
    z0 = 10.0 if step > 0 else 10.0 - step
    sc = load_scenario("cruise_depth_step")
    return dataclasses.replace(sc, initial_speed=speed, speed_ref=((0.0, speed),), initial_depth=z0,
                               depth_ref=((0.0, z0), (T_STEP, z0 + step)), duration=DURATION)


def _scaled(v: params.Vehicle, section: str, key: str, factor: float) -> params.Vehicle:
    part = getattr(v, section)
    return dataclasses.replace(v, **{section: dataclasses.replace(part, **{key: factor * getattr(part, key)})})


def _check_run(plant: params.Vehicle, design: params.Vehicle, speed: float, step: float) -> None:
    sc = _scenario(speed, step)
    a = autopilots.mpc_autopilot(design, sc)
    res = cl.run(plant, sc, a)
    assert np.all(np.isfinite(res.x)) and np.all(np.isfinite(res.u))
    pitch = np.degrees(np.max(np.abs(res["theta"])))
    assert pitch <= sc.pitch_bound_deg + PITCH_TOL_DEG, f"pitch {pitch:.2f} deg"
    lo, hi = np.array(plant.limits.lower), np.array(plant.limits.upper)
    assert np.all(res.u >= lo) and np.all(res.u <= hi)
    rate = np.array(plant.actuators.rate) * sc.dt
    assert np.all(np.abs(np.diff(res.u, axis=0)) <= rate * (1 + 1e-6) + 1e-9)
    assert res.metrics["max_limit_violation"] == 0.0
    assert res.events["not_solved"] == 0 and res.events["reference_governed"] > 0
    target = sc.depth_ref[-1][1]
    # at least 0.2 m/s towards the target after the step, or arrived
    assert abs(res["z"][-1] - target) < max(1.0, abs(step) - 0.2 * (DURATION - T_STEP))


@pytest.mark.parametrize("speed", [1.0, 1.5, 2.0])
@pytest.mark.parametrize("step", [60.0, 100.0, -60.0])
def test_large_depth_steps_on_the_design_model(r1, speed, step):
    _check_run(r1, r1, speed, step)


@pytest.mark.parametrize("plant_name", ["B", "Z_alpha -30 %", "z_w -30 %", "X0, M_alpha +30 %"])
@pytest.mark.parametrize("speed, step", [(1.5, 100.0), (2.0, 60.0)])
def test_large_depth_steps_on_plants_that_are_not_the_design_model(r1, reading_b, plant_name, speed, step):
    plants = {
        "B": reading_b,
        "Z_alpha -30 %": _scaled(r1, "viscous", "Z_alpha", 0.7),
        "z_w -30 %": _scaled(r1, "mass", "z_w", 0.7),
        "X0, M_alpha +30 %": _scaled(_scaled(r1, "viscous", "X0", 1.3), "viscous", "M_alpha", 1.3),
    }
    _check_run(plants[plant_name], r1, speed, step)


def test_without_the_governor_a_large_step_loses_the_vehicle(r1):
    """The ablation: the same 60 m step at 1.5 m/s with the leash at its largest, 100 m (a
    60 m step never meets it: no governor), pitches past the model's 85 deg domain (or far
    past the bound), so the governor is what holds it."""
    sc = _scenario(1.5, 60.0)
    sc = dataclasses.replace(sc, mpc=dataclasses.replace(sc.mpc, depth_leash=100.0))
    with pytest.raises(SimulationError, match=r"left its domain \(\|pitch\| = .* deg > 85 deg|non-finite"):
        cl.run(r1, sc, autopilots.mpc_autopilot(r1, sc))


def test_the_dive_climb_switch_keeps_the_rate_limits(r1):
    """Glide MPC: the last applied command carries into the new phase's QP, so the commands
    change by at most one rate-limited sample across each dive/climb switch."""
    sc = dataclasses.replace(load_scenario("glide_sawtooth"), duration=700.0)
    res = cl.run(r1, sc, autopilots.mpc_autopilot(r1, sc))
    assert res.events["switches"], "no switch in the run: the test would prove nothing"
    rate = np.array(r1.actuators.rate) * sc.dt
    assert np.all(np.abs(np.diff(res.u, axis=0)) <= rate * (1 + 1e-6) + 1e-9)



@pytest.mark.parametrize("case_id", ["0-00419-mpc", "0-00421-mpc", "0-00714-mpc"])
def test_a_turn_in_a_steep_dive_holds_the_soft_pitch_bound(case_id):
    """The bundled robust_cruise campaign's (at 900 samples) three cases furthest past the soft pitch bound
    before the heading governor (7.6, 5.4 and 5.3 deg: a 41-47 m depth step, then a 66-90
    deg heading step met in the 30 deg dive, on perturbed plants; flown now under the 20 deg
    bound every controller has, a 20 deg dive): with the default leash of
    5 deg the pitch stays within the bound plus 1 deg (the campaign report's tolerance) and
    the heading arrives; with the leash at 180 deg (the step asked at once) each goes more
    than 1 deg past again."""
    import math

    from petrel_ctrl import campaign as cp

    c = dataclasses.replace(cp.load_campaign("robust_cruise"), samples=900)  # as the curated results ran
    case = next(x for x in cp.campaign_cases(c) if x.case_id == case_id)
    design, plant, sc = cp.case_setup(c, case)
    sc = dataclasses.replace(sc, duration=150.0)
    assert sc.mpc.heading_leash_deg == 5.0
    res = cl.run(plant, sc, autopilots.mpc_autopilot(design, sc))
    assert np.all(np.isfinite(res.x)) and np.all(np.isfinite(res.u))
    assert res.metrics["max_limit_violation"] == 0.0 and res.events["not_solved"] == 0
    assert res.events["heading_governed"] > 0
    assert np.degrees(np.max(np.abs(res["theta"]))) <= sc.pitch_bound_deg + 1.0
    assert abs(res.metrics["heading_final_error_deg"]) < 1.0
    assert math.isfinite(res.metrics["heading_step"]["settling_time_s"])
    sc0 = dataclasses.replace(sc, mpc=dataclasses.replace(sc.mpc, heading_leash_deg=180.0))
    res0 = cl.run(plant, sc0, autopilots.mpc_autopilot(design, sc0))
    assert res0.events["heading_governed"] == 0
    assert np.degrees(np.max(np.abs(res0["theta"]))) > sc.pitch_bound_deg + 1.0
