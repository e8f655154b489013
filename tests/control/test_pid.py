"""The discrete PID and the tuner (issue 5)."""

from __future__ import annotations

import math
import re

import control
import numpy as np
import pytest

from petrel_ctrl import linearization as lin
from petrel_ctrl.control import autopilot as ap
from petrel_ctrl.control.pid import PID, PIDGains, PIDLimits
from petrel_ctrl.control.tuning import LoopTarget, TuningError, pid_tf, tune_pid
from petrel_ctrl.errors import InputError


def test_pid_terms_against_closed_forms():
    h = 0.1
    p = PID(PIDGains(kp=2.0, ki=0.5), PIDLimits(), h, u_ff=1.0)
    out = [p.step(1.0, 0.0) for _ in range(10)]
    # u_k = u_ff + kp e + ki e h k (forward Euler: the integral lags one sample)
    np.testing.assert_allclose(out, [1.0 + 2.0 + 0.5 * h * k for k in range(10)], rtol=1e-12)
    # filtered derivative on the measurement: a unit ramp y = t gives -kd (1 - a^k) -> -kd
    d = PID(PIDGains(kp=0.0, kd=3.0, t_f=0.5), PIDLimits(), h)
    ys = [d.step(0.0, k * h) for k in range(200)]
    a = 0.5 / (0.5 + h)
    np.testing.assert_allclose(ys[1:], [-3.0 * (1 - a**k) for k in range(1, 200)], rtol=1e-10)
    # a measured rate gives the same derivative without differencing
    g = PID(PIDGains(kp=0.0, kd=3.0, t_f=0.5), PIDLimits(), h)
    yg = [g.step(0.0, k * h, y_rate=1.0) for k in range(200)]
    np.testing.assert_allclose(yg[1:], [-3.0 * (1 - a ** (k + 1)) for k in range(1, 200)], rtol=1e-10)


def test_limits_rate_and_bumpless_reset():
    p = PID(PIDGains(kp=10.0), PIDLimits(u_min=-1.0, u_max=1.0, rate_max=2.0), 0.1)
    p.reset(u0=0.0, r=0.0, y=0.0)
    out = [p.step(1.0, 0.0) for _ in range(8)]
    np.testing.assert_allclose(out, [0.2, 0.4, 0.6, 0.8, 1.0, 1.0, 1.0, 1.0])  # 2 /s, then 1
    assert p.saturated
    q = PID(PIDGains(kp=1.5, ki=0.2), PIDLimits(), 0.1, u_ff=0.3)
    q.reset(u0=0.77, r=2.0, y=1.0)
    assert q.step(2.0, 1.0) == pytest.approx(0.77)  # bumpless: the first output is u0


@pytest.mark.parametrize("aw", ["back_calculation", "conditional"])
def test_anti_windup_recovers_faster_than_a_winding_integrator(aw):
    """First-order plant y' = -y + u, |u| <= 1, big step: the windup overshoot is larger."""
    def run(mode):
        pid = PID(PIDGains(kp=2.0, ki=2.0), PIDLimits(u_min=-1.0, u_max=1.0, anti_windup=mode), 0.05)
        y, ys = 0.0, []
        for _ in range(800):
            u = pid.step(0.9, y)
            y += 0.05 * (-y + u)
            ys.append(y)
        return max(ys) - 0.9
    assert run(aw) < 0.3 * run("none")


def test_bad_gains_and_limits_are_rejected():
    with pytest.raises(ValueError, match="t_f"):
        PIDGains(kp=1.0, t_f=-1.0)
    with pytest.raises(ValueError, match="u_min"):
        PIDLimits(u_min=1.0, u_max=0.0)
    with pytest.raises(ValueError, match="anti_windup"):
        PIDLimits(anti_windup="clamp")


