"""The crossover-exact PID design (control.tuning.design): at a given or known phase, scale
invariance, P and PD corners, integrating and resonant plants, the noise gain, and messages."""

from __future__ import annotations

import cmath
import dataclasses
import math
import re

import control
import numpy as np
import pytest
import scipy.integrate

from petrel_ctrl.control.pid import PIDGains
from petrel_ctrl.control.tuning import LoopTarget, noise_gain, tune_pid
from petrel_ctrl.control.tuning.design import _damping_derivative, _design
from petrel_ctrl.control.tuning.loop import pid_tf
from petrel_ctrl.errors import InputError, ParameterError


# --- test_pid_design_at_crossover -------------------------------------------------
# The PID design at one crossover: which structure a needed controller phase takes, and
# |C G| = 1 with arg C G = -180 deg + PM, checked from the gains' own transfer function.

WC = 0.4  # rad/s


def _plant_for(controller_phase_deg: float, pm_deg: float = 60.0, gain: float = 0.5) -> complex:
    """G(j wc) that needs the controller phase given (phi = -180 + PM - arg G)."""
    return gain * cmath.exp(1j * math.radians(-180.0 + pm_deg - controller_phase_deg))


def _C(g, w):
    """The controller's frequency response from its gains, written out: kp + ki/s + kd s/(t_f s + 1)."""
    s = 1j * w
    return g.kp + g.ki / s + g.kd * s / (g.t_f * s + 1)


@pytest.mark.parametrize("phi_deg", [-10.0, -5.0, 0.0, 5.0, 40.0])
def test_a_pid_where_the_phase_needs_it_has_its_integral_zero_at_wc_over_a(phi_deg):
    # with a = 5 the PI branch takes phases below -atan(1/5) = -11.3 deg; above, a PID
    target = LoopTarget(structure="PID", integral_ratio=5.0)
    G = _plant_for(phi_deg)
    g = _design(G, WC, target)
    assert g is not None
    assert g.kd > 0 and g.ki == pytest.approx(g.kp * WC / 5.0, rel=1e-12)
    L = _C(g, WC) * G
    assert abs(L) == pytest.approx(1.0, abs=1e-6)
    assert math.degrees(cmath.phase(L)) == pytest.approx(-120.0, abs=1e-4)


@pytest.mark.parametrize("phi_deg", [-12.0, -30.0, -80.0])
def test_below_minus_atan_one_over_a_it_is_a_pi(phi_deg):
    target = LoopTarget(structure="PID", integral_ratio=5.0)
    G = _plant_for(phi_deg)
    g = _design(G, WC, target)
    assert g is not None and g.kd == 0.0 and g.kp > 0
    # PI phase -atan(ki / (kp wc)) = phi
    assert -math.degrees(math.atan(g.ki / (g.kp * WC))) == pytest.approx(phi_deg, abs=1e-9)
    L = _C(g, WC) * G
    assert abs(L) == pytest.approx(1.0, abs=1e-9)
    assert math.degrees(cmath.phase(L)) == pytest.approx(-120.0, abs=1e-6)


@pytest.mark.parametrize("pm_deg, n_filter", [(45.0, 10.0), (60.0, 10.0), (60.0, 5.0), (70.0, 20.0)])
def test_every_needed_phase_the_pid_branch_takes_gets_a_pid(pm_deg, n_filter):
    # from -atan(1/a) up to 35 deg of lead (a filtered derivative's lead is bounded) a PID
    # meets the crossover; fsolve started next to the
    # root used to flag "not making good progress" at some phases (-4.3 deg at PM 60, N 10)
    # and the design was refused
    target = LoopTarget(structure="PID", integral_ratio=5.0, derivative_filter=n_filter, phase_margin_deg=pm_deg)
    lo = -math.degrees(math.atan(1 / 5.0))
    for phi_deg in np.linspace(lo + 1e-6, 35.0, 400):
        G = _plant_for(phi_deg, pm_deg)
        g = _design(G, WC, target)
        assert g is not None, phi_deg
        L = _C(g, WC) * G
        assert abs(L) == pytest.approx(1.0, abs=1e-6)
        assert math.degrees(cmath.phase(L)) == pytest.approx(-180.0 + pm_deg, abs=1e-4)


