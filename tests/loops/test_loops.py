"""The closed loops as linear systems: the autopilots' LTI forms against the autopilots
themselves, the loop analysis against python-control and closed forms, and the measured
frequency response against the exact linear one."""

from __future__ import annotations

import dataclasses
import math

import control
import numpy as np
import pytest

from petrel_ctrl import autopilots
from petrel_ctrl.analysis import linear_validity
from petrel_ctrl.control.interface import Measurement, References
from petrel_ctrl.control.mpc.model import trim_value
from petrel_ctrl.errors import InputError
from petrel_ctrl.loops import (
    Response,
    analyse_loop,
    broken_loop,
    classical_margins,
    design_loops,
    disk_margin,
    measure_response,
    mpc_controller,
    mu_upper,
    pid_controller,
    sampled_plant,
)
from petrel_ctrl.scenario import load_scenario
from petrel_ctrl.signals import CONTROL_NAMES, STATE_NAMES

MEAS = ("z", "phi", "theta", "psi", "u", "q", "r")


def _measurement(tp, y: dict[str, float]) -> Measurement:
    """Measurement of trim + deviations y (states and <control>_actual)."""
    g = lambda n: float(tp.x[STATE_NAMES.index(n)]) + y.get(n, 0.0)
    act = tp.u + np.array([y.get(f"{c}_actual", 0.0) for c in CONTROL_NAMES])
    return Measurement(z=g("z"), phi=g("phi"), theta=g("theta"), psi=g("psi"), u=g("u"), q=g("q"), r=g("r"), act=act)


# --- the controllers as LTI ---------------------------------------------------------------------


@pytest.mark.parametrize("scenario", ["cruise_depth_heading", "glide_sawtooth"])
def test_mpc_lti_reproduces_the_qp_loop(r1, scenario):
    """On its own prediction model, with a step small enough that no bound binds, the
    QP-driven MPC (estimator, target, OSQP path or its shortcut) and the LTI controller give
    the same commands to 1e-6 of their excursion over 60 s."""
    sc = load_scenario(scenario)
    ap = autopilots.mpc_autopilot(r1, sc)
    phase = "cruise" if sc.mode == "cruise" else "dive"
    if sc.mode == "glide":
        ap.depth_band = (-1e9, 1e9)  # no dive/climb switch: one model
    mpc = ap.mpcs[phase]
    m, tp = mpc.model, mpc.model.trim
    K = mpc_controller(mpc, ap.noise_meas, phase)
    assert K.measured == m.measured and K.commands == m.inputs
    # small enough for the glide's slow buoyancy engine to stay off its rate limit
    e = 1.0 if sc.mode == "cruise" else 0.05
    dr = {"z": 0.5 * e, "psi": math.radians(e), "u": 0.02 * e, "path_angle": 0.0, "m0_actual": 0.0}
    r_dev = np.array([dr[n] for n in m.tracked])
    refs = References(depth=trim_value(tp, "z") + dr["z"], heading=trim_value(tp, "psi") + dr["psi"],
                      speed=trim_value(tp, "u") + dr["u"])
    x = np.zeros(m.A.shape[0])
    x[m.states.index("theta")] = 0.01 * e / m.s_x[m.states.index("theta")]  # start off the trim too
    y = m.C_m @ x
    ap.start(_measurement(tp, dict(zip(m.measured, y))), refs, tp.u)
    xi = np.zeros(K.sys.nstates)
    xi[: m.A.shape[0]] = np.linalg.lstsq(m.C_m, y, rcond=None)[0]  # the supervisor's initial estimate
    k = [CONTROL_NAMES.index(n) for n in m.inputs]
    U_qp, U_lti = [], []
    for step in range(int(60 / m.h)):
        y = m.C_m @ x
        meas = dict(zip(m.measured, y))
        meas["z"] = meas.get("z", 0.0) + m.z_rate * step * m.h  # a glide trim's depth moves
        u_qp = ap.step(step * m.h, _measurement(tp, meas), refs)[k] - tp.u[k]
        w = np.r_[y, r_dev]
        U_lti.append(K.sys.C @ xi + K.sys.D @ w)
        xi = K.sys.A @ xi + K.sys.B @ w
        U_qp.append(u_qp)
        x = m.A @ x + m.B @ (u_qp / m.s_u)
    U_qp, U_lti = np.array(U_qp), np.array(U_lti)
    # the premise: every step's QP optimum was its unconstrained one (no bound active)
    assert ap.counts["solved_unconstrained"] == ap.counts["steps"] == len(U_qp)
    scale = np.max(np.abs(U_qp), axis=0)
    assert np.all(scale > 0)
    assert np.max(np.abs(U_qp - U_lti) / scale) < 1e-6