def _independent_loop(tp, inp, out, gains, h, closed=None, drop=("x", "y", "z", "psi")):
    """L(s) from the linear model by ss2tf, the PID written out, the ZOH delay by Pade.

    States the loop neither sees nor feeds back (the heading and depth integrators) are
    dropped: uncancelled in a full-order ss2tf they would show as closed-loop poles at 0.
    """
    sys = lin.linearize(tp, drop=drop, actuators=True) if closed is None else closed
    i, o = sys.input_labels.index(inp), sys.output_labels.index(out)
    G = control.ss2tf(control.ss(sys.A, sys.B[:, [i]], sys.C[[o]], sys.D[[o]][:, [i]]))
    s = control.tf("s")
    C = gains.kp + gains.ki / s + (gains.kd * s / (gains.t_f * s + 1) if gains.kd else 0)
    if gains.t_y:
        C = C / (gains.t_y * s + 1)  # the measurement low-pass is in the loop
    return G * C * control.tf(*control.pade(h / 2, 3))


# The independent loops are full-order ss2tf polynomials (16th order): scipy warns about
# their near-zero leading numerator coefficients and python-control's evaluation overflows
# at high frequency; the margins near crossover are unaffected.
_FULL_ORDER = [pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning"),
               pytest.mark.filterwarnings("ignore:Badly conditioned filter coefficients")]


@_FULL_ORDER[0]
@_FULL_ORDER[1]
def test_cruise_loops_meet_their_targets_independently(r1):
    from petrel_ctrl.control.tuning import close_loop_on

    d = ap.design_cruise(r1, 1.5, 0.1)
    sys = lin.linearize(d.trim, drop=("x", "y", "psi"), actuators=True)
    loops = {
        "pitch": _independent_loop(d.trim, "delta_h", "theta", d.loops["pitch"].gains, 0.1),
        "heading": _independent_loop(d.trim, "delta_v", "psi", d.loops["heading"].gains, 0.1,
                                     drop=("x", "y", "z")),
        "speed": _independent_loop(d.trim, "n", "u", d.loops["speed"].gains, 0.1),
        "depth": _independent_loop(d.trim, "theta_cmd", "z", d.loops["depth"].gains, 0.1,
                                   close_loop_on(sys, "delta_h", "theta", d.loops["pitch"].controller, "theta_cmd")),
    }
    for name, L in loops.items():
        gm, pm, *_ = control.stability_margins(L)
        assert pm >= 59.0, (name, pm)
        assert (not np.isfinite(gm)) or 20 * math.log10(gm) >= 6.0 - 1e-6, (name, gm)
        assert np.all(control.feedback(L, 1).poles().real < 0), name
    # the cascade keeps its separation: outer crossover <= inner / 4
    assert d.loops["depth"].crossover <= d.loops["pitch"].crossover / 4 + 1e-12


@_FULL_ORDER[0]
@_FULL_ORDER[1]
def test_glide_loops_meet_their_targets_independently(r1, glide_design_r1):
    d = glide_design_r1
    for ph, tp in (("dive", d.dive), ("climb", d.climb)):
        for loop, inp, out in (("pitch", "lp", "theta"), ("heading", "gamma_r", "psi")):
            drop = ("x", "y", "z") if out == "psi" else ("x", "y", "z", "psi")
            L = _independent_loop(tp, inp, out, d.loops[f"{loop} {ph}"].gains, 0.5, drop=drop)
            gm, pm, *_ = control.stability_margins(L)
            assert pm >= 59.0 and 20 * math.log10(gm) >= 6.0 - 1e-6, (loop, ph, pm, gm)
            if loop == "pitch":
                # the closed loop's modes below the pi/h Nyquist frequency are damped to 0.3:
                # the pitch pendulum rang at zeta 0.05 under the integral-only loop
                poles = control.feedback(L, 1).poles()
                osc = [p for p in poles if p.imag > 1e-6 and abs(p) < math.pi / 0.5]
                zeta = min(-p.real / abs(p) for p in osc)
                assert zeta >= 0.3 - 1e-3, (loop, ph, zeta)


def test_a_given_crossover_is_met_and_an_impossible_target_is_explained():
    s = control.tf("s")
    G = 1 / (s * (s + 1))
    t = tune_pid(G, LoopTarget(crossover=0.5), name="double")
    L = t.loop
    assert abs(np.abs(L(0.5j)) - 1) < 1e-6 and t.margins.phase_margin == pytest.approx(60.0, abs=0.5)
    # a triple integrator has -270 deg everywhere: 60 deg of margin needs +150 deg of lead
    with pytest.raises(TuningError, match=r"triple: no PID controller meets PM >= 60 deg.*damping >= 0.25.*tried crossovers"):
        tune_pid(1 / s**3, LoopTarget(), name="triple")


