"""The one validation vocabulary (``petrel_ctrl.validate``) and the defects it closed: each a
user's mistake that escaped as a raw Python or NumPy error, or was accepted and failed
later, now an error naming the value."""

from __future__ import annotations

import math
from importlib import resources

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from petrel_ctrl.campaign.spec import EXAMPLE_KEYS, bundled_campaign_text, loads_campaign, parameter_value
from petrel_ctrl.control.mpc import MPCWeights
from petrel_ctrl.errors import CampaignError, InputError, ScenarioError
from petrel_ctrl.identify.observations import ObservationError, loads_observations
from petrel_ctrl.loops import measure_response
from petrel_ctrl.mission import loads_mission
from petrel_ctrl.mission.spec import bundled_mission_text
from petrel_ctrl.scenario import BUNDLED_SCENARIOS, bundled_scenario_text
from petrel_ctrl.trim import trim_cruise
from petrel_ctrl.validate import finite_real, frequencies, integer_in, positive, real_array

HUGE = 10**400  # an integer no float holds


def load_text(name: str) -> str:
    """A bundled observations file's text."""
    return resources.files("petrel_ctrl").joinpath("data", "observations", f"{name}.toml").read_text("utf-8")


# --- the vocabulary -------------------------------------------------------------------------


@pytest.mark.parametrize("v", [True, False, np.bool_(True), "1.5", 1 + 2j, None, [1.0], math.nan, math.inf, HUGE])
def test_finite_real_refuses_what_is_not_a_finite_real(v):
    with pytest.raises(InputError, match=r"^x = .*: expected a finite number$"):
        finite_real("x", v)


@given(st.floats(allow_nan=False, allow_infinity=False) | st.integers(-10**300, 10**300))
def test_finite_real_is_float_of_any_finite_real(v):
    assert finite_real("x", v) == float(v)


def test_finite_real_interval_ends_and_numpy_scalars():
    assert finite_real("x", np.float32(0.5), lo=0, hi=1) == 0.5
    assert finite_real("x", np.int64(3), lo=3) == 3.0
    with pytest.raises(InputError, match=r"^x = 0: expected a value > 0$"):
        positive("x", 0)
    with pytest.raises(InputError, match=r"^x = 1.5 m: expected a value in \[0, 1\) m$"):
        finite_real("x", 1.5, lo=0, hi=1, hi_open=True, unit="m")


@pytest.mark.parametrize("v", [40.0, True, np.bool_(False), "40", 1, 401, HUGE, None])
def test_integer_in_refuses_floats_bools_and_the_out_of_range(v):
    with pytest.raises(InputError, match=r"^n = .*: expected an integer in \[2, 400\]$"):
        integer_in("n", v, 2, 400)


def test_integer_in_takes_numpy_integers():
    assert integer_in("n", np.int32(7), 2, 400) == 7 and type(integer_in("n", np.int64(7), 2, 400)) is int


@pytest.mark.parametrize("v", [["0.1"], [True], [0.1, True], [[1.0, 2.0], [3.0]], [], [0.0], [-1.0],
                               [1.0, math.nan], [1.0, HUGE], "fast", [1j]])
def test_frequencies_refuse_what_is_not_a_positive_frequency(v):
    with pytest.raises(InputError, match=r"^omega = .*: expected a 1-D array of values > 0 rad/s"):
        frequencies("omega", v)


def test_real_array_shapes():
    assert frequencies("omega", 0.5).tolist() == [0.5]
    assert frequencies("omega", np.array([1, 2])).dtype == float
    assert real_array("m", [[1, 2], [3, 4]], ndim=2).shape == (2, 2)
    with pytest.raises(InputError, match="element 1 is not"):
        real_array("a", [1.0, -1.0], lo=0.0)


def test_a_huge_value_is_shortened_in_the_message():
    with pytest.raises(InputError) as e:
        finite_real("x", HUGE)
    assert len(str(e.value)) < 120 and "401 characters" in str(e.value)


# --- the defects, each where a user meets it -------------------------------------------------