@pytest.mark.parametrize("scenario", ["cruise_depth_heading",
                                      pytest.param("glide_sawtooth", marks=pytest.mark.slow)])
def test_pid_lti_reproduces_the_autopilot(r1, scenario):
    """Every loop together (cascade, D filter on the gyro, integrators, sample time): the
    PID autopilot and its LTI form give the same commands on the sampled linear plant."""
    sc = load_scenario(scenario)
    design = autopilots.pid_design(r1, sc)
    ap = autopilots.pid_autopilot(r1, sc)
    K = pid_controller(design)
    tp = K.trim
    P = sampled_plant(tp, design.h, CONTROL_NAMES, MEAS + tuple(f"{c}_actual" for c in CONTROL_NAMES))
    if sc.mode == "cruise":
        dr = {"ref:z": 0.02, "ref:psi": math.radians(0.5), "ref:u": 0.01}
        start = References(depth=float(tp.x[STATE_NAMES.index("z")]), heading=0.0, speed=float(tp.x[0]))
        refs = References(depth=start.depth + 0.02, heading=math.radians(0.5), speed=start.speed + 0.01)
    else:
        ap.depth_top, ap.depth_bottom = -1e9, 1e9
        dr = {"ref:theta": 0.0, "ref:psi": math.radians(0.5)}
        start = refs = References(depth=math.nan, heading=math.radians(0.5), speed=math.nan)
    # engaged at the trim (the bumpless start then puts every PID state at its trim value:
    # zero deviations), the references stepped from the first sample
    x = np.zeros(P.nstates)
    ap.start(_measurement(tp, {}), start, tp.u)
    xi = np.zeros(K.sys.nstates)
    k = [CONTROL_NAMES.index(c) for c in K.commands]
    U_ap, U_lti = [], []
    for step in range(int(150 / design.h)):
        y = dict(zip(P.output_labels, P.C @ x))
        u = ap.step(step * design.h, _measurement(tp, y), refs) - tp.u
        w = np.r_[[y[n] for n in K.measured], [dr[n] for n in K.references]]
        du = K.sys.C @ xi + K.sys.D @ w
        xi = K.sys.A @ xi + K.sys.B @ w
        U_ap.append(u[k])
        U_lti.append(du)
        x = P.A @ x + P.B @ u
    assert all(v == 0 for v in ap.events["saturated_s"].values())  # the premise: no limit bound
    U_ap, U_lti = np.array(U_ap), np.array(U_lti)
    scale = np.max(np.abs(U_ap), axis=0)
    assert np.max(np.abs(U_ap - U_lti)[:, scale > 0] / scale[scale > 0]) < 1e-9


# --- loop analysis --------------------------------------------------------------------------------


def _pairs(r1):
    """(plant, controller) for the bundled PID and MPC designs in cruise and glide."""
    out = []
    for scenario in ("cruise_depth_heading", "glide_sawtooth"):
        sc = load_scenario(scenario)
        K = pid_controller(autopilots.pid_design(r1, sc))
        drop = ("x", "y") if sc.mode == "cruise" else ("x", "y", "z")
        outs = tuple(m for m in MEAS if not (m == "z" and sc.mode == "glide"))
        out.append((sampled_plant(K.trim, K.h, CONTROL_NAMES, outs, drop=drop), K))
        ap = autopilots.mpc_autopilot(r1, sc)
        phase = "cruise" if sc.mode == "cruise" else "dive"
        Km = mpc_controller(ap.mpcs[phase], ap.noise_meas, phase)
        out.append((sampled_plant(Km.trim, Km.h, CONTROL_NAMES, Km.measured), Km))
    return out


@pytest.fixture(scope="module")
def bundled_loops(r1):
    return [(P, K, analyse_loop(P, K)) for P, K in _pairs(r1)]


