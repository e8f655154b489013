"""The linear model's output rows, actuated model, sub-models, refusals and split,
against central differences and their definitions."""

from __future__ import annotations

import numpy as np
import pytest

from petrel_ctrl import linearization as lin
from petrel_ctrl import trim
from petrel_ctrl.model import dynamics
from petrel_ctrl.signals import STATE_NAMES


@pytest.fixture(scope="module")
def points(r1):
    """A cruise, a glide, a rudder turn and a spiral of R1."""
    return {"cruise": trim.trim_cruise(r1, n=13.3), "glide": trim.equilibrium(r1, {"m0": 0.5, "lp": 0.05}),
            "turn": trim.equilibrium(r1, {"n": 13.3, "delta_v": 0.78}),
            "spiral": trim.trim_spiral(r1, m0=0.5, lp=0.01, gamma_r=0.35)}


def _fd(fun, x0, h=1e-6):
    return np.column_stack([(fun(x0 + h * e) - fun(x0 - h * e)) / (2 * h) for e in np.eye(len(x0))])


@pytest.mark.parametrize("name", ["cruise", "turn", "spiral"])
def test_output_rows_equal_central_differences(points, name):
    """C and D of the extra outputs (speed, alpha, beta, path angle, depth rate) and of the
    kept states, against central differences of the model's own outputs."""
    tp = points[name]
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


def test_actuated_model_equals_central_differences(points):
    from petrel_ctrl.model import dynamics_with_actuators

    tp = points["turn"]
    sys = lin.linearize(tp, drop=(), actuators=True)
    f = dynamics_with_actuators(tp.vehicle)
    x0 = np.r_[tp.x, tp.u]
    A_fd = _fd(lambda x: np.array(f(x, tp.u)[0]).ravel(), x0)
    B_fd = _fd(lambda u: np.array(f(x0, u)[0]).ravel(), tp.u)
    np.testing.assert_allclose(sys.A, A_fd, rtol=1e-6, atol=1e-7 * np.abs(A_fd).max())
    np.testing.assert_allclose(sys.B, B_fd, rtol=1e-6, atol=1e-7 * np.abs(B_fd).max())
    # the commands act only on the actuator states
    assert np.all(sys.B[:12] == 0.0) and np.all(np.diag(sys.B[12:]) > 0)


def test_a_sub_model_is_the_slice_of_the_full_one(points):
    tp = points["turn"]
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
def test_bad_selections_are_named(points, kwargs, match):
    with pytest.raises(ValueError, match=match):
        lin.linearize(points["cruise"], **kwargs)


def test_the_sample_time_range_is_inclusive(points):
    for dt in lin.DT_RANGE:
        assert lin.linearize(points["glide"], dt=dt).dt == dt


def test_dropping_a_state_that_feeds_back_is_refused_wherever_it_feeds(points):
    """z feeds nothing in this model: dropping it is allowed; each velocity state feeds the
    dynamics, whatever the sign of its entries."""
    tp = points["turn"]
    assert "z" not in lin.linearize(tp, drop=("x", "y", "z")).state_labels
    for n in ("u", "v", "w", "p", "q", "r", "phi", "theta"):
        with pytest.raises(ValueError, match=f"state '{n}' feeds back"):
            lin.linearize(tp, drop=(n,))


def test_split_coupling_and_shift_against_their_definitions(points):
    tp = points["turn"]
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