def test_a_lightly_damped_plant_gets_its_derivative_for_damping():
    """A pendulum (zeta 0.05 at 1 rad/s) behind an actuator lag (tau 0.2 s): a PID designed
    at the crossover alone cannot damp it below the resonance, so the tuner chooses the
    derivative first.  The closed loop, written out independently, has every mode damped
    to the floor; an integral-only design (what margins alone accepted) is not."""
    s = control.tf("s")
    G = 1.0 / ((s**2 + 0.1 * s + 1.0) * (0.2 * s + 1.0))
    t = tune_pid(G, LoopTarget(max_crossover=0.3, min_damping=0.3, derivative_filter=10.0), name="pendulum")
    g = t.gains
    assert g.kd > 0 and "derivative chosen first for damping" in t.explanation
    C = g.kp + g.ki / s + g.kd * s / (g.t_f * s + 1)
    poles = control.feedback(C * G, 1).poles()
    assert np.all(poles.real < 0)
    assert min(-p.real / abs(p) for p in poles if p.imag > 1e-9) >= 0.3 - 1e-3
    i_only = control.feedback(0.02 / s * G, 1).poles()
    assert min(-p.real / abs(p) for p in i_only if p.imag > 1e-9) < 0.1


def test_the_noise_gain_is_the_discrete_pid_s_noise_amplification():
    """sigma_u / sigma_y of the PID class driven by white measurement noise (no integral:
    it would random-walk), against noise_gain from the impulse response; and the closed
    forms of a P and of a first-order low-pass (backward Euler, a = t_y / (t_y + h))."""
    from petrel_ctrl.control.tuning import noise_gain

    rng = np.random.default_rng(7)
    y = rng.standard_normal(100_000)
    h = 0.5
    for g in (PIDGains(kp=3.0), PIDGains(kp=3.0, t_y=5.0), PIDGains(kp=1.0, kd=4.0, t_f=1.0)):
        p = PID(g, PIDLimits(anti_windup="none"), h)
        u = np.array([p.step(0.0, yk) for yk in y])
        measured = np.std(u[1000:]) / np.std(y)
        assert noise_gain(g, 0.01, h) == pytest.approx(measured, rel=0.02), g
    assert noise_gain(PIDGains(kp=3.0), 0.01, h) == pytest.approx(3.0, rel=1e-12)
    a = 5.0 / 5.5  # y_f = a y_f + (1 - a) y: gain (1 - a) / sqrt(1 - a^2)
    assert noise_gain(PIDGains(kp=3.0, t_y=5.0), 0.01, h) == pytest.approx(3.0 * (1 - a) / math.sqrt(1 - a * a), rel=1e-6)
    # the integral is left out: it does not change the figure
    assert noise_gain(PIDGains(kp=3.0, ki=0.1, t_y=5.0), 0.01, h) == noise_gain(PIDGains(kp=3.0, t_y=5.0), 0.01, h)


def test_the_glide_heading_loop_keeps_heading_noise_off_the_roll_mass(r1, glide_design_r1):
    """The glide heading loops meet their 2 rad/rad noise-gain limit (the PID with its
    derivative had 36), measured on the PID class with the scenario's 0.5 deg noise."""
    d = glide_design_r1
    rng = np.random.default_rng(3)
    noise = math.radians(0.5) * rng.standard_normal(50_000)
    for ph in ("dive", "climb"):
        g = d.loops[f"heading {ph}"].gains
        p = PID(g, PIDLimits(anti_windup="none"), 0.5)
        u = np.array([p.step(0.0, e) for e in noise])
        assert np.std(u[500:]) / np.std(noise) <= 2.0 * 1.1, (ph, g)