@pytest.mark.slow
def test_closed_loop_poles_are_the_block_formula(bundled_loops):
    """The interconnection's poles equal those of the closed-loop matrix written out:
    [[A_p + B_p D_k C_p, B_p C_k], [B_k C_p, A_k]] (strictly proper plant)."""
    for P, K, a in bundled_loops:
        iu = [list(P.input_labels).index(c) for c in K.commands]
        iy = [list(P.output_labels).index(m) for m in K.measured]
        Ap, Bp, Cp = np.asarray(P.A), np.asarray(P.B)[:, iu], np.asarray(P.C)[iy]
        assert np.all(np.asarray(P.D) == 0)
        F = K.feedback
        Ak, Bk, Ck, Dk = (np.asarray(x) for x in (F.A, F.B, F.C, F.D))
        Acl = np.block([[Ap + Bp @ Dk @ Cp, Bp @ Ck], [Bk @ Cp, Ak]])
        ref = np.sort_complex(np.linalg.eigvals(Acl))
        got = np.sort_complex(a.poles)
        assert np.allclose(np.abs(ref), np.abs(got), atol=1e-9) and a.spectral_radius == pytest.approx(
            float(np.max(np.abs(ref))), abs=1e-12)
        assert a.verdict == "stable"  # the bundled designs, nominal: |z| < 1


@pytest.mark.slow
def test_disk_margins_respect_the_classical_ones(bundled_loops):
    """A disk margin guarantees stability for every gain in its range and every phase in
    its cone: the classical crossings must lie outside them (an invariant of any loop)."""
    for _, K, a in bundled_loops:
        for c in (*a.inputs, *a.outputs):
            lo, hi = c.disk.gain_range
            if math.isfinite(c.gain_margin):
                assert c.gain_margin >= hi * (1 - 1e-6) or c.gain_margin <= lo * (1 + 1e-6), (K.kind, c)
            if math.isfinite(c.phase_margin_deg):
                assert abs(c.phase_margin_deg) >= c.disk.phase_deg * (1 - 1e-6), (K.kind, c)
        # perturbing every channel at once guarantees no more than perturbing each alone
        assert a.multiloop_input.alpha <= min(c.disk.alpha for c in a.inputs) * (1 + 1e-9)


@pytest.mark.slow
def test_loop_at_a_time_disk_margin_is_python_controls(bundled_loops):
    """S_jj - 1/2 of the full loop and python-control's disk margin of the broken loop's
    own SISO model agree (two routes: the identity S_jj = 1 / (1 + l_j), and a broken
    interconnection)."""
    for P, K, a in bundled_loops:
        for c in a.inputs[:2]:
            L = broken_loop(P, K, "input", c.channel)
            # on the analysis grid with the refined worst frequency added
            dm, _, _ = control.disk_margins(L, np.sort(np.r_[a.omega, c.disk.frequency]))
            assert float(np.min(dm)) == pytest.approx(c.disk.alpha, rel=1e-6)


@pytest.mark.filterwarnings("ignore:stability_margins")
@pytest.mark.parametrize("dt", [0.0, 0.1])
def test_classical_margins_equal_stability_margins_on_low_order_loops(dt):
    """A third-order loop with a lag, continuous and sampled, and a PID on the cruise pitch
    channel: the same margins as python-control's polynomial method."""
    s = control.tf("s")
    loops = [4 / (s * (s + 1) * (s + 2)), 0.8 * (s + 0.5) / (s * (s + 1) * (0.2 * s + 1))]
    for L in loops:
        Ls = control.ss(L if dt == 0 else control.c2d(L, dt, "zoh"))
        theirs = control.stability_margins(Ls)
        mine = classical_margins(Ls)
        for a, b in zip(mine, (theirs[0], theirs[1], theirs[3], theirs[4])):
            assert (math.isnan(a) and math.isnan(b)) or a == pytest.approx(b, rel=1e-6, abs=1e-9)


def test_classical_margins_on_the_tuned_loop(r1):
    """The tuner's pitch loop (continuous, delay by Pade): ours and python-control's."""
    design = autopilots.pid_design(r1, load_scenario("cruise_depth_heading"))
    L = control.ss(design.loops["heading"].loop)
    gm, pm, _, _, wgc, _ = control.stability_margins(L)
    g, p, _, w = classical_margins(L)
    assert g == pytest.approx(gm, rel=1e-5) and p == pytest.approx(pm, abs=1e-4) and w == pytest.approx(wgc, rel=1e-5)


