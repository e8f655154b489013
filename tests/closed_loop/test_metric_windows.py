"""Where the closed loop's metrics look: a heading step's end time, a glide that stays in
its band, the first 150 s of a glide left out of the steady window, and which scenario
table an error names. Synthetic histories whose answers are written out here."""

from __future__ import annotations

import math

import numpy as np
import pytest

from petrel_ctrl import closed_loop as cl
from petrel_ctrl.scenario import (
    ScenarioError,
    bundled_scenario_text,
    load_scenario,
    loads_scenario,
)
from petrel_ctrl.signals import STATE_INDEX


def test_a_heading_step_is_judged_up_to_t_end_only():
    """A 0 -> 20 deg step reached at once at t = 10 s and held to 60 s, then a 10 deg
    excursion (a later step's start): judged to t_end = 60 s it has settled in 0 s with no
    error; judged to the end it never settles."""
    t = np.arange(0.0, 100.0 + 0.05, 0.1)
    psi = np.where(t >= 10.0, 20.0, 0.0)
    psi[t > 60.0] = 30.0
    to_60 = cl.heading_step_metrics(t, psi, 10.0, 0.0, 20.0, 0.05, t_end=60.0)
    assert to_60["settling_time_s"] == 0.0 and to_60["steady_state_error"] == 0.0
    assert to_60["overshoot_pct"] == 0.0
    # the whole record ends on 30 deg: a 20 deg step (its end taken as given) that overshoots by half
    whole = cl.heading_step_metrics(t, psi, 10.0, 0.0, 20.0, 0.05)
    assert whole["overshoot_pct"] == pytest.approx(50.0)
    assert whole["steady_state_error"] == pytest.approx(10.0)


def _glide_result(sc, t, z, theta):
    n = len(t)
    x = np.zeros((n, 18))
    x[:, 0] = 1.0
    x[:, STATE_INDEX["theta"]] = theta
    x[:, STATE_INDEX["z"]] = z
    x[:, STATE_INDEX["psi"]] = math.radians(sc.glide.heading_deg)
    x[:, 12] = 0.5
    return cl.ClosedLoopResult(t=t, x=x, u=np.zeros((n, 6)), scenario=sc.name, controller="synthetic",
                               refs={"depth": np.full(n, np.nan),
                                     "heading": np.full(n, math.radians(sc.glide.heading_deg)),
                                     "speed": np.full(n, np.nan)},
                               metrics={}, events={})


def test_a_glide_inside_its_band_has_no_bottom_overshoot(r1):
    sc = load_scenario("glide_sawtooth")
    t = np.arange(0.0, 300.0 + sc.dt / 2, sc.dt)
    z = sc.glide.depth_bottom - 0.5 - 20.0 * np.abs(np.sin(t / 50.0))  # never below bottom - 0.5 m
    m = cl._metrics(r1, sc, _glide_result(sc, t, z, np.full(len(t), -0.5)))
    assert m["depth_overshoot_bottom_m"] == 0.0
    assert m["depth_rmse_m"] == 0.0  # never above the top either (top 10 m, z > 79 m)


def test_the_steady_glide_window_starts_after_150_s(r1):
    """With no switch, the steady window is t > 150 s: the path angle is 30 deg there
    except on (150, 151] s, where it is 20 deg (pitch -20 deg, no attack angle)."""
    sc = load_scenario("glide_sawtooth")
    h = sc.dt
    t = np.arange(0.0, 300.0 + h / 2, h)
    theta = np.full(len(t), -math.radians(30.0))
    theta[t <= 150.0] = -math.radians(40.0)           # outside the window: not counted
    odd = (t > 150.0) & (t <= 151.0)
    theta[odd] = -math.radians(20.0)
    m = cl._metrics(r1, sc, _glide_result(sc, t, np.full(len(t), 50.0), theta))
    n_steady = int(np.sum(t > 150.0))
    expected = math.sqrt(np.sum(odd) * 10.0**2 / n_steady)
    assert m["glide_angle_error_deg"] == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("table", ["current", "noise"])
def test_an_unknown_key_names_its_scenario_table(table):
    text = bundled_scenario_text("glide_sawtooth_current").replace(f"[{table}]", f"[{table}]\nbogus = 1\n", 1)
    with pytest.raises(ScenarioError, match=rf"x\.toml: \[{table}\] unknown key\(s\) \['bogus'\]"):
        loads_scenario(text, origin="x.toml")


# --- test_steady_state_window -----------------------------------------------------
# step_metrics' steady-state error is the mean |y - y1| over the last tenth of the time after
# the step, on a coarse grid where one sample more or less changes it.

def test_the_mean_error_over_the_last_tenth():
    t = np.arange(0.0, 101.0, 10.0)  # 0, 10, ..., 100 s; the last tenth after t = 0: t >= 90
    y = np.ones_like(t)
    y[8], y[9], y[10] = 5.0, 1.2, 1.0  # at 80, 90, 100 s
    m = cl.step_metrics(t, y, 0.0, 0.0, 1.0, 0.02)
    assert m["steady_state_error"] == pytest.approx(0.1)  # mean(0.2, 0.0): 80 s is outside
    # a later step: the window is a tenth of the time after it (t >= 96 with a step at 60 s)
    t2 = np.arange(0.0, 100.5, 1.0)
    y2 = np.where(t2 >= 96.0, 1.5, 1.0)
    assert cl.step_metrics(t2, y2, 60.0, 0.0, 1.0, 0.02)["steady_state_error"] == pytest.approx(0.5)


# --- test_step_window_start -------------------------------------------------------
# The step metrics' window starts at the step's own sample: a response still at y0 there
# and at y1 from the next sample on settles in one sample.

@pytest.mark.parametrize("dt", [0.1, 0.5])
def test_a_one_sample_delay_settles_in_one_sample(dt):
    t = np.arange(0.0, 50.0, dt)
    t_step = t[40]
    y = np.where(t > t_step, 3.0, 1.0)  # y0 = 1 at the step's sample, y1 = 3 after
    m = cl.step_metrics(t, y, t_step, 1.0, 3.0, 0.02)
    assert m["settling_time_s"] == pytest.approx(dt, abs=1e-12)
    assert m["rise_time_s"] == 0.0 and m["overshoot_pct"] == 0.0


def test_a_response_already_there_at_the_step_settles_at_once():
    t = np.arange(0.0, 50.0, 0.1)
    y = np.where(t >= t[40], 3.0, 1.0)
    assert cl.step_metrics(t, y, t[40], 1.0, 3.0, 0.02)["settling_time_s"] == 0.0