def test_the_glide_heading_loop_designed_on_r1_is_stable_on_reading_b(r1, reading_b, glide_design_r1):
    """The readings disagree 3.3x on gamma_r -> psi; the R1 design's gain margin covers it,
    checked independently: the R1 controller closed on B's linearisation, with the ZOH
    delay as a Pade approximant, by python-control's own margins and closed-loop poles."""
    from petrel_ctrl.analysis import siso
    from petrel_ctrl.trim import trim_glide

    d = glide_design_r1
    C = d.loops["heading dive"].controller
    num, den = control.pade(0.25, 3)
    gains = []
    for v in (r1, reading_b):
        sys = lin.linearize(trim_glide(v, -math.radians(30.0), m0=0.5), drop=("x", "y"), actuators=True)
        G = siso(sys, "gamma_r", "psi")
        gains.append(abs(complex(G(0.02j))))
        L = C * G * control.tf(num, den)
        gm, pm, *_ = control.stability_margins(L)
        assert 20 * math.log10(gm) >= 6.0 and pm >= 30.0, (v.reading, gm, pm)
        assert np.all(control.poles(control.feedback(L, 1)).real < 0)
    assert gains[1] / gains[0] > 3.0  # the uncertainty the margin is there for


@pytest.mark.slow
def test_the_glide_pid_designed_on_r1_holds_heading_on_reading_b(r1, reading_b):
    from petrel_ctrl import autopilots, closed_loop, scenario

    sc = scenario.load_scenario("glide_sawtooth")
    res = closed_loop.run(reading_b, sc, autopilots.pid_autopilot(r1, sc), duration=1500.0)
    psi = np.degrees(res["psi"][res.t > 900.0])
    assert np.ptp(psi) < 2 * sc.spec.heading_tol_deg and abs(psi.mean() - 45.0) < sc.spec.heading_tol_deg


# --- test_pid_non_finite_inputs ---------------------------------------------------
# PID.step refuses a set point, measurement or rate that is not finite, and a refused
# sample leaves the controller's state as it was (the next good sample gives what it would
# have given).

def _pid():
    return PID(PIDGains(kp=2.0, ki=0.5, kd=1.0, t_f=0.2), PIDLimits(u_min=-1.0, u_max=1.0, rate_max=2.0), 0.1)


@pytest.mark.parametrize("args, shown", [
    ((math.nan, 0.0, None), "r = nan, y = 0.0, y_rate = None"),
    ((0.0, math.inf, None), "r = 0.0, y = inf, y_rate = None"),
    ((0.0, 0.0, -math.inf), "r = 0.0, y = 0.0, y_rate = -inf"),
    ((0.0, 0.1, math.nan), "r = 0.0, y = 0.1, y_rate = nan"),
])
def test_a_non_finite_sample_is_named_and_changes_nothing(args, shown):
    good, hit = _pid(), _pid()
    for p in (good, hit):
        p.step(0.5, 0.1)
    with pytest.raises(InputError, match="^" + re.escape(f"PID.step: {shown}: expected finite numbers")):
        hit.step(*args)
    assert hit.step(0.5, 0.12, 0.3) == good.step(0.5, 0.12, 0.3)
    assert hit.integral == good.integral and math.isfinite(hit.integral)


# --- test_pid_gains_messages ------------------------------------------------------
# PID gains that are not numbers, not finite, or a set-point weight outside [0, 1] are
# refused with the gain's name, its value and what is expected.

@pytest.mark.parametrize("name", ["kp", "ki", "kd", "t_f", "b", "t_y"])
@pytest.mark.parametrize("value", [math.nan, math.inf, "1.0", True])
def test_a_gain_that_is_no_finite_number_is_named(name, value):
    with pytest.raises(InputError, match="^" + re.escape(f"PID gain {name} = {value!r}: expected a finite number") + "$"):
        PIDGains(**{"kp": 1.0, name: value})


@pytest.mark.parametrize("b", [-0.1, 1.5])
def test_a_set_point_weight_outside_0_1_is_named(b):
    with pytest.raises(InputError, match="^" + re.escape(f"PID set-point weight b = {b!r}: expected a value in [0, 1]") + "$"):
        PIDGains(kp=1.0, b=b)
    assert PIDGains(kp=1.0, b=0.0).b == 0.0 and PIDGains(kp=1.0, b=1.0).b == 1.0


# --- test_pid_reset_defaults ------------------------------------------------------
# A PID reset without a measurement starts from y = 0: the first sample at y = 0 has no
# derivative kick (and no low-pass transient), and a bumpless reset to u0 with the default
# measurement gives u0 at (r, y) = (0, 0).