def test_disk_margin_closed_form_integrator():
    """L = k / s: (S - T) / 2 has magnitude 1/2 at every frequency, so alpha = 2 exactly:
    gain from 0 to infinity, phase 90 deg."""
    L = control.ss(control.tf([3.0], [1.0, 0.0]))
    w = np.geomspace(1e-3, 1e3, 500)
    S = 1.0 / (1.0 + Response(L)(w))
    dm = disk_margin(S, w)
    assert dm.alpha == pytest.approx(2.0, rel=1e-12)
    assert dm.phase_deg == pytest.approx(90.0, rel=1e-12) and dm.gain_range[1] > 1e12


def test_multiloop_disk_margin_of_the_spinning_satellite():
    """Doyle's spinning satellite (a = 10, K = I): each loop alone has a large margin, both
    together a small one.  The mu bound against an independent search for the smallest
    destabilising pair (delta_1, delta_2) of det(I - M diag(delta)) = 0."""
    a = 10.0
    P = control.ss([[0, a], [-a, 0]], np.eye(2), [[1, a], [-a, 1]], np.zeros((2, 2)))
    w = np.geomspace(1e-3, 1e3, 2000)
    S = np.linalg.inv(np.eye(2)[None] + Response(P)(w))
    dm = disk_margin(S, w)
    each = [disk_margin(S[:, j:j + 1, j:j + 1], w).alpha for j in range(2)]
    assert min(each) > 1.0 and dm.alpha < 0.11
    # independent: the smallest max(|delta_1|, |delta_2|) with det(I - M diag(delta)) = 0,
    # by brute force: coarse over every frequency, then fine around the best one
    M = S - 0.5 * np.eye(2)[None]

    def smallest(Mk: np.ndarray, radii: np.ndarray, n_th: int) -> float:
        m11, m22, det = Mk[0, 0], Mk[1, 1], np.linalg.det(Mk)
        d1 = radii[:, None] * np.exp(1j * np.linspace(0, 2 * np.pi, n_th))[None, :]
        d2 = (1 - m11 * d1) / (m22 - det * d1)
        return float(np.min(np.maximum(np.abs(d1), np.abs(d2))))

    coarse = np.array([smallest(Mk, np.geomspace(0.02, 2.0, 41), 181) for Mk in M])
    k = int(np.argmin(coarse))
    best = min(smallest(Mk, np.geomspace(0.05, 0.5, 301), 1441) for Mk in M[max(k - 5, 0): k + 6])
    assert dm.alpha <= best * (1 + 1e-6)      # mu's bound is a guaranteed margin
    assert best <= dm.alpha * 1.02            # and tight (exact for two channels)


def test_mu_upper_bound_properties():
    """mu(M) <= sigma_max(M), mu of a diagonal matrix is its largest entry, and mu is
    invariant under diagonal similarity."""
    rng = np.random.default_rng(3)
    for n in (2, 3, 5):
        M = rng.standard_normal((n, n)) + 1j * rng.standard_normal((n, n))
        mu, _ = mu_upper(M)
        assert mu <= np.linalg.norm(M, 2) * (1 + 1e-12)
        assert mu >= max(abs(np.linalg.eigvals(M))) * (1 - 1e-6)  # spectral radius is a lower bound
        D = np.diag(np.exp(rng.standard_normal(n)))
        assert mu_upper(D @ M @ np.linalg.inv(D))[0] == pytest.approx(mu, rel=1e-4)
        Dg = np.diag(rng.standard_normal(n) + 1j * rng.standard_normal(n))
        assert mu_upper(Dg)[0] == pytest.approx(np.max(np.abs(np.diag(Dg))), rel=1e-6)


def test_unstable_loop_is_called_so(r1):
    """The cruise PID with every gain times -1: the analysis says unstable (from the
    poles) and gives no margin."""
    sc = load_scenario("cruise_depth_heading")
    K = pid_controller(autopilots.pid_design(r1, sc))
    P = sampled_plant(K.trim, K.h, CONTROL_NAMES, MEAS)
    bad = type(K)(control.ss(K.sys.A, K.sys.B, -np.asarray(K.sys.C), -np.asarray(K.sys.D), K.sys.dt,
                             inputs=list(K.sys.input_labels), outputs=list(K.sys.output_labels)),
                  K.measured, K.references, K.commands, K.trim, K.kind)
    a = analyse_loop(P, bad)
    assert a.verdict == "unstable" and a.spectral_radius > 1
    assert a.smallest_disk_margin == 0.0


