"""Exact linearisation (issue 3): against finite differences, docs/model.md sec. 13, splits."""

from __future__ import annotations

import numpy as np
import pytest

from petrel_ctrl import linearization as lin
from petrel_ctrl import trim
from petrel_ctrl.model import dynamics


@pytest.fixture(scope="module")
def points(r1):
    return {
        "cruise": trim.trim_cruise(r1, n=13.3),
        "glide": trim.equilibrium(r1, {"m0": 0.5, "lp": 0.05}),
        "turn": trim.equilibrium(r1, {"n": 13.3, "delta_v": 0.78}),
        "spiral": trim.trim_spiral(r1, m0=0.5, lp=0.01, gamma_r=0.35),
    }


@pytest.mark.parametrize("name", ["cruise", "glide", "turn", "spiral"])
def test_A_B_equal_central_differences(points, name):
    tp = points[name]
    sys = lin.linearize(tp, drop=())
    f = dynamics(tp.vehicle)
    fx = lambda x, u: np.array(f(x, u)[0]).ravel()  # noqa: E731
    h = 1e-6
    A_fd = np.column_stack([(fx(tp.x + h * e, tp.u) - fx(tp.x - h * e, tp.u)) / (2 * h) for e in np.eye(12)])
    # At n = 0 the thrust n|n| has a kink in its second derivative, so a central difference
    # with step h is off by O(h) there; a 1e-10 step is exact to round-off (n|n| ~ 0).
    hu = np.where((np.arange(6) == 3) & (tp.u[3] == 0.0), 1e-10, h)
    B_fd = np.column_stack([(fx(tp.x, tp.u + hu[i] * e) - fx(tp.x, tp.u - hu[i] * e)) / (2 * hu[i])
                            for i, e in enumerate(np.eye(6))])
    for M, M_fd in ((sys.A, A_fd), (sys.B, B_fd)):
        err = np.abs(M - M_fd) / np.maximum(np.abs(M_fd), 1e-3 * np.abs(M_fd).max())
        assert err.max() < 1e-6


@pytest.mark.parametrize("name, key", [("cruise", "cruise_1955"), ("glide", "glide")])
def test_eigenvalues_match_model_md(points, reference, name, key):
    ref = reference("model_sec13.toml")[key]
    ev = np.linalg.eigvals(lin.linearize(points[name], drop=("x", "y", "z")).A)
    for re, im in ref:
        d = np.min(np.abs(ev - complex(re, im)))
        assert d < 6e-3, (re, im, np.sort_complex(ev))


def test_names_outputs_and_dropping(points):
    sys = lin.linearize(points["cruise"], drop=("x", "y", "psi", "z"))
    assert sys.state_labels == ["u", "v", "w", "p", "q", "r", "phi", "theta"]
    assert sys.input_labels == ["m0", "lp", "gamma_r", "n", "delta_h", "delta_v"]
    assert sys.output_labels[-5:] == list(lin.EXTRA_OUTPUTS)
    # the 'alpha' output row is the linearised atan2(w, u)
    u0 = points["cruise"].x[0]
    C = dict(zip(sys.output_labels, sys.C))
    assert C["alpha"][2] == pytest.approx(1 / u0, rel=1e-9)
    with pytest.raises(ValueError, match="feeds back"):
        lin.linearize(points["cruise"], drop=("psi",))  # psi feeds x, y when they are kept
    with pytest.raises(ValueError, match="unknown state"):
        lin.linearize(points["cruise"], drop=("q0",))


def test_discrete_model_is_the_zoh_of_the_continuous(points):
    from scipy.linalg import expm

    c = lin.linearize(points["glide"], drop=("x", "y"))
    d = lin.linearize(points["glide"], drop=("x", "y"), dt=0.5)
    np.testing.assert_allclose(d.A, expm(c.A * 0.5), rtol=1e-9, atol=1e-12)
    assert d.dt == 0.5 and d.state_labels == c.state_labels


def test_actuator_states(points):
    sys = lin.linearize(points["cruise"], drop=("x", "y", "z", "psi"), actuators=True)
    assert sys.nstates == 14 and sys.state_labels[-6:] == [f"{n}_actual" for n in
                                                             ("m0", "lp", "gamma_r", "n", "delta_h", "delta_v")]
    ev = np.linalg.eigvals(sys.A)
    for tau in points["cruise"].vehicle.actuators.tau:
        assert np.min(np.abs(ev + 1 / tau)) < 1e-9


def test_split_matches_the_full_model_where_uncoupled(points):
    glide = lin.split(points["glide"])
    assert glide.coupling == 0.0  # straight, symmetric glide: exactly decoupled
    full = np.linalg.eigvals(lin.linearize(points["glide"], drop=("x", "y", "z", "psi")).A)
    parts = np.r_[np.linalg.eigvals(glide.longitudinal.A), np.linalg.eigvals(glide.lateral.A)]
    np.testing.assert_allclose(np.sort_complex(full), np.sort_complex(parts), atol=1e-12)
    assert glide.longitudinal.state_labels == ["u", "w", "q", "theta"]
    assert glide.lateral.input_labels == ["gamma_r", "delta_v"]
    # the propeller torque rolls the cruising vehicle: weakly coupled, and a turn strongly
    cruise = lin.split(points["cruise"])
    turn = lin.split(points["turn"])
    assert 0 < cruise.coupling < 0.05 < turn.coupling
    assert turn.eigenvalue_shift > cruise.eigenvalue_shift