# --- test_design_known_phase ------------------------------------------------------
# The crossover-exact design on plant responses whose phase is known exactly: where the
# plant already has the margin's phase a PD is a pure proportional gain 1 / |G| (kd = 0 is a
# design, not a refusal); with a lead to supply, the PD meets |C G| = 1 and the margin's phase
# at the crossover, checked against the filtered derivative written out; and a tuned loop's
# explanation states the half-sample delay it designed for.  A filtered PD's lead is
# bounded: beyond asin(N / (N + 2)) there is no design.

def _exact_phase_response(magnitude, phase_margin_deg):
    """G(j wc) with arg exactly -180 + PM in doubles (checked), and |G| = magnitude."""
    a = math.radians(-180.0 + phase_margin_deg)
    Gd = magnitude * complex(math.cos(a), math.sin(a))
    assert cmath.phase(Gd) == a
    return Gd


@pytest.mark.parametrize("pm", [25, 45, 60])
def test_a_pd_where_the_plant_has_the_margins_phase_is_a_pure_gain(pm):
    Gd = _exact_phase_response(0.5, pm)
    g = _design(Gd, 2.0, LoopTarget(structure="PD", phase_margin_deg=pm))
    assert g is not None
    assert g.kp == pytest.approx(2.0, rel=1e-12)
    assert g.kd == 0.0 and g.ki == 0.0


@pytest.mark.parametrize("lead_deg", [10.0, 30.0, 50.0])
def test_a_pd_supplies_the_lead_the_margin_needs(lead_deg):
    wc, pm, N = 1.5, 50.0, 8.0
    a = math.radians(-180.0 + pm - lead_deg)
    Gd = 0.25 * complex(math.cos(a), math.sin(a))
    g = _design(Gd, wc, LoopTarget(structure="PD", phase_margin_deg=pm, derivative_filter=N))
    assert g is not None and g.kd > 0 and g.ki == 0.0
    assert g.t_f == pytest.approx(g.kd / g.kp / N, rel=1e-9)
    s = 1j * wc
    L = (g.kp + g.kd * s / (g.t_f * s + 1)) * Gd
    assert abs(L) == pytest.approx(1.0, abs=1e-6)
    assert math.degrees(cmath.phase(L)) == pytest.approx(-180.0 + pm, abs=1e-4)


def test_no_pd_supplies_more_lead_than_its_filtered_derivative_has():
    # kp (1 + Td s / (Td/N s + 1)) is a lead of ratio N + 1: at most asin(N / (N + 2)) of
    # phase, 53.13 deg for N = 8
    N = 8.0
    max_lead = math.degrees(math.asin(N / (N + 2)))
    a = math.radians(-180.0 + 50.0 - (max_lead + 2.0))
    Gd = 0.25 * complex(math.cos(a), math.sin(a))
    assert _design(Gd, 1.5, LoopTarget(structure="PD", phase_margin_deg=50.0, derivative_filter=N)) is None


def test_the_explanation_states_the_half_sample_delay():
    loop = tune_pid(control.tf([1.0], [1.0, 1.0]), LoopTarget(structure="PI"), h=0.5)
    assert "incl. the ZOH delay h/2 = 0.25 s" in loop.explanation


# --- test_pid_design_gain_scaling -------------------------------------------------
# The exact-crossover PID design is invariant to the plant's scale: a plant k times
# larger at the crossover gets the gains divided by k (the same filter time), for k from
# 1e-6 to 1e6, and each design meets |C G| = 1 at the phase the margin needs, checked by
# evaluating the controller's own transfer function at j wc.

# plant phases at the crossover for which the PID branch (phase lead up to 80 deg, and
# the lag of the integral) is needed at PM 60 deg: controller phases -5 to +40 deg (the
# filtered derivative, N = 10, leads by at most 55 deg)
PLANT_PHASES_DEG = [-115.0, -130.0, -150.0, -160.0]