@pytest.mark.slow
def test_design_on_the_other_reading(r1, reading_b):
    """The R1 glide PID closed on reading B's plant (whose turn gain is 3.3x R1's): still
    stable, with the heading loop's input gain margin above 6 dB, as its 16 dB target was
    set for; the analysis is of the plant given, not the design model."""
    sc = load_scenario("glide_sawtooth")
    K = pid_controller(autopilots.pid_design(r1, sc))
    from petrel_ctrl.trim import trim_glide
    tp_b = trim_glide(reading_b, -math.radians(sc.glide.path_angle_deg), m0=sc.glide.m0)
    outs = ("phi", "theta", "psi", "u", "q", "r")
    a_b = analyse_loop(sampled_plant(tp_b, K.h, CONTROL_NAMES, outs, drop=("x", "y", "z")), K)
    a_r = analyse_loop(sampled_plant(K.trim, K.h, CONTROL_NAMES, outs, drop=("x", "y", "z")), K)
    gm = {a.kind + k: next(c for c in a.inputs if c.channel == "gamma_r").gain_margin_db
          for a, k in ((a_b, "B"), (a_r, "R1"))}
    assert a_b.verdict == "stable"
    assert gm["pid diveB"] > 6.0
    assert gm["pid diveR1"] - gm["pid diveB"] == pytest.approx(20 * math.log10(3.3), abs=1.5)


def test_loop_analysis_rejects_a_mismatched_pair(r1):
    sc = load_scenario("cruise_depth_heading")
    K = pid_controller(autopilots.pid_design(r1, sc))
    with pytest.raises(InputError, match="lacks the controller's commands"):
        analyse_loop(sampled_plant(K.trim, K.h, ("delta_h",), MEAS), K)
    with pytest.raises(InputError, match="sample time"):
        analyse_loop(sampled_plant(K.trim, 0.2, CONTROL_NAMES, MEAS), K)
    with pytest.raises(InputError, match="not a command"):
        broken_loop(sampled_plant(K.trim, K.h, CONTROL_NAMES, MEAS), K, "input", "lp")
    P = sampled_plant(K.trim, K.h, CONTROL_NAMES, MEAS)
    # no channel to break (the multi-loop margin over none was an argmax of nothing) or an unknown one
    with pytest.raises(InputError, match=r"channels_out = \[\]: expected distinct names among"):
        analyse_loop(P, K, channels_out=())
    with pytest.raises(InputError, match=r"channels_in = \['lp'\]: expected distinct names among"):
        analyse_loop(P, K, channels_in=("lp",))


# --- measured frequency response --------------------------------------------------------------


def test_measured_response_of_the_linear_model_is_its_bode(r1):
    """The method itself: on the sampled linearisation the fitted first harmonic is the
    discrete Bode within 1e-3 in gain and 0.1 deg in phase, with no distortion."""
    from petrel_ctrl.trim import trim_cruise
    tp = trim_cruise(r1, 1.5, depth=10.0)
    r = measure_response(tp, "delta_h", ("theta", "q", "w"), [0.05, 0.3, 1.5], [math.radians(2)], h=0.1,
                         plant="linear")
    ratio = r.measured[0] / r.linear
    assert np.max(np.abs(np.abs(ratio) - 1)) < 1e-3
    assert np.max(np.abs(np.degrees(np.angle(ratio)))) < 0.1
    assert np.nanmax(r.distortion) < 1e-4


def test_measured_closed_loop_response_of_the_linear_model(r1):
    """The same in closed loop with the PID autopilot (an input disturbance on delta_h):
    the autopilot object flown, its LTI form predicting."""
    sc = load_scenario("cruise_depth_heading")
    design = autopilots.pid_design(r1, sc)
    K = pid_controller(design)
    r = measure_response(K.trim, "delta_h", ("theta", "z"), [0.1, 0.5], [math.radians(0.5)], h=design.h,
                         controller=autopilots.pid_autopilot(r1, sc), lti=K, plant="linear")
    ratio = r.measured[0] / r.linear
    assert np.max(np.abs(np.abs(ratio) - 1)) < 1e-3
    assert np.max(np.abs(np.degrees(np.angle(ratio)))) < 0.1


