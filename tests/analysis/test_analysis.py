"""Linear analysis (issue 4) against numpy, python-control, scipy and closed forms."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest
import scipy.linalg

from petrel_ctrl import analysis as an
from petrel_ctrl import linearization as lin
from petrel_ctrl import trim
from petrel_ctrl.analysis import reachability
from petrel_ctrl.errors import InputError


@pytest.fixture(scope="module")
def cruise(r1):
    return trim.trim_cruise(r1, n=13.3)


@pytest.fixture(scope="module")
def glide(r1):
    return trim.equilibrium(r1, {"m0": 0.5, "lp": 0.05})


@pytest.mark.parametrize("which", ["cruise", "glide"])
def test_modes_match_numpy(request, which):
    tp = request.getfixturevalue(which)
    sys = lin.linearize(tp, drop=("x", "y", "z", "psi"))
    ev = np.linalg.eigvals(sys.A)
    ms = an.modes(sys)
    # every eigenvalue appears once (pairs once, im > 0), with wn and zeta as defined
    got = [m.eigenvalue for m in ms] + [np.conj(m.eigenvalue) for m in ms if m.eigenvalue.imag > 0]
    assert len(got) == len(ev)
    for lam in ev:
        assert np.min(np.abs(np.array(got) - lam)) < 1e-10
    for m in ms:
        assert m.wn == pytest.approx(abs(m.eigenvalue))
        assert m.zeta == pytest.approx(-m.eigenvalue.real / abs(m.eigenvalue))
        assert sum(m.participation.values()) == pytest.approx(1.0)
        if m.period is not None:
            assert m.period == pytest.approx(2 * math.pi / m.eigenvalue.imag)


def test_mode_labels_on_a_synthetic_system():
    """Block-diagonal system whose modes are known: each block moves named states only."""
    names = ["u", "v", "w", "p", "q", "r", "phi", "theta", "psi"]
    A = np.zeros((9, 9))
    i = {n: k for k, n in enumerate(names)}
    A[i["u"], i["u"]] = -0.3                                        # surge
    A[i["w"], i["w"]] = -2.0                                        # heave-pitch (real, heave)
    A[np.ix_([i["q"], i["theta"]], [i["q"], i["theta"]])] = [[-0.2, -0.1], [1.0, 0.0]]  # pitch pendulum
    A[np.ix_([i["p"], i["phi"]], [i["p"], i["phi"]])] = [[-4.0, 0.0], [1.0, -0.01]]    # roll (two real)
    A[np.ix_([i["v"], i["r"]], [i["v"], i["r"]])] = [[-0.4, -0.5], [0.5, -0.4]]        # sway-yaw pair
    A[i["psi"], i["r"]] = 1.0                                       # heading integrates r
    A[i["u"], i["theta"]] = 0.05                                    # and the pitch drags surge a bit
    sys = control.ss(A, np.zeros((9, 1)), np.eye(9), np.zeros((9, 1)), states=names)
    labels = {round(m.eigenvalue.real, 3): m.label for m in an.modes(sys)}
    assert labels[-0.3] == "surge"
    assert labels[-2.0] == "heave-pitch"
    assert labels[-0.1] == "pitch pendulum"          # -0.1 +- 0.3j
    assert labels[-0.4] == "sway-yaw (Dutch-roll-like)"
    assert labels[-4.0] == "roll"
    assert labels[0.0] == "heading (integrator)"
    A2 = A.copy()
    A2[i["u"], i["u"]] = +0.05
    assert any(m.label == "UNSTABLE surge" and not m.stable for m in an.modes(
        control.ss(A2, np.zeros((9, 1)), np.eye(9), np.zeros((9, 1)), states=names)))


@pytest.mark.parametrize("which", ["cruise", "glide"])
def test_channels_against_ss2tf_and_direct_evaluation(request, which):
    tp = request.getfixturevalue(which)
    sys = lin.linearize(tp, drop=("x", "y"))
    w = np.geomspace(1e-3, 1e2, 60)
    for ch in an.channels(tp):
        i, o = sys.input_labels.index(ch.input), sys.output_labels.index(ch.output)
        direct = np.array([sys.C[o] @ np.linalg.solve(1j * x * np.eye(sys.nstates) - sys.A, sys.B[:, i])
                           + sys.D[o, i] for x in w])
        ours = an.frequency_response(ch.tf, w)
        ref_tf = control.ss2tf(control.ss(sys.A, sys.B[:, [i]], sys.C[[o]], sys.D[[o]][:, [i]]))
        theirs = an.frequency_response(ref_tf, w)
        # ours cancels pole-zero pairs within 0.1 % only where the response moves < 0.1 %
        assert np.max(np.abs(ours - direct) / np.abs(direct)) < 1e-3, ch.name
        assert np.max(np.abs(theirs - direct) / np.abs(direct)) < 1e-5, ch.name
        if ch.dc_gain is not None:  # A is singular (heading, depth integrators): G(s -> 0)
            s0 = 1e-9
            dc = sys.C[o] @ np.linalg.solve(s0 * np.eye(sys.nstates) - sys.A, sys.B[:, i]) + sys.D[o, i]
            assert ch.dc_gain == pytest.approx(dc.real, rel=1e-3)


def test_surge_channel_is_first_order(cruise):
    """n -> u at a straight cruise: m_eff du' = 2 C_F rho n D^4 dn - rho A |X0| u du, where the
    surge mass m + l11 is reduced by its inertial coupling to pitch through z_G (and on to
    heave through l35): m_eff = 1 / (M^-1)_11 with M = M_RB + M_A."""
    from petrel_ctrl import hydrodynamics, mass

    ch = next(c for c in an.channels(cruise) if c.name == "n -> u")
    v = cruise.vehicle
    u0, n0 = cruise.x[0], cruise.u[3]
    m_v, r_G, J = mass.mass_properties(v, 0.0, 0.0, 0.0)
    M = mass.M_RB(m_v, r_G, J) + hydrodynamics.added_mass_matrix(v)
    m_eff = 1.0 / np.linalg.inv(M)[0, 0]
    pole = -v.environment.rho * v.geometry.A * abs(v.viscous.X0) * u0 / m_eff
    gain = 2 * v.propeller.C_F * v.environment.rho * n0 * v.geometry.D ** 4 / (
        v.environment.rho * v.geometry.A * abs(v.viscous.X0) * u0)
    # Through the same inertia coupling u_dot also feels the pitch restoring moment, so the
    # surge pole couples weakly to the pitch pendulum (a ~4e-5 shift no one-state closed
    # form holds); a missing or doubled mass term would move it by percent.
    assert len(ch.poles) == 1 and ch.poles[0].real == pytest.approx(pole, rel=2e-4)
    assert ch.dc_gain == pytest.approx(gain, rel=2e-4)  # same coupling as the pole


def _crossings(L, w):
    G = an.frequency_response(L, w)
    mag, ph = np.abs(G), np.unwrap(np.angle(G))
    k = np.nonzero(np.diff(np.sign(mag - 1)))[0]
    wc = w[k[0]] + (w[k[0] + 1] - w[k[0]]) * (1 - mag[k[0]]) / (mag[k[0] + 1] - mag[k[0]])
    pm = 180 + np.degrees(np.interp(wc, w, ph))
    j = np.nonzero(np.diff(np.sign(np.degrees(ph) + 180)))[0]
    gm = 1 / np.interp(w[j[0]], w, mag) if len(j) else math.inf
    return wc, pm, gm


def test_margins_against_a_dense_crossing_search():
    s = control.tf("s")
    L = 2.0 * (s + 0.5) / (s * (s + 1) * (s + 2) * (0.2 * s + 1))
    m = an.margins(L)
    w = np.geomspace(1e-3, 1e2, 400_000)
    wc, pm, gm = _crossings(L, w)
    assert m.w_gain_crossover == pytest.approx(wc, rel=1e-4)
    assert m.phase_margin == pytest.approx(pm, abs=0.01)
    assert m.gain_margin == pytest.approx(gm, rel=1e-3)
    assert m.delay_margin == pytest.approx(math.radians(pm) / wc, rel=1e-3)
    # disk margin: 1 / max |S| + ... bounded by the classic ones: alpha <= 2 sin(pm / 2)-ish
    S = 1 / (1 + an.frequency_response(L, w))
    T = 1 - S
    assert m.disk_margin == pytest.approx(1 / np.max(np.abs(S - T) / 2), rel=1e-2)


def test_finite_gramian_tends_to_the_lyapunov_solution():
    rng = np.random.default_rng(1)
    Q, _ = np.linalg.qr(rng.standard_normal((4, 4)))
    A = Q @ np.diag([-0.05, -0.3, -2.0, -4.0]) @ Q.T + np.diag([0.1, 0.0, 0.0], 1)  # stable
    assert np.max(np.linalg.eigvals(A).real) < 0
    B = rng.standard_normal((4, 2))
    W = reachability._finite_gramian(A, B @ B.T, 400.0)
    ref = scipy.linalg.solve_continuous_lyapunov(A, -B @ B.T)
    np.testing.assert_allclose(W, ref, rtol=1e-6, atol=1e-9)


def test_controllability_rank_and_a_lost_direction(cruise, glide):
    sys = lin.linearize(glide, drop=("x", "y"), inputs=("m0", "lp", "gamma_r"))
    c = an.controllability(sys, glide)
    assert c.full and 0 < c.weakness < 1
    # with only lp, the symmetric glide's lateral states cannot be reached
    only_lp = lin.linearize(glide, drop=("x", "y"), inputs=("lp",))
    c2 = an.controllability(only_lp, glide)
    assert c2.rank == 5 and not c2.full  # u, w, q, theta, z
    o = an.observability(sys, glide, ["z", "phi", "theta", "psi"])
    assert o.full


@pytest.mark.parametrize("scales", [(1e3, 1.0, 1.0), (1.0, 1e-3, 1.0), (1e-4, 1e4, 1e2)])
def test_controllability_rank_is_invariant_to_input_scaling(glide, scales):
    """rank [B AB ...] = rank [BD ADB ...] for any invertible diagonal D: inputs given in
    other units (kN for N, mrad for rad) reach the same directions."""
    base = lin.linearize(glide, drop=("x", "y"), inputs=("m0", "lp", "gamma_r"))
    ref = an.controllability(base, glide)
    scaled = control.ss(base.A, np.asarray(base.B) @ np.diag(scales), base.C, np.asarray(base.D) @ np.diag(scales),
                        states=list(base.state_labels), inputs=list(base.input_labels),
                        outputs=list(base.output_labels))
    c = an.controllability(scaled, glide)
    assert (c.rank, c.full) == (ref.rank, ref.full) == (len(base.state_labels), True)
    only_lp = lin.linearize(glide, drop=("x", "y"), inputs=("lp",))
    lp_scaled = control.ss(only_lp.A, np.asarray(only_lp.B) * scales[1], only_lp.C, np.asarray(only_lp.D) * scales[1],
                           states=list(only_lp.state_labels), inputs=["lp"], outputs=list(only_lp.output_labels))
    assert an.controllability(lp_scaled, glide).rank == 5


def test_linear_validity_error_grows_with_the_step(cruise):
    v = an.linear_validity(cruise, "delta_h", ["theta", "z"], [0.005, 0.05, 0.3, 0.6], duration=60.0)
    e = v.errors[np.isfinite(v.errors)]
    assert e[0] < 1e-3 and np.all(np.diff(e) > 0)
    assert v.limit is not None and 0.05 < v.limit < 0.6
    assert v.responses[0][0].shape == (2, len(v.t))


# --- discrete models: judged in the z-plane (issue 10) ---------------------------------------


def test_discrete_modes_are_judged_in_the_z_plane(r1):
    """The glide at 30 deg, sampled at 0.5 s: every mode as the continuous model's, none unstable.

    The z-plane eigenvalues are exp(lambda dt) of the continuous ones (a ZOH keeps A's
    eigenvectors), so frequencies, damping and labels must agree, and |z| < 1 exactly where
    re(lambda) < 0.  Before, modes() read z as s and called the roll pendulum unstable.
    """
    tp = trim.trim_glide(r1, -math.pi / 6, m0=0.5)
    cont = an.modes(lin.linearize(tp, drop=("x", "y", "z", "psi")))
    disc = an.modes(lin.linearize(tp, drop=("x", "y", "z", "psi"), dt=0.5))
    assert len(disc) == len(cont)
    for mc, md in zip(cont, disc):
        assert md.eigenvalue == pytest.approx(mc.eigenvalue, abs=1e-9)
        assert md.zeta == pytest.approx(mc.zeta, abs=1e-9)
        assert md.label == mc.label
        assert md.z == pytest.approx(np.exp(mc.eigenvalue * 0.5), abs=1e-9)
        assert md.dt == 0.5 and mc.z is None
        assert md.stable == mc.stable == (not md.integrator)
    assert not any(m.label.startswith("UNSTABLE") for m in disc)


@pytest.mark.parametrize("z, stable", [(0.999, True), (1.001, False), (-0.999, True), (-1.001, False),
                                       (0.0, True)])
def test_discrete_stability_is_abs_z_below_one(z, stable):
    sys = control.ss([[z]], [[1.0]], [[1.0]], [[0.0]], dt=0.1, states=["u"])
    (m,) = an.modes(sys)
    assert m.stable is stable
    assert m.label.startswith("UNSTABLE") is (not stable)
    if z == 0.0:  # deadbeat: a real mode infinitely fast, not an oscillation
        assert m.eigenvalue.real == -math.inf and m.eigenvalue.imag == 0.0 and m.zeta == 1.0
        assert m.period is None and m.time_constant == 0.0


def test_a_discrete_integrator_is_z_one_and_not_deadbeat():
    """z = 1 is ln(1) / dt = 0: an integrator (neither stable nor unstable), as a continuous one."""
    sys = control.ss([[1.0, 0.0], [0.0, 0.5]], [[1.0], [1.0]], [[1.0, 0.0]], [[0.0]], dt=0.2, states=["z", "u"])
    integ, fast = an.modes(sys)
    assert integ.eigenvalue == 0 and integ.integrator and integ.label == "depth (integrator)"
    assert not integ.stable and integ.time_constant == math.inf
    assert fast.eigenvalue == pytest.approx(math.log(0.5) / 0.2, abs=1e-12) and fast.stable


@pytest.mark.parametrize("lam", [1e-4, 1e-6])
def test_a_barely_unstable_continuous_mode_is_labelled_unstable(lam):
    sys = control.ss([[lam]], [[1.0]], [[1.0]], [[0.0]], states=["u"])
    (m,) = an.modes(sys)
    assert not m.stable and m.label.startswith("UNSTABLE")


def test_discrete_gramian_matches_the_continuous_one(r1):
    """The ZOH model's Gramian sum_k A^k B B' A'^k / dt tends to the continuous integral."""
    tp = trim.trim_glide(r1, -math.pi / 6, m0=0.5)
    c = an.controllability(lin.linearize(tp), tp)
    d = an.controllability(lin.linearize(tp, dt=0.05), tp)
    assert d.rank == c.rank
    assert d.gramian_max == pytest.approx(c.gramian_max, rel=1e-3)
    assert d.weakness == pytest.approx(c.weakness, rel=1e-2)