def test_a_400_digit_waypoint_is_a_mission_error():
    text = bundled_mission_text("glide_then_sprint")
    loads_mission(text)  # the bundled file itself loads
    bad = text.replace("[[leg]]", "[[leg]]\nwaypoint = [1" + "0" * 400 + ", 0.0]", 1)
    with pytest.raises(ScenarioError, match=r"waypoint\[north\] = 1000.*\(401 characters\): expected a value in "
                                            r"\[-1e\+06, 1e\+06\] m"):
        loads_mission(bad)


def test_a_400_digit_observation_is_an_observation_error():
    text = load_text("paper")
    loads_observations(text)  # the bundled file itself loads
    for old, new in (("speed = [1.92, 0.096]", "speed = [1" + "0" * 400 + ", 0.096]"),
                     ("controls = { n = 13.3 }", "controls = { n = 1" + "0" * 400 + " }")):
        assert old in text
        with pytest.raises(ObservationError, match=r" = 1000.*\(401 characters\): expected a finite number"):
            loads_observations(text.replace(old, new, 1))


def test_measure_response_reads_no_strings_or_flags_as_numbers(r1):
    tp = trim_cruise(r1, 1.5)
    with pytest.raises(InputError, match=r"^omega = \['0.1'\]: expected a 1-D array of values > 0 rad/s"):
        measure_response(tp, "delta_h", ["theta"], ["0.1"], [0.01], h=0.1)
    with pytest.raises(InputError, match=r"^amplitudes = \[True\]: expected a 1-D array of values > 0"):
        measure_response(tp, "delta_h", ["theta"], [0.1], [True], h=0.1)
    with pytest.raises(InputError, match=r"^periods = 3.0: expected an integer in \[2, 10000\]"):
        measure_response(tp, "delta_h", ["theta"], [0.1], [0.01], h=0.1, periods=3.0)
    with pytest.raises(InputError, match=r"^h = True: expected a value > 0 s"):
        measure_response(tp, "delta_h", ["theta"], [0.1], [0.01], h=True)


@pytest.mark.parametrize("kw, msg", [
    ({"horizon": 40.0}, r"MPCWeights.horizon = 40.0: expected an integer in \[2, 400\] steps"),
    ({"horizon": True}, r"MPCWeights.horizon = True: expected an integer in \[2, 400\] steps"),
    ({"rho_slack": -1.0}, r"MPCWeights.rho_slack = -1.0: expected a value > 0"),
    ({"rho_slack": 0.0}, r"MPCWeights.rho_slack = 0.0: expected a value > 0"),
    ({"q_reg": math.nan}, r"MPCWeights.q_reg = nan: expected a value >= 0"),
    ({"q_reg": -1e-3}, r"MPCWeights.q_reg = -0.001: expected a value >= 0"),
    ({"q_y": (1.0, "2", 3.0)}, r"MPCWeights.q_y = \(1.0, '2', 3.0\): expected a 1-D array of values >= 0"),
    ({"r_u": (1.0, -1.0, 1.0)}, r"MPCWeights.r_u = .*: expected a 1-D array of values >= 0"),
])
def test_mpc_weights_refuse_what_would_build_a_wrong_qp(kw, msg):
    with pytest.raises(InputError, match="^" + msg):
        MPCWeights(**kw)


def test_mpc_weights_defaults_and_numpy_integers_are_accepted():
    assert MPCWeights().horizon == 40
    assert MPCWeights(horizon=np.int64(20)).horizon == 20


def test_an_unknown_bundled_scenario_is_named():
    assert bundled_scenario_text(BUNDLED_SCENARIOS[0]).strip()
    with pytest.raises(ScenarioError, match=r"scenario 'nope': not a bundled scenario; expected one of \["):
        bundled_scenario_text("nope")