@pytest.mark.slow
def test_nonlinear_response_at_small_amplitude_where_the_linearisation_holds(r1):
    """Where the validity check says the step response of delta_h is linear to 10 %, a
    sinusoid of a tenth of that amplitude measures the linear Bode within 2 %; the
    departure grows with the amplitude."""
    from petrel_ctrl.trim import trim_cruise
    tp = trim_cruise(r1, 1.5, depth=10.0)
    val = linear_validity(tp, "delta_h", ("theta", "q", "w"), [math.radians(a) for a in (1, 3, 10, 20)])
    a_small = (val.limit or math.radians(20)) / 10
    r = measure_response(tp, "delta_h", ("theta", "q", "w"), [0.1, 0.4, 1.2], [a_small, 10 * a_small], h=0.1)
    dep = r.departure()
    assert np.all(dep[0] < 0.02)
    assert np.all(dep[1] > dep[0])


def test_measure_response_rejects_bad_input(r1):
    from petrel_ctrl.trim import trim_cruise
    tp = trim_cruise(r1, 1.5)
    with pytest.raises(InputError, match="Nyquist"):
        measure_response(tp, "delta_h", ("theta",), [40.0], [0.01], h=0.1)
    with pytest.raises(InputError, match="amplitudes"):
        measure_response(tp, "delta_h", ("theta",), [0.1], [-0.01], h=0.1)
    with pytest.raises(InputError, match="Table 3"):
        measure_response(tp, "delta_h", ("theta",), [0.1], [2.0], h=0.1)
    with pytest.raises(InputError, match="outputs"):
        measure_response(tp, "delta_h", ("pitch",), [0.1], [0.01], h=0.1)
    with pytest.raises(InputError, match="both the controller"):
        measure_response(tp, "delta_h", ("theta",), [0.1], [0.01], h=0.1, controller=object())


# --- design review ----------------------------------------------------------------------------


def test_review_of_the_bundled_pid_cruise_has_no_failure(r1):
    from petrel_ctrl.loops import review
    rev = review(r1, load_scenario("cruise_depth_heading"), "pid")
    assert rev.failed() == [] and rev.status in ("pass", "warn")
    names = {c.name for c in rev.checks}
    assert {"closed loop stable", "multi-loop disk margin at the inputs", "noise to delta_h",
            "cascade separation"} <= names


def test_review_flags_a_two_step_horizon(r1):
    from petrel_ctrl.control.mpc import MPCWeights
    from petrel_ctrl.kinds.mpc import review as review_mpc
    rev = review_mpc(r1, load_scenario("cruise_depth_heading"), weights=MPCWeights(horizon=2))
    bad = rev.failed("horizon against the slowest tracked mode")
    assert bad and bad[0].value < 0.2


@pytest.mark.slow
def test_review_flags_conflicting_hard_bounds(r1):
    """Hard depth bounds that exclude the trim's own depth (10 m, bounds from 20 m)."""
    import dataclasses

    from petrel_ctrl.kinds.mpc import review as review_mpc
    sc = load_scenario("cruise_depth_heading")
    sc = dataclasses.replace(sc, mpc=dataclasses.replace(sc.mpc, hard_bounds=True, depth_min=20.0))
    rev = review_mpc(r1, sc)
    assert rev.failed("hard bounds feasible at the trim")
    assert rev.status == "fail"


def test_review_flags_an_undetectable_disturbance_model(r1):
    """A disturbance model with one disturbance entering twice (two identical columns of E):
    no measurement can tell them apart."""
    import dataclasses

    from petrel_ctrl.control.mpc import LinearMPC
    from petrel_ctrl.kinds.mpc import review as review_mpc
    sc = load_scenario("cruise_depth_heading")
    ap = autopilots.mpc_autopilot(r1, sc)
    m = ap.mpcs["cruise"].model
    bad = dataclasses.replace(m, E=np.hstack([m.E, m.E[:, :1]]))
    rev = review_mpc(r1, sc, mpcs={"cruise": LinearMPC(bad, ap.mpcs["cruise"].weights)})
    f = rev.failed("offset-free: disturbance model detectable")
    assert f and f[0].value < bad.A.shape[0] + bad.E.shape[1]