def test_discrete_frequency_response_is_on_the_unit_circle():
    """First-order hold-equivalent of 1/(s+1): G(e^{jw dt}) against the closed form."""
    dt = 0.1
    a = math.exp(-dt)
    sysd = control.ss([[a]], [[1 - a]], [[1.0]], [[0.0]], dt=dt)
    w = np.array([0.01, 1.0, 10.0, math.pi / dt])
    zz = np.exp(1j * w * dt)
    assert np.allclose(an.frequency_response(sysd, w), (1 - a) / (zz - a), rtol=1e-12)
    with pytest.raises(InputError, match="Nyquist"):
        an.frequency_response(sysd, np.array([100.0]))


def test_siso_refuses_a_discrete_model(cruise):
    with pytest.raises(InputError, match="discrete"):
        an.siso(lin.linearize(cruise, dt=0.1), "delta_h", "theta")


# --- mode labels: known answers (issue 16) -----------------------------------------------------


def _osc(a: float, b: float) -> np.ndarray:
    """A 2x2 block with eigenvalues a +- jb whose two states take part equally (0.5 each)."""
    return np.array([[a, -b], [b, a]])


def _mix(l1: float, l2: float, share: float) -> np.ndarray:
    """A symmetric 2x2 block with real eigenvalues l1, l2: the first state takes part in l1
    by ``share`` (cos^2 of the eigenvector's angle), the second by 1 - share."""
    c, s = math.sqrt(share), math.sqrt(1 - share)
    R = np.array([[c, -s], [s, c]])
    return R @ np.diag([l1, l2]) @ R.T