@pytest.mark.parametrize("wc", [0.05, 0.6, 4.0])
@pytest.mark.parametrize("plant_phase_deg", PLANT_PHASES_DEG)
def test_gains_scale_inversely_with_the_plant(wc, plant_phase_deg):
    target = LoopTarget()
    Gd = cmath.rect(1.0, math.radians(plant_phase_deg))
    g1 = _design(Gd, wc, target)
    assert g1 is not None and g1.kd > 0
    for k in 10.0 ** np.arange(-6, 7, 2):
        g = _design(k * Gd, wc, target)
        assert g is not None, f"no design for the plant scaled by {k:g}"
        np.testing.assert_allclose([g.kp * k, g.ki * k, g.kd * k], [g1.kp, g1.ki, g1.kd], rtol=1e-9)
        assert g.t_f == pytest.approx(g1.t_f, rel=1e-9)
        L = complex(pid_tf(g)(1j * wc)) * k * Gd
        assert abs(L) == pytest.approx(1.0, rel=1e-6)
        assert math.degrees(cmath.phase(L)) == pytest.approx(-180.0 + target.phase_margin_deg, abs=1e-4)


# --- test_design_p_and_continuous_noise -------------------------------------------
# Two corners of the crossover-exact search: a P controller is refused where the plant's
# phase is more than 5 deg from the margin's (a P adds no phase), and a continuous (h = 0)
# design under a noise limit takes the measurement low-pass it needs, its noise gain checked
# by an independent quadrature of the filtered PD's |C(j w)|^2 over the band the tuner
# states (wc / 10 to 1e3 wc).

@pytest.mark.parametrize("off_deg, is_p", [(4.0, True), (-4.0, True), (6.0, False), (-6.0, False)])
def test_a_p_needs_the_plant_within_5_deg_of_the_margins_phase(off_deg, is_p):
    a = math.radians(-180.0 + 60.0 + off_deg)
    Gd = 0.5 * complex(math.cos(a), math.sin(a))
    g = _design(Gd, 1.0, LoopTarget(structure="P"))
    if is_p:
        assert g is not None and g.kp == pytest.approx(2.0, rel=1e-12) and g.ki == g.kd == 0.0
    else:
        assert g is None


def test_a_continuous_noise_limited_pid_takes_the_low_pass_it_needs():
    G = control.tf([1.0], [1.0, 1.0, 0.0])
    free = tune_pid(G, LoopTarget(max_crossover=2.0), h=0.0)
    loop = tune_pid(G, LoopTarget(max_crossover=2.0, max_noise_gain=2.0), h=0.0)
    g, wc = loop.gains, loop.crossover
    assert g.t_y > 0 and free.gains.t_y == 0.0

    def c2(w):
        s = 1j * w
        return abs((g.kp + g.kd * s / (g.t_f * s + 1)) / (g.t_y * s + 1)) ** 2

    w_hi = 1e3 * wc
    # the band split at the corners, where |C|^2 turns
    pts = sorted({wc / 10, 1 / g.t_f, 1 / g.t_y, 10 / g.t_y, w_hi})
    total = sum(scipy.integrate.quad(c2, lo, hi, limit=200)[0] for lo, hi in zip(pts[:-1], pts[1:]))
    rms = math.sqrt(total / w_hi)
    assert rms == pytest.approx(loop.noise_gain, rel=1e-3)
    assert rms <= 2.0
    assert free.noise_gain > 2.0  # the unfiltered design breaks the limit


# --- test_noise_gain_continuous ---------------------------------------------------
# The continuous-time noise gain (h = 0): the RMS of |C(jw)| over [wc / 10, 1e3 wc] with the
# integral left out, against its closed form for P and PD controllers: with no low-pass,
# |C(jw)|^2 = (kp^2 + (kp t_f + kd)^2 w^2) / (1 + t_f^2 w^2), whose mean integrates with an
# arctangent (to 1e-6: a coarse quadrature grid misses that).

def _closed_form(kp, kd, t_f, wc):
    a, b, c = kp**2, (kp * t_f + kd) ** 2, t_f**2
    w1, w2 = wc / 10, 1e3 * wc
    integral = (b / c) * (w2 - w1) + (a - b / c) / math.sqrt(c) * (math.atan(math.sqrt(c) * w2)
                                                                   - math.atan(math.sqrt(c) * w1))
    return math.sqrt(integral / w2)


@pytest.mark.parametrize("kp, kd, t_f, wc", [(1.0, 0.5, 0.05, 1.0), (1.0, 2.0, 0.5, 1.0), (0.5, 1.0, 0.02, 2.0)])
def test_the_continuous_noise_gain_is_the_closed_form(kp, kd, t_f, wc):
    g = PIDGains(kp=kp, ki=0.3, kd=kd, t_f=t_f)  # ki is left out: it cannot change the answer
    assert noise_gain(g, wc, 0.0) == pytest.approx(_closed_form(kp, kd, t_f, wc), rel=1e-6)


