"""The PID tuner's explanation names the structure it chose (integral-only where the plant
has more phase than the margin needs, PI otherwise), on first-order lags whose answer is
written out here; and every scenario table's error names that table."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

from petrel_ctrl.control.tuning import LoopTarget, tune_pid
from petrel_ctrl.scenario import ScenarioError, bundled_scenario_text, loads_scenario


def test_integral_only_where_the_plant_has_phase_to_spare():
    """1/(s+1) at 0.5 rad/s: arg G = -26.6 deg, so PM 60 asks the controller for -93.4 deg,
    more lag than a PI gives; integral action alone (|C G| = 1: ki = 0.5 |1 + 0.5j| =
    0.559) leaves PM = 90 - 26.6 = 63.4 deg."""
    loop = tune_pid(control.tf([1], [1, 1]), LoopTarget(crossover=0.5, structure="PI", phase_margin_deg=60.0),
                    h=0.0, name="lag")
    assert loop.gains.kp == 0.0 and loop.gains.ki == pytest.approx(0.5 * abs(1 + 0.5j), rel=1e-12)
    assert loop.explanation.startswith("I (integral only")
    assert loop.margins.phase_margin == pytest.approx(90.0 - math.degrees(math.atan(0.5)), abs=0.05)


def test_a_pi_where_the_plant_needs_lag_less_than_90_deg():
    """1/(s+1)^3 at 0.3 rad/s: arg G = -50.1 deg, controller phase -69.9 deg: a PI with
    kp = cos(-69.9 deg) / |G| and ki = -kp wc tan(-69.9 deg)."""
    G = control.tf([1], [1, 3, 3, 1])
    loop = tune_pid(G, LoopTarget(crossover=0.3, structure="PI", phase_margin_deg=60.0), h=0.0, name="lag3")
    g = complex(1.0 / (1 + 0.3j) ** 3)
    phi = math.radians(-120.0) - np.angle(g)
    kp = math.cos(phi) / abs(g)
    assert loop.gains.kp == pytest.approx(kp, rel=1e-9) and loop.gains.ki == pytest.approx(-kp * 0.3 * math.tan(phi), rel=1e-9)
    assert loop.explanation.startswith("PI at crossover 0.3 rad/s")


@pytest.mark.parametrize("table", ["initial", "glide", "spec", "mpc", "current", "noise"])
def test_every_scenario_table_names_itself_in_an_error(table):
    text = bundled_scenario_text("glide_sawtooth_current")
    if f"[{table}]" not in text:
        text += f"\n[{table}]\n"
    text = text.replace(f"[{table}]", f"[{table}]\nbogus = 1\n", 1)
    with pytest.raises(ScenarioError, match=rf"x\.toml: \[{table}\] unknown key\(s\) \['bogus'\]"):
        loads_scenario(text, origin="x.toml")
