"""Exact linearisation (issue 3): against finite differences, docs/model.md sec. 13, splits."""

from __future__ import annotations

import numpy as np
import pytest

from petrel_ctrl import linearization as lin
from petrel_ctrl import trim
from petrel_ctrl.errors import InputError
from petrel_ctrl.model import dynamics
from petrel_ctrl.signals import STATE_NAMES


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


# --- test_linearize_guards --------------------------------------------------------
# linearize's guards and names: a non-finite Jacobian is refused with the matrices named
# (the bundled vehicles' ranges cannot produce one, so the Jacobians are replaced here), and
# the discrete model's name carries its sample time in milliseconds.

@pytest.fixture(scope="module")
def cruise(r1):
    return trim.trim_cruise(r1, n=13.3)


@pytest.mark.parametrize("which", ["A", "B"])
def test_a_non_finite_jacobian_is_refused_by_name(monkeypatch, cruise, which):
    A, B, Cy, Dy = lin.jacobians(cruise)
    A, B = A.copy(), B.copy()
    (A if which == "A" else B)[0, 0] = np.inf
    monkeypatch.setattr(lin, "jacobians", lambda tp, actuators=False: (A, B, Cy, Dy))
    with pytest.raises(InputError, match=rf"non-finite entries in \['{which}'\].*actuators=False, dt=None"):
        lin.linearize(cruise)


@pytest.mark.parametrize("dt, tag", [(0.1, "_zoh100ms"), (1.0, "_zoh1000ms"), (2.0, "_zoh2000ms"), (0.001, "_zoh1ms")])
def test_the_discrete_model_is_named_by_its_sample_time(cruise, dt, tag):
    sysd = lin.linearize(cruise, dt=dt)
    assert sysd.name == "petrel_cruise" + tag and sysd.dt == dt
    assert lin.linearize(cruise, dt=dt, name="mine").name == "mine" + tag


# --- test_linearize_outputs -------------------------------------------------------
# The linear model's output rows, actuated model, sub-models, refusals and split,
# against central differences and their definitions.

@pytest.fixture(scope="module")
def points_linearize_outputs(r1):
    """A cruise, a glide, a rudder turn and a spiral of R1."""
    return {"cruise": trim.trim_cruise(r1, n=13.3), "glide": trim.equilibrium(r1, {"m0": 0.5, "lp": 0.05}),
            "turn": trim.equilibrium(r1, {"n": 13.3, "delta_v": 0.78}),
            "spiral": trim.trim_spiral(r1, m0=0.5, lp=0.01, gamma_r=0.35)}


def _fd(fun, x0, h=1e-6):
    return np.column_stack([(fun(x0 + h * e) - fun(x0 - h * e)) / (2 * h) for e in np.eye(len(x0))])