def test_the_campaigns_example_keys_are_keys_it_accepts(r1):
    for key in EXAMPLE_KEYS:
        assert math.isfinite(parameter_value(r1, key))
    with pytest.raises(CampaignError) as e:
        parameter_value(r1, "geometry.nope")
    assert all(repr(k) in str(e.value) for k in EXAMPLE_KEYS)
    # and a campaign that samples each of them loads
    text = bundled_campaign_text("robust_cruise")
    extra = "".join(f'"{k}" = {{dist = "uniform_factor", lo = 0.9, hi = 1.1}}\n' for k in EXAMPLE_KEYS
                    if f'"{k}"' not in text)
    loads_campaign(text.replace("[plant.uncertain]\n", "[plant.uncertain]\n" + extra))


# --- the MPC's solver settings ----------------------------------------------------------------


def test_osqp_settings_refuse_unknown_keys_and_bad_values():
    from petrel_ctrl.control.mpc import OSQP_SETTINGS, OSQPSettings
    with pytest.raises(InputError, match=r"^MPC solver settings: unknown key\(s\) \['max_itre'\]; expected among "):
        OSQPSettings.of({"max_itre": 5})
    for kw, msg in (({"eps_abs": -1.0}, r"OSQPSettings.eps_abs = -1.0: expected a value > 0"),
                    ({"max_iter": 10.0}, r"OSQPSettings.max_iter = 10.0: expected an integer in \[1, "),
                    ({"polishing": "yes"}, r"OSQPSettings.polishing = 'yes': expected True or False"),
                    ({"alpha": 2.0}, r"OSQPSettings.alpha = 2.0: expected a value in \(0, 2\)")):
        with pytest.raises(InputError, match="^" + msg):
            OSQPSettings(**kw)
    # a mapping OSQP reads as keywords; options left at None are OSQP's own defaults, not passed
    assert dict(OSQP_SETTINGS, max_iter=2)["max_iter"] == 2 and "rho" not in dict(OSQP_SETTINGS)
    assert OSQPSettings.of({"rho": 0.2})["rho"] == 0.2


def test_a_qp_takes_its_settings_as_a_mapping_and_refuses_a_misspelt_one(r1):
    from petrel_ctrl import autopilots
    from petrel_ctrl.control import mpc
    from petrel_ctrl.scenario import load_scenario
    m = autopilots.mpc_models(r1, load_scenario("cruise_depth_step"))["cruise"]
    q = mpc.LinearMPC(m, mpc.MPCWeights(horizon=5), {"eps_abs": 1e-5, "eps_rel": 1e-5})
    assert isinstance(q.settings, mpc.OSQPSettings) and q.settings.eps_abs == 1e-5
    with pytest.raises(InputError, match=r"unknown key\(s\) \['epsabs'\]"):
        mpc.LinearMPC(m, mpc.MPCWeights(horizon=5), {"epsabs": 1e-5})


@pytest.mark.parametrize("bad", ["../outside", "a/b", "a\\b", ".hidden", "", "a\x00b", "x" * 101, "a..b", 3, None])
def test_a_name_that_would_leave_its_results_folder_is_refused(bad):
    from petrel_ctrl.validate import folder_name

    with pytest.raises(InputError, match=r"^name = .*: expected letters, digits and _ \. \+ -"):
        folder_name("name", bad)


@pytest.mark.parametrize("good", ["robust_cruise", "cruise_depth_step", "a", "run-2.1+b", "x" * 100])
def test_a_folder_name_passes(good):
    from petrel_ctrl.validate import folder_name

    assert folder_name("name", good) == good


def test_scenario_mission_and_campaign_files_refuse_a_name_outside_their_folder():
    from petrel_ctrl import campaign, mission, scenario
    from petrel_ctrl.mission import MissionError

    for load, text, err in ((scenario.loads_scenario, scenario.bundled_scenario_text("cruise_depth_step"), ScenarioError),
                            (mission.loads_mission, mission.bundled_mission_text("glide_then_sprint"), MissionError),
                            (campaign.loads_campaign, campaign.bundled_campaign_text("robust_cruise"), CampaignError)):
        first = next(line for line in text.splitlines() if line.startswith("name = "))
        bad = text.replace(first, 'name = "../outside"', 1)
        with pytest.raises(err, match=r"name = '\.\./outside': expected letters"):
            load(bad)
