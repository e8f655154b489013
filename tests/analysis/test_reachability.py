"""Reachability (analysis.reachability): known answers, and the arguments refused."""

from __future__ import annotations

import math
import re

import control
import numpy as np
import pytest
import scipy.integrate
import scipy.linalg

from petrel_ctrl import analysis as an
from petrel_ctrl import trim
from petrel_ctrl.analysis import controllability, observability, reachability
from petrel_ctrl.errors import InputError
from petrel_ctrl.linearization import linearize


# --- test_reachability_known_answers ----------------------------------------------
# Controllability and observability Gramians against independent computations: the
# finite-horizon integral from the Lyapunov solution, the discrete sum written out, and the
# scaled measures of a trim point's model rebuilt by hand.

def _stable(n, seed):
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    A = Q @ np.diag(-np.linspace(0.2, 3.0, n)) @ Q.T
    return A, rng.standard_normal((n, 2))


@pytest.mark.parametrize("T", [0.3, 2.0, 7.5])
def test_the_finite_horizon_gramian_before_it_converges(T):
    # W(T) = W_inf - Phi(T) W_inf Phi(T)' with A W_inf + W_inf A' + B B' = 0
    A, B = _stable(4, 3)
    W_inf = scipy.linalg.solve_continuous_lyapunov(A, -B @ B.T)
    Phi = scipy.linalg.expm(A * T)
    ref = W_inf - Phi @ W_inf @ Phi.T
    W = reachability._finite_gramian(A, B @ B.T, T)
    np.testing.assert_allclose(W, ref, rtol=1e-9, atol=1e-12)
    np.testing.assert_array_equal(W, W.T)


def _sum_written_out(A, B, steps):
    """sum_k A^k B B' A'^k over k = 0 .. steps - 1, term by term."""
    ref = np.zeros_like(A)
    Ak = np.eye(A.shape[0])
    for _ in range(steps):
        ref += Ak @ B @ B.T @ Ak.T
        Ak = Ak @ A
    return ref


@pytest.mark.parametrize("steps", [1, 2, 3, 4, 5, 7, 8, 13, 64, 100])
def test_the_discrete_gramian_is_the_sum_written_out(steps):
    rng = np.random.default_rng(steps)
    A = 0.9 * np.linalg.qr(rng.standard_normal((3, 3)))[0] + 0.05 * rng.standard_normal((3, 3))
    B = rng.standard_normal((3, 2))
    ref = _sum_written_out(A, B, steps)
    W = reachability._finite_gramian_discrete(A, B @ B.T, steps)
    np.testing.assert_allclose(W, ref, rtol=1e-10, atol=1e-12)


@pytest.fixture(scope="module")
def glide_model(r1):
    tp = trim.trim_glide(r1, np.radians(-30), speed=0.4)
    return tp, linearize(tp, drop=("x", "y"), inputs=("m0", "lp", "gamma_r"))


def _scaled(sys, tp):
    # 1 m/s, 0.1 rad/s, 0.1 rad, 10 m; inputs by half their range (from the limits table)
    unit_scale = {"u": 1, "v": 1, "w": 1, "p": 0.1, "q": 0.1, "r": 0.1, "phi": 0.1,
                  "theta": 0.1, "psi": 0.1, "z": 10.0}
    sx = np.array([unit_scale[n] for n in sys.state_labels], dtype=float)
    lim = {n: tp.vehicle.limits.bounds(n) for n in sys.input_labels}
    si = np.array([(lim[n][1] - lim[n][0]) / 2 for n in sys.input_labels])
    A = np.asarray(sys.A) / sx[:, None] * sx[None, :]
    B = np.asarray(sys.B) / sx[:, None] * si[None, :]
    C = np.asarray(sys.C) * sx[None, :]
    return A, B, C


def test_controllability_measures_are_those_of_the_scaled_gramian(glide_model):
    tp, sys = glide_model
    c = an.controllability(sys, tp, horizon=20.0)
    A, B, _ = _scaled(sys, tp)
    # the 20 s Gramian by quadrature of exp(A t) B B' exp(A' t) (Simpson, 2001 nodes), with
    # exp(A t_k) B stepped by one transition matrix (2001 matrix exponentials took 2.6 s)
    t = np.linspace(0.0, 20.0, 2001)
    step = scipy.linalg.expm(A * (t[1] - t[0]))
    F = [B]
    for _ in t[1:]:
        F.append(step @ F[-1])
    F = np.array(F)
    W = scipy.integrate.simpson(np.einsum("kij,klj->kil", F, F), x=t, axis=0)
    ev, vec = np.linalg.eigh(0.5 * (W + W.T))
    assert c.horizon == 20.0 and c.n == len(sys.state_labels) and c.tol == 1e-9
    assert c.gramian_max == pytest.approx(ev[-1], rel=1e-6)
    assert c.gramian_min == pytest.approx(max(ev[0], 0.0), rel=1e-4, abs=1e-12 * ev[-1])
    assert c.weakness == pytest.approx(c.gramian_min / c.gramian_max)
    # the weakest direction: the least eigenvector, largest entry +-1
    w = np.array([c.weakest[n] for n in sys.state_labels])
    assert np.max(np.abs(w)) == pytest.approx(1.0)
    v0 = vec[:, 0] / vec[np.argmax(np.abs(vec[:, 0])), 0]
    np.testing.assert_allclose(w * np.sign(w[np.argmax(np.abs(w))]), v0, atol=1e-3)