@pytest.mark.parametrize("name", ["cruise", "turn", "spiral"])
def test_output_rows_equal_central_differences(points_linearize_outputs, name):
    """C and D of the extra outputs (speed, alpha, beta, path angle, depth rate) and of the
    kept states, against central differences of the model's own outputs."""
    tp = points_linearize_outputs[name]
    sys = lin.linearize(tp, drop=())
    f = dynamics(tp.vehicle)

    def y(x, u):
        out = f(x, u)
        return np.r_[np.array(x), float(out[1]), float(out[2]), float(out[3]), float(out[4]),
                     float(np.array(out[0])[11, 0])]

    C_fd = _fd(lambda x: y(x, tp.u), tp.x)
    D_fd = _fd(lambda u: y(tp.x, u), tp.u)
    assert sys.output_labels == [*STATE_NAMES, *lin.EXTRA_OUTPUTS]
    np.testing.assert_allclose(sys.C, C_fd, rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(sys.D, D_fd, rtol=1e-6, atol=1e-8)


def test_actuated_model_equals_central_differences(points_linearize_outputs):
    from petrel_ctrl.model import dynamics_with_actuators

    tp = points_linearize_outputs["turn"]
    sys = lin.linearize(tp, drop=(), actuators=True)
    f = dynamics_with_actuators(tp.vehicle)
    x0 = np.r_[tp.x, tp.u]
    A_fd = _fd(lambda x: np.array(f(x, tp.u)[0]).ravel(), x0)
    B_fd = _fd(lambda u: np.array(f(x0, u)[0]).ravel(), tp.u)
    np.testing.assert_allclose(sys.A, A_fd, rtol=1e-6, atol=1e-7 * np.abs(A_fd).max())
    np.testing.assert_allclose(sys.B, B_fd, rtol=1e-6, atol=1e-7 * np.abs(B_fd).max())
    # the commands act only on the actuator states
    assert np.all(sys.B[:12] == 0.0) and np.all(np.diag(sys.B[12:]) > 0)


def test_a_sub_model_is_the_slice_of_the_full_one(points_linearize_outputs):
    tp = points_linearize_outputs["turn"]
    full = lin.linearize(tp, drop=("x", "y"))
    states, inputs, outputs = ("r", "u", "phi"), ("delta_v", "n"), ("beta", "phi", "depth_rate")
    sub = lin.linearize(tp, drop=("x", "y"), states=states, inputs=inputs, outputs=outputs, name="mine")
    assert sub.state_labels == ["u", "r", "phi"]  # in the model's order
    assert sub.input_labels == list(inputs) and sub.output_labels == list(outputs)
    fs, fi, fo = list(full.state_labels), list(full.input_labels), list(full.output_labels)
    ix = [fs.index(s) for s in sub.state_labels]
    iu = [fi.index(n) for n in inputs]
    io = [fo.index(n) for n in outputs]
    np.testing.assert_array_equal(sub.A, full.A[np.ix_(ix, ix)])
    np.testing.assert_array_equal(sub.B, full.B[np.ix_(ix, iu)])
    np.testing.assert_array_equal(sub.C, full.C[np.ix_(io, ix)])
    np.testing.assert_array_equal(sub.D, full.D[np.ix_(io, iu)])
    assert sub.name == "mine"
    assert lin.linearize(tp, dt=0.25, name="mine").name == "mine_zoh250ms"


@pytest.mark.parametrize("kwargs, match", [
    ({"states": ("u", "x")}, "not among the kept states"),
    ({"inputs": ("n", "thrust")}, "inputs: unknown"),
    ({"outputs": ("u", "heave")}, "neither a kept state"),
    ({"outputs": ("x",)}, "neither a kept state"),          # x is dropped by default
    ({"dt": 0.0}, r"dt = 0.0 s: expected a value in \[0.001, 100\] s"),
    ({"dt": 101.0}, "dt = 101.0 s"),
    ({"dt": True}, r"dt = True: expected a value in \[0.001, 100\] s"),
    ({"dt": "0.1"}, r"dt = '0.1': expected a value in \[0.001, 100\] s"),
    ({"dt": 10**400}, r"dt = .*: expected a value in \[0.001, 100\] s"),  # no OverflowError
])
def test_bad_selections_are_named(points_linearize_outputs, kwargs, match):
    with pytest.raises(ValueError, match=match):
        lin.linearize(points_linearize_outputs["cruise"], **kwargs)


def test_the_sample_time_range_is_inclusive(points_linearize_outputs):
    for dt in lin.DT_RANGE:
        assert lin.linearize(points_linearize_outputs["glide"], dt=dt).dt == dt


def test_dropping_a_state_that_feeds_back_is_refused_wherever_it_feeds(points_linearize_outputs):
    """z feeds nothing in this model: dropping it is allowed; each velocity state feeds the
    dynamics, whatever the sign of its entries."""
    tp = points_linearize_outputs["turn"]
    assert "z" not in lin.linearize(tp, drop=("x", "y", "z")).state_labels
    for n in ("u", "v", "w", "p", "q", "r", "phi", "theta"):
        with pytest.raises(ValueError, match=f"state '{n}' feeds back"):
            lin.linearize(tp, drop=(n,))


def test_split_coupling_and_shift_against_their_definitions(points_linearize_outputs):
    tp = points_linearize_outputs["turn"]
    s = lin.split(tp)
    full = lin.linearize(tp, drop=("x", "y", "psi", "z"))
    names, ins = list(full.state_labels), list(full.input_labels)
    lon = [names.index(n) for n in ("u", "w", "q", "theta")]
    lat = [names.index(n) for n in ("v", "p", "r", "phi")]
    ul = [ins.index(n) for n in lin.LONGITUDINAL_INPUTS]
    ua = [ins.index(n) for n in lin.LATERAL_INPUTS]
    A, B = np.asarray(full.A), np.asarray(full.B)
    blocks = {(i, j): np.hstack([A[np.ix_(i, j)], B[np.ix_(i, uj)]])
              for i in (tuple(lon), tuple(lat)) for j, uj in ((tuple(lon), ul), (tuple(lat), ua))}
    diag = sum(np.sum(blocks[(k, k)] ** 2) for k in (tuple(lon), tuple(lat)))
    off = np.sum(blocks[(tuple(lon), tuple(lat))] ** 2) + np.sum(blocks[(tuple(lat), tuple(lon))] ** 2)
    assert s.coupling == pytest.approx(np.sqrt(off / diag), rel=1e-12)
    ev = np.linalg.eigvals(A[np.ix_(lon + lat, lon + lat)])
    parts = np.r_[np.linalg.eigvals(A[np.ix_(lon, lon)]), np.linalg.eigvals(A[np.ix_(lat, lat)])]
    shift = max(np.min(np.abs(parts - lam)) / max(1.0, abs(lam)) for lam in ev)
    assert s.eigenvalue_shift == pytest.approx(shift, rel=1e-9)
    np.testing.assert_array_equal(s.longitudinal.B, B[np.ix_(lon, ul)])
    np.testing.assert_array_equal(s.lateral.A, A[np.ix_(lat, lat)])
    # with the heading kept the sub-models carry z and psi
    k = lin.split(tp, drop_heading=False)
    assert k.longitudinal.state_labels == list(lin.LONGITUDINAL_STATES)
    assert k.lateral.state_labels == list(lin.LATERAL_STATES)