@pytest.mark.parametrize("states, A, expected", [
    (("u",), [[-0.1]], {-0.1: "surge"}),
    (("u",), [[0.01]], {0.01: "UNSTABLE surge"}),
    (("w",), [[-0.5]], {-0.5: "heave-pitch"}),
    (("q", "theta"), _osc(-0.1, 1.0), {-0.1: "pitch pendulum"}),
    (("w", "theta"), _osc(-0.1, 1.0), {-0.1: "heave-pitch oscillation"}),
    (("u", "theta"), _osc(-0.1, 1.0), {-0.1: "pitch-surge (phugoid-like)"}),
    (("p", "phi"), _osc(-0.2, 2.0), {-0.2: "roll pendulum"}),
    (("v", "r"), _osc(-0.2, 0.5), {-0.2: "sway-yaw (Dutch-roll-like)"}),
    (("phi",), [[-1.0]], {-1.0: "roll"}),
    (("v",), [[-0.05]], {-0.05: "sway-yaw"}),
    # slow, some roll: the spiral; its partner (roll 0.7) is the roll subsidence
    (("phi", "r"), _mix(-0.05, -2.0, 0.3), {-0.05: "spiral", -2.0: "roll"}),
    # the same roll share, but not slow (|re| >= 0.15 1/s): sway-yaw
    (("phi", "r"), _mix(-0.5, -2.0, 0.3), {-0.5: "sway-yaw", -2.0: "roll"}),
    # surge 0.55 / sway 0.45 and the reverse: each named by the larger side, both coupled (> 0.25)
    (("u", "v"), _mix(-0.3, -1.0, 0.55), {-0.3: "surge, coupled", -1.0: "sway-yaw, coupled"}),
    # 0.8 / 0.2: not coupled
    (("u", "v"), _mix(-0.3, -1.0, 0.8), {-0.3: "surge", -1.0: "sway-yaw"}),
    # a decaying heading-only mode is lateral and not slow: sway-yaw
    (("z", "psi"), [[0.0, 0.0], [0.0, -1.0]], {0.0: "depth (integrator)", -1.0: "sway-yaw"}),
    (("psi",), [[0.0]], {0.0: "heading (integrator)"}),
    (("u",), [[0.0]], {0.0: "neutral (integrator)"}),
])
def test_mode_labels_known_answers(states, A, expected):
    """Each label of the rule in modes() on a system whose participations are set by
    construction (one state, an equal-share oscillation, or a rotated symmetric pair)."""
    A = np.asarray(A, dtype=float)
    n = len(states)
    sys = control.ss(A, np.zeros((n, 1)), np.zeros((1, n)), [[0.0]], states=list(states))
    got = {round(m.eigenvalue.real, 9): m.label for m in an.modes(sys)}
    assert got == {round(k, 9): v for k, v in expected.items()}