def test_a_proportional_gain_passes_noise_at_its_own_gain():
    wc = 0.5
    # |C| = kp everywhere: sqrt(kp^2 (w_hi - wc / 10) / w_hi), the trapezoid exact on a constant
    assert noise_gain(PIDGains(kp=3.0, ki=0.7), wc, 0.0) == pytest.approx(3.0 * math.sqrt(1.0 - 1e-4), rel=1e-12)


# --- test_tuning_pd_design --------------------------------------------------------
# The crossover design of a PD (tuning.design._design): it exists only where the plant
# needs phase lead at the crossover.  Where the margin asks for lag (the plant has more phase
# than it needs), a PD would need a negative derivative gain, and there is no design; where it
# asks for lead, |C G| = 1 and arg C G = -180 + PM at the crossover, C evaluated here from
# its own formula kp + kd jw / (t_f jw + 1).

@pytest.mark.parametrize("plant_phase_deg", [-100.0, -90.0, -60.0])
def test_no_pd_where_the_margin_asks_for_lag(plant_phase_deg):
    # PM 60: the controller must give -120 - plant phase = -20, -30, -60 deg (a lag)
    Gd = 2.0 * cmath.exp(1j * math.radians(plant_phase_deg))
    assert _design(Gd, 1.0, LoopTarget(structure="PD")) is None


@pytest.mark.parametrize("plant_phase_deg, wc", [(-150.0, 1.0), (-170.0, 0.3)])
def test_a_pd_where_lead_is_needed_meets_the_margin(plant_phase_deg, wc):
    Gd = 2.0 * cmath.exp(1j * math.radians(plant_phase_deg))
    g = _design(Gd, wc, LoopTarget(structure="PD", derivative_filter=10.0))
    assert g is not None and g.kp > 0 and g.kd > 0 and g.ki == 0.0
    assert g.t_f == pytest.approx(g.kd / g.kp / 10.0, rel=1e-12)
    jw = 1j * wc
    L = (g.kp + g.kd * jw / (g.t_f * jw + 1)) * Gd
    assert abs(L) == pytest.approx(1.0, rel=1e-6)
    assert math.degrees(cmath.phase(L)) == pytest.approx(-120.0, abs=1e-4)


# --- test_integrating_resonant_plant ----------------------------------------------
# An integrating plant with a lightly damped mode, G = (s + 0.2) / (s (s^2 + 0.1 s + 1)):
# rate feedback leaves the integrator where it is (the derivative's s cancels its 1/s) and
# damps the mode, so the tuner's damping derivative exists, and the PID built around it is
# checked on the loop written out as polynomials: closed-loop roots, their damping and the
# phase margin from a dense scan of L(j w), none of it through python-control.  With two
# integrators the second must move: rate feedback that leaves it in the right half-plane is
# no damping design.

OSC = [1.0, 0.1, 1.0]  # the lightly damped mode, s^2 + 0.1 s + 1
NUM = np.array([1.0, 0.2])
DEN = np.polymul([1.0, 0.0], OSC)


def _plant():
    return control.tf(NUM, DEN)


def _least_damping(roots):
    osc = [p for p in roots if p.imag > 1e-9]
    return min((-p.real / abs(p) for p in osc), default=1.0)


def test_rate_feedback_damps_the_mode_and_leaves_the_integrator():
    target = LoopTarget()
    kd, t_f, zeta_r, w_r, zeta_in = _damping_derivative(_plant(), 0.0, target)
    assert w_r == pytest.approx(1.0) and zeta_r == pytest.approx(0.05)
    # 1 + kd s / (t_f s + 1) G = 0  <=>  s [(t_f s + 1)(s^2 + 0.1 s + 1) + kd (s + 0.2)] = 0
    inner = np.polyadd(np.polymul([t_f, 1.0], OSC), kd * NUM)
    roots = np.roots(inner)
    assert np.all(roots.real < 0)
    assert zeta_in == pytest.approx(_least_damping(roots), abs=1e-9)
    assert zeta_in > 5 * zeta_r
    k_gm = 10 ** (target.gain_margin_db / 20)  # stable with the gain margin's extra gain too
    assert np.all(np.roots(np.polyadd(np.polymul([t_f, 1.0], OSC), k_gm * kd * NUM)).real < 0)