@pytest.mark.slow
def test_review_flags_an_unstable_estimator(r1):
    from petrel_ctrl.control.mpc import kalman
    from petrel_ctrl.kinds.mpc import review as review_mpc
    sc = load_scenario("cruise_depth_heading")
    ap = autopilots.mpc_autopilot(r1, sc)
    _, _, L = kalman(ap.mpcs["cruise"].model, ap.noise_meas)
    rev = review_mpc(r1, sc, estimator_gain=-L)
    f = rev.failed("estimator stable")
    assert f and f[0].value > 1.0
    assert rev.failed("closed loop stable")  # the loop closed through it is unstable too


def test_noise_to_command_against_a_simulation(r1):
    """The Lyapunov-equation RMS change per sample of each command against a 20000-sample
    simulation of the closed loop driven by the scenario's white measurement noise (within
    the sampling error of the RMS, 3 %)."""
    from petrel_ctrl.loops import noise_to_command
    sc = load_scenario("cruise_depth_heading")
    K = pid_controller(autopilots.pid_design(r1, sc))
    P = sampled_plant(K.trim, K.h, CONTROL_NAMES, MEAS)
    n, d = sc.noise, math.radians
    sig = {"z": n.depth, "theta": d(n.pitch_deg), "psi": d(n.heading_deg), "u": n.speed, "q": d(n.rate_degps),
           "r": d(n.rate_degps)}
    got = noise_to_command(P, K, sig)
    iu = [list(P.input_labels).index(c) for c in K.commands]
    iy = [list(P.output_labels).index(m) for m in K.measured]
    F = K.feedback
    rng = np.random.default_rng(5)
    xp, xk = np.zeros(P.nstates), np.zeros(F.nstates)
    s = np.array([sig[m] for m in K.measured])
    U = []
    for _ in range(20000):
        y = np.asarray(P.C)[iy] @ xp + s * rng.standard_normal(len(s))
        u = F.C @ xk + F.D @ y
        xk = F.A @ xk + F.B @ y
        uf = np.zeros(P.ninputs)
        uf[iu] = u
        xp = P.A @ xp + P.B @ uf
        U.append(u)
    du = np.diff(np.array(U)[1000:], axis=0)
    for j, c in enumerate(K.commands):
        assert float(np.sqrt(np.mean(du[:, j] ** 2))) == pytest.approx(got[c], rel=0.03)


@pytest.mark.slow
def test_envelope_margins_mark_a_missing_trim_incomplete(r1):
    """On a plant whose propeller tops out at 10 rev/s, a 2 m/s cruise has no trim (it needs
    13.6): that row is 'incomplete' with the reason, not stable; the 1 m/s row is analysed.
    A speed outside the scenario's range is an input error naming it."""
    from petrel_ctrl import params
    from petrel_ctrl.errors import ScenarioError
    from petrel_ctrl.loops import envelope_margins
    text = params.bundled_text().replace('n = { min = -17.0, max = 17.0,', 'n = { min = -10.0, max = 10.0,')
    weak = params.loads(text, "weak propeller")
    sc = load_scenario("cruise_depth_heading")
    rows = envelope_margins(r1, sc, "pid", [1.0, 2.0], plant_vehicle=weak)
    assert rows[0]["verdict"] == "stable" and rows[1]["verdict"] == "incomplete"
    assert "TrimError" in rows[1]["reason"]
    with pytest.raises(ScenarioError, match="initial.speed = 9.0"):
        envelope_margins(r1, sc, "pid", [9.0])