def test_observability_is_the_dual_of_the_scaled_model(glide_model):
    tp, sys = glide_model
    outs = ["z", "theta"]
    o = an.observability(sys, tp, outs, horizon=15.0)
    A, _, C = _scaled(sys, tp)
    rows = [list(sys.output_labels).index(n) for n in outs]
    Cr = C[rows]
    K = control.obsv(A, Cr)
    s = np.linalg.svd(K, compute_uv=False)
    assert o.rank == int(np.sum(s > 1e-9 * s[0]))
    W = reachability._finite_gramian(A.T, Cr.T @ Cr, 15.0)
    ev = np.linalg.eigvalsh(W)
    assert o.gramian_max == pytest.approx(ev[-1], rel=1e-9)


def test_no_input_reaches_nothing(glide_model):
    tp, sys = glide_model
    zero = control.ss(sys.A, np.zeros_like(np.asarray(sys.B)), sys.C, sys.D,
                      states=list(sys.state_labels), inputs=list(sys.input_labels),
                      outputs=list(sys.output_labels))
    c = an.controllability(zero, tp)
    assert c.rank == 0 and not c.full
    assert c.gramian_max == 0.0 and c.weakness == 0.0


def test_an_unknown_output_is_refused_naming_the_model_outputs(glide_model):
    tp, sys = glide_model
    with pytest.raises(InputError) as err:
        an.observability(sys, tp, ["z", "pitch"])
    assert str(err.value) == (f"observability: outputs ['pitch'] are not outputs of the model "
                              f"(it has {list(sys.output_labels)})")


def test_a_discrete_model_uses_the_discrete_sum_over_the_horizon(r1):
    tp = trim.trim_glide(r1, np.radians(-30), speed=0.4)
    dt = 0.5
    d = linearize(tp, drop=("x", "y"), inputs=("m0", "lp"), dt=dt)
    c = an.controllability(d, tp, horizon=10.0)
    A, B, _ = _scaled(d, tp)
    ref = _sum_written_out(A, B, 20)  # 10 s / 0.5 s
    assert c.gramian_max == pytest.approx(np.linalg.eigvalsh(ref / dt)[-1], rel=1e-9)


def test_a_discrete_models_observability_is_the_discrete_sum(r1):
    # the dual: sum_k A'^k C' C A^k, the sum of (A', C') written out
    tp = trim.trim_glide(r1, np.radians(-30), speed=0.4)
    dt = 0.5
    d = linearize(tp, drop=("x", "y"), inputs=("m0", "lp"), dt=dt)
    outs = ["z", "theta"]
    o = an.observability(d, tp, outs, horizon=10.0)
    A, _, C = _scaled(d, tp)
    Cr = C[[list(d.output_labels).index(n) for n in outs]]
    ev = np.linalg.eigvalsh(_sum_written_out(A.T, Cr.T, 20) / dt)
    assert o.gramian_max == pytest.approx(ev[-1], rel=1e-9)
    assert o.gramian_min == pytest.approx(max(ev[0], 0.0), rel=1e-6, abs=1e-12 * ev[-1])


# --- test_reachability_arguments --------------------------------------------------
# controllability and observability check their tolerance and horizon, name an input that
# is not a PETREL control (its Table 3 range is what scales the Gramian), and observability,
# which scales no input, reads a model whatever its inputs are called.

@pytest.fixture(scope="module")
def cruise(r1):
    tp = trim.trim_cruise(r1, speed=1.5)
    return tp, linearize(tp, drop=("x", "y"))


@pytest.mark.parametrize("fn", ["controllability", "observability"])
@pytest.mark.parametrize("kwargs, message", [
    (dict(tol=0.0), "tol = 0.0; expected a number in (0, 1)"),
    (dict(tol=-1e-9), "tol = -1e-09; expected a number in (0, 1)"),
    (dict(tol=1.0), "tol = 1.0; expected a number in (0, 1)"),
    (dict(tol=math.nan), "tol = nan; expected a number in (0, 1)"),
    (dict(horizon=0.0), "horizon = 0.0 s; expected a finite number > 0"),
    (dict(horizon=-60.0), "horizon = -60.0 s; expected a finite number > 0"),
    (dict(horizon=math.inf), "horizon = inf s; expected a finite number > 0"),
])
def test_tolerance_and_horizon_are_checked(cruise, fn, kwargs, message):
    tp, sys = cruise
    call = {"controllability": lambda: controllability(sys, tp, **kwargs),
            "observability": lambda: observability(sys, tp, ["theta", "z"], **kwargs)}[fn]
    with pytest.raises(InputError, match="^" + re.escape(f"{fn}: {message}")):
        call()


def _renamed_inputs(sys):
    return control.ss(sys.A, sys.B, sys.C, sys.D, states=list(sys.state_labels),
                      inputs=[f"cmd{k}" for k in range(sys.ninputs)], outputs=list(sys.output_labels))


def test_an_input_that_is_not_a_petrel_control_is_named(cruise):
    tp, sys = cruise
    with pytest.raises(InputError, match=re.escape("controllability: the model's inputs ['cmd0', 'cmd1'")):
        controllability(_renamed_inputs(sys), tp)


def test_observability_does_not_read_the_inputs(cruise):
    tp, sys = cruise
    a = observability(sys, tp, ["theta", "z"])
    b = observability(_renamed_inputs(sys), tp, ["theta", "z"])
    assert (a.rank, a.n) == (b.rank, b.n)
    assert a.gramian_min == b.gramian_min and a.gramian_max == b.gramian_max
    assert a.weakest == b.weakest
    # and the boundary values inside the ranges are accepted
    c = observability(sys, tp, ["theta", "z"], tol=1e-15, horizon=1e-3)
    assert np.isfinite(c.gramian_max) and c.gramian_max > 0
