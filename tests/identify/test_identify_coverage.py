"""identify's interval coverage (petrel_ctrl.identify.coverage): the Wilson interval against
its closed form, the summary's counting, and one real trial's normalised errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from petrel_ctrl.identify.coverage import Z95, coverage_summary, coverage_trial, wilson_interval


def test_wilson_interval_is_the_root_pair_of_its_defining_quadratic():
    # the Wilson interval is where (p - phat)^2 = z^2 p (1 - p) / n: the quadratic's roots
    for k, n in ((95, 100), (0, 10), (7, 9), (50, 50)):
        ph = k / n
        roots = np.sort(np.roots([1 + Z95**2 / n, -(2 * ph + Z95**2 / n), ph**2]).real)
        assert wilson_interval(k, n) == (pytest.approx(roots[0], abs=1e-12), pytest.approx(roots[1], abs=1e-12))
    assert wilson_interval(95, 100)[0] == pytest.approx(0.8882, abs=1e-4)  # a textbook value
    assert all(math.isnan(x) for x in wilson_interval(0, 0))


def test_summary_counts_the_intervals_holding_the_truth():
    z = [0.1, -1.9, 1.96, 2.5, -3.0, 0.0]
    trials = [{"seed": i, "converged": True, "chi2": 10.0, "dof": 10, "z": {"a": v}} for i, v in enumerate(z)]
    trials.append({"seed": 99, "converged": False, "chi2": 0.0, "dof": 10, "z": {"a": 0.0}})
    s = coverage_summary(trials)
    assert s["trials"] == 7 and s["converged"] == 6
    p = s["parameters"]["a"]
    assert p["covered"] == sum(abs(v) <= Z95 for v in z) == 3
    assert p["z_std"] == pytest.approx(float(np.std(z, ddof=1)))
    assert s["chi2_per_dof"] == 1.0


@pytest.mark.slow
def test_a_trial_recovers_a_known_coefficient_within_its_interval(r1):
    # the truth R1 with X0 10 % larger; a short noisy dive; the fit from R1 itself
    import dataclasses

    truth = dataclasses.replace(r1, viscous=dataclasses.replace(r1.viscous, X0=1.1 * r1.viscous.X0))
    t = np.arange(0.0, 60.5, 1.0)
    u = np.zeros((len(t), 6))
    u[:, 0], u[:, 1] = 0.5, 0.04
    tr = coverage_trial(truth, r1, ["viscous.X0"], {"viscous.X0": truth.viscous.X0}, t, u,
                        {"z": 0.05, "theta_deg": 0.2, "speed": 0.01}, seed=7)
    assert tr["converged"] and tr["dof"] > 0
    assert tr["z"]["viscous.X0"] == pytest.approx((tr["estimate"]["viscous.X0"] - truth.viscous.X0)
                                                  / tr["std_error"]["viscous.X0"])
    assert abs(tr["z"]["viscous.X0"]) < 4.0 and tr["std_error"]["viscous.X0"] > 0
