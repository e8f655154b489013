"""The campaign's linear screen (campaign.screen): the MPC's input margins against the loop
wired by hand, a plant it finds unstable, and the report's table of the screen's margins."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_campaign import small

from petrel_ctrl import autopilots
from petrel_ctrl import campaign as cp
from petrel_ctrl.campaign import screen
from petrel_ctrl.campaign.report import screen_margins
from petrel_ctrl.loops import mpc_controller, sampled_plant
from petrel_ctrl.trim import trim_cruise


# --- test_screen_margins ----------------------------------------------------------
# The MPC screen's input margins against the input sensitivity of the loop wired by hand.
#
# With the other loops closed, command j's broken loop l_j has 1 / (1 + l_j) = S_jj, the j-th
# diagonal entry of the input sensitivity (a disturbance added to the applied command -> the
# applied command), here of the perturbed plant's sampled linearisation (x_P+ = A_P x_P +
# B_P u, y = C_P x_P) closed by the MPC's LTI form with its Kalman estimator (x_K+ = A_K x_K +
# B_K y, u = C_K x_K + D_K y, references at zero).

def _wired_by_hand():
    """A sampled MPC case's screen and its loop wired by hand: the perturbed plant's
    sampled linearisation and the MPC's LTI form (module comment), and the closed loop's A."""
    c = small(1)
    case = next(x for x in cp.campaign_cases(c) if x.controller == "mpc")
    design_v, plant, sc = cp.case_setup(c, case)
    got = screen.screen_case(c, case)
    ap = autopilots.mpc_autopilot(design_v, sc)
    ((phase, mpc),) = ap.mpcs.items()
    K = mpc_controller(mpc, ap.noise_meas, phase)
    P = sampled_plant(trim_cruise(plant, sc.initial_speed, depth=sc.initial_depth), K.h, list(K.commands),
                      list(K.measured))
    ny = len(K.measured)
    A_P, B_P, C_P, D_P = (np.asarray(x) for x in (P.A, P.B, P.C, P.D))
    assert np.all(D_P == 0.0)  # no direct feedthrough from a command to a measurement
    A_K, B_K, C_K, D_K = (np.asarray(x) for x in (K.sys.A, K.sys.B[:, :ny], K.sys.C, K.sys.D[:, :ny]))
    A = np.block([[A_P + B_P @ D_K @ C_P, B_P @ C_K], [B_K @ C_P, A_K]])
    return got, K, (A_P, B_P, C_P), (A_K, B_K, C_K, D_K), A


def test_the_mpc_screen_closes_the_estimator_on_the_perturbed_plant():
    """screen.max_abs_z against the loop wired by hand, with the estimator in it."""
    got, _, _, _, A = _wired_by_hand()
    rho = float(np.max(np.abs(np.linalg.eigvals(A))))
    assert got["screen.max_abs_z"] == pytest.approx(rho, rel=1e-9)
    assert got["screen.stable"] is (rho < 1.0)
    # the estimator is in the loop: not the state-feedback number
    assert got["screen.max_abs_z"] != pytest.approx(got["screen.max_abs_z_state_feedback"], rel=1e-9)


def test_the_mpc_screen_margins_are_the_input_sensitivitys():
    got, K, (A_P, B_P, C_P), (A_K, B_K, C_K, D_K), A = _wired_by_hand()
    assert np.max(np.abs(np.linalg.eigvals(A))) < 1.0  # margins are only defined for a stable loop
    nu = B_P.shape[1]
    B_d, C_u = np.vstack([B_P, np.zeros((A_K.shape[0], nu))]), np.hstack([D_K @ C_P, C_K])

    def S_jj(w):
        zs = np.exp(1j * np.atleast_1d(w) * K.h)
        S = np.array([C_u @ np.linalg.solve(z * np.eye(A.shape[0]) - A, B_d) for z in zs]) + np.eye(nu)
        return np.diagonal(S, axis1=1, axis2=2)

    w = np.geomspace(1e-5, 0.999 * np.pi / K.h, 800)  # the screen's grid
    assert got["screen.disk_margin"] == pytest.approx(float(np.min(1 / np.abs(S_jj(w) - 0.5))), rel=1e-7)
    # phase margin: the crossing |l_j| = 1 of smallest |margin| on a dense grid
    wd = np.geomspace(1e-4, 0.999 * np.pi / K.h, 40_000)
    ll = 1 / S_jj(wd) - 1
    pms = [float(np.degrees(np.angle(ll[i, j]))) % 360 - 180
           for j in range(nu) for i in np.nonzero(np.diff(np.sign(np.log(np.abs(ll[:, j])))))[0]]
    assert pms and got["screen.phase_margin_deg"] == pytest.approx(min(pms, key=abs), abs=0.05)


# --- test_screen_unstable ---------------------------------------------------------
# The linear screen on a plant it finds unstable (z_w < 0: the centre of gravity above the
# centre of buoyancy): no margin for either controller, rather than a loop-at-a-time margin
# of a closed loop that does not fly.

TEXT = """
name = "inverted"
description = "a test campaign"
samples = 1
seed = 3
controllers = ["pid", "mpc"]
duration = 10.0
[[scenario]]
name = "cruise_depth_step"
[scenario.vary]
depth_step = [0.0, 10.0]
[plant.uncertain]
"mass.z_w" = { dist = "uniform_offset", lo = -0.30, hi = -0.28 }
"""


@pytest.mark.parametrize("controller", ["pid", "mpc"])
def test_an_unstable_closed_loop_has_no_margin(controller):
    c = cp.loads_campaign(TEXT, origin="inverted.toml")
    case = next(k for k in cp.campaign_cases(c) if k.controller == controller)
    got = screen.screen_case(c, case)
    assert got["screen.error"] == "" and got["screen.stable"] is False, got
    assert got["screen.disk_margin"] == 0.0 and got["screen.phase_margin_deg"] == 0.0
    assert all(math.isfinite(v) for v in got.values() if isinstance(v, float))


# --- test_campaign_margins_report -------------------------------------------------
# The campaign report's table of the screen's input margins, on synthetic runs whose
# answers are set by construction.

def _run(plant, dm, pm, met):
    return {"plant": plant, "controller": "pid", "screen.disk_margin": dm, "screen.phase_margin_deg": pm,
            "meets_spec": met}


def test_margins_by_plant_and_the_smallest_tenth():
    # plant a: disk margins 0.1 .. 2.0 (20 runs), phase margin 3 x; the two smallest fail
    a = [_run("a", 0.1 * (k + 1), 3.0 * (k + 1), k >= 2) for k in range(20)]
    # plant b: 10 runs all at 1.5 / 50 deg, all met; and one the screen could not judge
    b = [_run("b", 1.5, 50.0, True) for _ in range(10)] + [_run("b", None, None, False)]
    rows = {r["plant"]: r for r in screen_margins(a + b)}
    assert list(rows) == ["a", "b", "all"]
    ra = rows["a"]
    assert ra["runs"] == 20 and ra["without_margins"] == 0
    assert ra["disk_margin"]["min"] == pytest.approx(0.1)
    assert ra["disk_margin"]["median"] == pytest.approx(1.05)  # between the 10th and 11th
    # the 5th percentile of 0.1 .. 2.0 (linear interpolation): 0.1 + 0.05 * 19 * 0.1
    assert ra["disk_margin"]["p5"] == pytest.approx(0.195)
    assert ra["phase_margin_deg"]["min"] == pytest.approx(3.0) and ra["phase_margin_deg"]["median"] == pytest.approx(31.5)
    # the smallest tenth is the 2 runs that failed; all the rest met the spec
    assert ra["met_spec_lowest_tenth"] == 0.0 and ra["met_spec_rest"] == 1.0
    rb = rows["b"]
    assert rb["runs"] == 10 and rb["without_margins"] == 1
    assert rb["disk_margin"] == {"min": 1.5, "p5": 1.5, "median": 1.5}
    assert rb["met_spec_lowest_tenth"] == 1.0 and rb["met_spec_rest"] == 1.0
    al = rows["all"]
    assert al["runs"] == 30 and al["without_margins"] == 1
    # over all 30: the smallest tenth is 3 runs (0.1, 0.2, 0.3), one of which met the spec
    assert al["met_spec_lowest_tenth"] == pytest.approx(1 / 3)
    assert al["met_spec_rest"] == 1.0


def test_a_single_run_and_no_margins_at_all():
    one = screen_margins([_run("a", 0.4, 20.0, True)])
    assert one[0]["runs"] == 1 and one[0]["met_spec_lowest_tenth"] == 1.0 and one[0]["met_spec_rest"] is None
    none = screen_margins([_run("a", None, None, True), _run("a", float("nan"), 10.0, True)])
    assert none[0] == {"plant": "a", "runs": 0, "without_margins": 2}
    assert none[-1]["plant"] == "all" and none[-1]["runs"] == 0