GAINS = PIDGains(kp=2.0, ki=0.5, kd=3.0, t_f=0.2, t_y=0.3)


def _pid_pid_reset_defaults():
    return PID(GAINS, PIDLimits(u_min=-10.0, u_max=10.0), h=0.1, u_ff=0.4)


def test_a_reset_without_y_has_no_derivative_kick_at_y_zero():
    pid = _pid_pid_reset_defaults()
    pid.step(1.0, 5.0)  # leave state behind
    pid.reset()
    assert pid.step(0.0, 0.0) == pytest.approx(0.4, abs=1e-15)  # u_ff alone


def test_a_bumpless_reset_without_y_gives_u0_at_the_origin():
    pid = _pid_pid_reset_defaults()
    pid.step(1.0, 5.0)
    pid.reset(u0=-1.3)
    assert pid.step(0.0, 0.0) == pytest.approx(-1.3, abs=1e-12)


# --- test_pid_sample_time ---------------------------------------------------------
# A PID runs at a positive, finite sample time: 0, a negative and a non-finite h are
# refused with the value and what is expected; a very short one is accepted.

@pytest.mark.parametrize("h", [0.0, -0.1, math.inf, math.nan, "0.1", True])
def test_a_non_positive_or_non_finite_sample_time_is_refused(h):
    unit = " s" if isinstance(h, float) else ""  # a non-number is not one of seconds
    with pytest.raises(InputError, match="^" + re.escape(f"PID sample time h = {h!r}{unit}: expected a value > 0 s") + "$"):
        PID(PIDGains(kp=1.0), PIDLimits(), h)


def test_a_short_sample_time_is_accepted():
    assert PID(PIDGains(kp=1.0), PIDLimits(), 1e-6).step(1.0, 0.0) == pytest.approx(1.0)


# --- test_pid_tf_and_tuned_step ---------------------------------------------------
# The PID's transfer function against its formula evaluated pointwise, the measurement
# low-pass t_y included; and a tuned loop's step metrics against the closed loop's step
# response read off by hand (10-90 % rise, overshoot, the last exit from a 2 % band).

@pytest.mark.parametrize("g", [PIDGains(kp=1.5, ki=0.2, kd=0.8, t_f=0.1, t_y=0.5),
                               PIDGains(kp=0.7, t_y=2.0), PIDGains(kp=2.0, ki=0.5)])
def test_the_pid_transfer_function_is_its_formula(g):
    C = pid_tf(g)
    for w in (0.01, 0.3, 1.0, 7.0):
        s = 1j * w
        want = (g.kp + g.ki / s + g.kd * s / (g.t_f * s + 1)) / (g.t_y * s + 1)
        assert complex(C(s)) == pytest.approx(want, rel=1e-12)


@pytest.mark.parametrize("P, target, t_end", [
    (control.tf([1.0], [1.0, 0.1, 1.0]), LoopTarget(max_crossover=2.0, min_damping=0.4, derivative_filter=5.0), 200.0),
    # a 100 s lag crossing at 0.01 rad/s: a loop settling in minutes whose sample-delay
    # poles are fast (|p| ~ 20 /s), from which python-control's default step horizon
    # (2.3 s) never reaches the 10 % crossing
    (control.tf([1.0], [100.0, 1.0]), LoopTarget(max_crossover=0.01), 5000.0),
])
def test_a_tuned_loops_step_metrics_are_its_step_response_read_off(P, target, t_end):
    loop = tune_pid(P, target, h=0.5)
    T = control.feedback(loop.loop, 1)
    t = np.linspace(0.0, t_end, 200001)
    _, y = control.step_response(T, t)
    yf = float(y[-1])
    outside = np.flatnonzero(np.abs(y - yf) > 0.02 * abs(yf))
    settling = t[outside[-1] + 1]
    rise = t[np.argmax(y >= 0.9 * yf)] - t[np.argmax(y >= 0.1 * yf)]
    overshoot = 100.0 * (y.max() - yf) / yf
    assert loop.step["settling_time_s"] == pytest.approx(settling, rel=0.02)
    assert loop.step["rise_time_s"] == pytest.approx(rise, rel=0.02)
    assert loop.step["overshoot_pct"] == pytest.approx(overshoot, abs=0.5)