@pytest.mark.slow
def test_review_flags_a_speed_the_fixed_mpc_is_unstable_at(r1):
    """A slow-down from 1.5 to 0.8 m/s with the MPC unscheduled: its 1.5 m/s model closed on
    the 0.8 m/s plant is unstable (the nonlinear run's heading oscillation grows); the PID's
    fixed design holds there; a scheduled MPC is not judged on its design speed's model."""
    import dataclasses

    from petrel_ctrl.loops import speed_range_checks
    sc = load_scenario("cruise_speed_step")
    sc = dataclasses.replace(sc, initial_speed=1.5, speed_ref=((0.0, 1.5), (20.0, 0.8)),
                             mpc=dataclasses.replace(sc.mpc, schedule=False))
    mpc = speed_range_checks(r1, sc, "mpc")
    assert len(mpc) == 1 and mpc[0].status == "fail" and mpc[0].value > 1.0
    pid = speed_range_checks(r1, sc, "pid")
    assert pid[0].status == "pass" and pid[0].value < 1.0
    scheduled = dataclasses.replace(sc, mpc=dataclasses.replace(sc.mpc, schedule=True))
    assert speed_range_checks(r1, scheduled, "mpc")[0].value is None


def test_envelope_checks_judge_each_trim_as_the_point_is_judged():
    from petrel_ctrl.loops import DISK_FLOOR, envelope_checks

    def row(v, verdict="stable", dm=0.9, mi=0.9, mo=0.4, reason=""):
        return {"value": v, "phase": "cruise" if verdict != "incomplete" else "", "verdict": verdict,
                "spectral_radius": 0.99 if verdict == "stable" else 1.01, "input_disk_margin": dm,
                "multiloop_input_disk_margin": mi, "multiloop_output_disk_margin": mo, "reason": reason}

    p, w = DISK_FLOOR
    rows = [row(0.8, dm=p, mi=w, mo=w), row(1.0, dm=w - 1e-9, mi=0.9, mo=w - 1e-9), row(1.5, "unstable"),
            row(2.0, "incomplete", reason="TrimError: no cruise trim")]
    got = {(c.name, c.status) for c in envelope_checks(rows, "m/s")}
    assert got == {
        ("envelope at 0.8 m/s: closed loop stable", "pass"),
        ("envelope at 0.8 m/s: disk margin at the inputs, loop at a time", "pass"),      # at the pass floor
        ("envelope at 0.8 m/s: multi-loop disk margin at the inputs", "warn"),          # at the warn floor
        ("envelope at 0.8 m/s: multi-loop disk margin at the outputs", "pass"),
        ("envelope at 1 m/s: closed loop stable", "pass"),
        ("envelope at 1 m/s: disk margin at the inputs, loop at a time", "fail"),       # under the warn floor
        ("envelope at 1 m/s: multi-loop disk margin at the inputs", "pass"),
        ("envelope at 1 m/s: multi-loop disk margin at the outputs", "warn"),
        ("envelope at 1.5 m/s: closed loop stable", "fail"),                            # and no margins of it
        ("envelope at 2 m/s: analysed", "fail"),
    }
    (missing,) = [c for c in envelope_checks(rows, "m/s") if c.name.endswith("analysed")]
    assert "TrimError: no cruise trim" in missing.detail and missing.value is None


# --- test_design_cache ------------------------------------------------------------
# The MPC design cache of loops.design_loops is keyed on what the design reads: a case
# that varies only the references reuses the design, one that changes what the design reads
# (noise, trim depth, options) gets its own.

def _K(v, sc):
    ((loop,),) = [design_loops(v, sc, "mpc")]
    return loop.controller


def test_the_mpc_design_is_shared_only_by_scenarios_it_cannot_tell_apart(r1):
    sc = load_scenario("cruise_depth_step")
    K = _K(r1, sc)
    varied = dataclasses.replace(sc, depth_ref=((0.0, 10.0), (5.0, 60.0)), heading_ref_deg=((0.0, 40.0),), seed=9,
                                 name="another")
    assert _K(r1, varied) is K
    noisier = dataclasses.replace(sc, noise=dataclasses.replace(sc.noise, depth=0.5))
    deeper = dataclasses.replace(sc, initial_depth=40.0)
    bounded = dataclasses.replace(sc, limits=dataclasses.replace(sc.limits, pitch_max_deg=30.0))
    for other in (noisier, deeper, bounded):
        K2 = _K(r1, other)
        assert K2 is not K
    # the Kalman gain follows the depth noise; the trim follows the initial depth
    assert not np.allclose(np.asarray(_K(r1, noisier).sys.B), np.asarray(K.sys.B))
    assert _K(r1, deeper).trim.x[11] == 40.0 and K.trim.x[11] == sc.initial_depth