def test_the_pid_around_it_meets_the_target_on_the_written_out_loop():
    target = LoopTarget(phase_margin_deg=60.0, min_damping=0.25)
    loop = tune_pid(_plant(), target)
    assert loop.explanation.startswith("PID with the derivative chosen first for damping")
    g = loop.gains
    # C = [kp s (t_f s + 1) + ki (t_f s + 1) + kd s^2] / [s (t_f s + 1)]
    c_num = np.polyadd(np.polyadd(g.kp * np.polymul([1.0, 0.0], [g.t_f, 1.0]), g.ki * np.array([g.t_f, 1.0])),
                       [g.kd, 0.0, 0.0])
    c_den = np.polymul([1.0, 0.0], [g.t_f, 1.0])
    char = np.polyadd(np.polymul(c_den, DEN), np.polymul(c_num, NUM))
    roots = np.roots(char)
    assert np.all(roots.real < 0)
    assert _least_damping(roots) >= 0.25 - 1e-9
    w = np.geomspace(1e-3, 1e3, 200001)
    s = 1j * w
    L = np.polyval(c_num, s) * np.polyval(NUM, s) / (np.polyval(c_den, s) * np.polyval(DEN, s))
    i = np.flatnonzero(np.diff(np.sign(np.abs(L) - 1.0)))
    assert len(i) >= 1
    pm = min(180.0 + math.degrees(np.angle(L[k])) for k in i)
    assert pm >= 60.0 - 1.0


def test_a_second_integrator_must_move_under_rate_feedback():
    """Two integrators: the derivative's s cancels one, the other stays in the inner loop
    1 + kd s / (t_f s + 1) G, whose roots are then 0 and those of
    p(s) = (t_f s + 1) s (s^2 + 0.1 s + 1) + kd N(s).  With N = (s + 0.2)^2 rate feedback
    moves the second integrator's root into the left half-plane and damps the mode; with
    N = (s + 0.2)(s - 0.05), p(0) = -0.01 kd < 0 < p(+inf): a real root in the right
    half-plane for every kd > 0, so there is no damping derivative to propose."""
    target = LoopTarget()
    den = np.polymul([1.0, 0.0], DEN)  # s^2 (s^2 + 0.1 s + 1)
    num = np.polymul([1.0, 0.2], [1.0, 0.2])
    kd, t_f, zeta_r, w_r, zeta_in = _damping_derivative(control.tf(num, den), 0.0, target)
    assert w_r == pytest.approx(1.0) and zeta_r == pytest.approx(0.05)
    roots = np.roots(np.polyadd(np.polymul([t_f, 1.0], DEN), kd * num))
    assert np.all(roots.real < 0)
    assert zeta_in == pytest.approx(_least_damping(roots), abs=1e-9) and zeta_in > zeta_r
    nmp = np.polymul([1.0, 0.2], [1.0, -0.05])
    for h in (0.0, 0.5):
        assert _damping_derivative(control.tf(nmp, den), h, target) is None


# --- test_inertia_and_noise_gain_messages -----------------------------------------
# Two messages read whole: each own inertia J_h, J_w, J_p, J_r out of range is named
# under the [inertia] table it is read from (not [mass], whose dataclass holds it), and a
# loop target's noise-gain ceiling that is not positive says what it got and what it takes.

@pytest.mark.parametrize("key", ["J_h", "J_w", "J_p", "J_r"])
def test_an_own_inertia_is_named_under_the_inertia_table(r1, key):
    expected = f"inertia.{key} = (-1.0, 1.0, 1.0) kg m^2: expected each value in (0, 100000] kg m^2"
    with pytest.raises(ParameterError, match="^" + re.escape(expected) + "$"):
        dataclasses.replace(r1.mass, **{key: (-1.0, 1.0, 1.0)})


@pytest.mark.parametrize("value", [0.0, -2.0, math.nan])
def test_a_noise_gain_ceiling_that_is_not_positive_is_refused_by_name(value):
    with pytest.raises(InputError, match="^" + re.escape(f"max_noise_gain = {value}: expected > 0 or None") + "$"):
        LoopTarget(max_noise_gain=value)
