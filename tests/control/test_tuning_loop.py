"""The PID tuner's loop (control.tuning): explanations, tuned loops' bandwidth and summaries,
the damping derivative and its filter ladder, integral and derivative choices, a given
crossover, the noise-limit fallback and fixed-derivative designs."""

from __future__ import annotations

import cmath
import dataclasses
import json
import math
import re

import control
import numpy as np
import pytest

from petrel_ctrl.control.tuning import LoopTarget, design, noise_gain, tune_pid
from petrel_ctrl.control.tuning.design import (
    PM_TOLERANCE_DEG,
    _damping_derivative,
    _design_fixed_d,
)
from petrel_ctrl.errors import TuningError


# --- test_tuning_explanations -----------------------------------------------------
# What a tuned loop or a tuning failure says about itself: the structure it took (a PID
# that kept its derivative, the PI fallback of a noise-limited target), and how many designs
# a failure checked, with no trailing decoration.

G = control.tf([1.0], [1.0, 1.0, 0.0])  # 1 / (s (s + 1))


def test_the_structure_taken_opens_the_explanation():
    pid = tune_pid(G, LoopTarget(max_crossover=0.4), h=0.1)
    assert pid.gains.kd > 0 and pid.gains.ki > 0 and pid.explanation.startswith("PID at crossover 0.4 rad/s")
    pi = tune_pid(G, LoopTarget(max_crossover=0.4, max_noise_gain=0.6), h=0.1)
    assert pi.gains.kd == 0 and pi.gains.ki > 0 and pi.explanation.startswith("PI at crossover 0.4 rad/s")


def test_a_failure_counts_the_designs_it_checked():
    P = control.tf([1.0], [1.0, 0.04, 1.0])  # a pendulum at zeta = 0.02 no PI can damp
    with pytest.raises(TuningError) as err:
        tune_pid(P, LoopTarget(structure="PI", max_crossover=0.15, min_damping=0.3), h=0.5)
    msg = str(err.value)
    assert re.search(r"; tried crossovers from 0\.15 down to 1e-4 rad/s \(\d+ feasible designs checked\)$", msg), msg


def test_a_non_minimal_transfer_function_is_reduced_and_says_so():
    """ss2tf of a plant with states the channel does not see keeps their poles cancelled by
    zeros: tune_pid reduces it, designs what it designs on the minimal form, and says so;
    a minimal plant is designed on as given."""
    G = control.tf([1.0], [1.0, 1.0, 0.0]) * control.tf([1.0], [1.0, 0.5])  # an integrating plant
    extra = control.tf([1.0, 0.3], [1.0, 0.3]) * control.tf([1.0, 0.0], [1.0, 0.0])  # a lag and an integrator cancelled
    G_big = control.tf(G * extra)
    assert len(G_big.poles()) == 5
    small, big = tune_pid(G, h=0.1, name="minimal"), tune_pid(G_big, h=0.1, name="padded")
    assert big.crossover == pytest.approx(small.crossover, rel=1e-9)
    for k in ("kp", "ki", "kd"):
        assert getattr(big.gains, k) == pytest.approx(getattr(small.gains, k), rel=1e-6)
    assert "reduced to order 3 (2 cancelling pole-zero pair(s))" in big.explanation
    assert "reduced" not in small.explanation


def test_the_explanation_states_the_phase_margin_as_checked():
    """The search accepts a PM down to PM_TOLERANCE_DEG under the target: the explanation
    says that bound, not the target, and the achieved margin meets it."""
    t = tune_pid(G, LoopTarget(max_crossover=0.4), h=0.1, name="pitch")
    bound = LoopTarget().phase_margin_deg - PM_TOLERANCE_DEG
    assert f"meeting PM >= {bound:g} deg (the 60 deg target less {PM_TOLERANCE_DEG:g} deg)" in t.explanation
    assert t.margins.phase_margin >= bound


# --- test_tuned_loop_bandwidth ----------------------------------------------------
# A tuned loop's closed-loop bandwidth is the first frequency where |T| falls 3 dB below its
# DC gain, found here on a dense grid independently of python-control.

@pytest.mark.parametrize("G, target", [
    (control.tf([1.0], [1.0, 1.0]), LoopTarget(crossover=0.5, structure="PI", phase_margin_deg=60.0)),
    (control.tf([1.0], [1.0, 1.0, 0.0]), LoopTarget(crossover=0.5)),
])
def test_the_bandwidth_is_the_minus_3_db_frequency(G, target):
    t = tune_pid(G, target, h=0.0, name="known")
    L = t.loop
    w = np.geomspace(1e-4, 1e2, 400_001)
    T = np.abs(np.asarray((L / (1 + L))(1j * w)).reshape(-1))
    T0 = abs(complex((L / (1 + L))(1e-9j)))
    k = int(np.argmax(T < T0 * 10 ** (-3 / 20)))
    assert k > 0 and math.isfinite(t.bandwidth)
    assert t.bandwidth == pytest.approx(w[k], rel=1e-4)


# --- test_tuned_loop_summary_poles ------------------------------------------------
# A tuned loop's summary lists its closed-loop poles (one of each conjugate pair), the
# slowest and the least damping, as python-control finds them for the loop closed afresh.

def test_the_summary_poles_are_the_closed_loops():
    P = control.tf([1.0], [1.0, 0.1, 1.0])  # a lightly damped pendulum
    loop = tune_pid(P, LoopTarget(max_crossover=2.0, min_damping=0.4, derivative_filter=5.0), h=0.5)
    s = loop.summary()
    poles = control.feedback(loop.loop, 1).poles()
    upper = sorted((p for p in poles if p.imag >= -1e-12), key=lambda p: (p.real, p.imag))
    assert len(s["poles"]) == len(upper) > 2
    for got, want in zip(sorted(s["poles"], key=lambda d: (d["re"], d["im"])), upper):
        assert set(got) == {"re", "im"}
        assert got["re"] == pytest.approx(want.real, abs=1e-6) and got["im"] == pytest.approx(want.imag, abs=1e-6)
    assert s["slowest_pole"] == pytest.approx(max(p.real for p in poles), abs=1e-6)
    osc = [p for p in poles if p.imag > 1e-9]
    assert s["least_damping"] == pytest.approx(min(-p.real / abs(p) for p in osc), abs=1e-6)


# --- test_tuned_loop_summary_real_poles -------------------------------------------
# A tuned loop whose closed-loop poles are all real has no least damping to report (None,
# not an error): a PI on the integrator 1 / s at PM 80 deg, crossover 1 rad/s, closes to
# s^2 + kp s + ki with kp^2 > 4 ki, two real poles.

def test_an_overdamped_loop_summary_has_no_least_damping():
    loop = tune_pid(control.tf([1.0], [1.0, 0.0]), LoopTarget(structure="PI", crossover=1.0, phase_margin_deg=80.0))
    g = loop.gains
    # |C(j)| = 1 and arg C(j) = -10 deg: kp = cos 10 deg, ki = kp tan 10 deg
    assert g.kp == pytest.approx(math.cos(math.radians(10.0)), rel=1e-9)
    assert g.ki == pytest.approx(g.kp * math.tan(math.radians(10.0)), rel=1e-9)
    roots = np.roots([1.0, g.kp, g.ki])
    assert np.all(roots.imag == 0) and g.kp**2 > 4 * g.ki
    s = loop.summary()
    assert s["least_damping"] is None
    assert s["slowest_pole"] == pytest.approx(max(roots.real), rel=1e-9)
    json.dumps(s)  # the report writes it as JSON


# --- test_tuning_damping_filter_ladder --------------------------------------------
# The damping-first PID makes its derivative filter lighter in steps (the target's corner,
# then 2x and 4x it) only as far as the damping needs: on a lightly damped pendulum sampled
# slowly the target's own corner adds too much lag and the tuner takes the next rung, and the
# design is the one a target asking for that corner gets at once.

# a pendulum at w_r = 1 rad/s, zeta = 0.05, under a 0.5 s sample: the filter corner is
# derivative_filter * w_r, so t_f = 1 / (N * rung) with rung 1, 2 or 4
P = control.tf([1.0], [1.0, 0.1, 1.0])
H = 0.5


@pytest.mark.parametrize("filter_, max_crossover, rung", [(5.0, 2.0, 2), (2.0, 4.0, 4)])
def test_the_filter_is_lightened_to_the_rung_the_damping_needs(filter_, max_crossover, rung):
    loop = tune_pid(P, LoopTarget(max_crossover=max_crossover, min_damping=0.4, derivative_filter=filter_), h=H)
    g = loop.gains
    assert g.kp > 0 and g.kd > 0
    assert g.t_f == pytest.approx(1.0 / (filter_ * rung), rel=1e-12)
    assert loop.explanation.startswith("PID with the derivative chosen first for damping, at crossover ")
    # the same corner asked for directly is found on the first rung: the same design
    direct = tune_pid(P, LoopTarget(max_crossover=max_crossover, min_damping=0.4,
                                    derivative_filter=filter_ * rung), h=H)
    assert direct.gains == g


# --- test_tuning_damping_derivative -----------------------------------------------
# The PID tuner's damping derivative on a lightly damped second-order plant (closed-form
# mode), and its failure message counting the designs it checked.

WN, ZETA = 0.5, 0.05


def _plant():
    return control.tf([WN**2], [1.0, 2 * ZETA * WN, WN**2])


def test_the_filter_corner_is_a_multiple_of_the_mode_frequency():
    out = design._damping_derivative(_plant(), 0.0, LoopTarget(derivative_filter=10.0))
    assert out is not None
    kd, t_f, zeta_plant, w_plant, zeta_damped = out
    assert w_plant == pytest.approx(WN, rel=1e-9) and zeta_plant == pytest.approx(ZETA, rel=1e-9)
    # corner 10 w_r = 5 rad/s: t_f = 0.2 s
    assert t_f == pytest.approx(1.0 / (10.0 * WN), rel=1e-12)
    assert kd > 0 and zeta_damped > ZETA


def test_the_failure_message_counts_every_design_checked(monkeypatch):
    check, calls = design._check, []

    def counting(*args, **kwargs):
        calls.append(args)
        return check(*args, **kwargs)

    monkeypatch.setattr(design, "_check", counting)
    # a closed-loop damping floor of 0.95 with an 88 deg phase margin: no PID on this plant
    # meets both, with or without the damping derivative
    with pytest.raises(TuningError) as err:
        design.tune_pid(_plant(), LoopTarget(min_damping=0.95, phase_margin_deg=88.0), h=0.1)
    m = re.search(r"\((\d+) feasible designs checked, with and without a derivative", str(err.value))
    assert m is not None, str(err.value)
    assert int(m.group(1)) == len(calls) > 80


# --- test_tuning_integral_derivative ----------------------------------------------
# Below a lightly damped resonance (1 rad/s, zeta 0.02) with the crossover held under it,
# the plant has more phase than the margin needs: the damping-first design drops kp and is
# integral plus derivative, named so in its explanation, crossing over where asked, |C G| = 1
# with C = ki / jw + kd jw / (t_f jw + 1) written out here (and the zero-order hold's
# half-sample delay).

@pytest.mark.parametrize("max_crossover", [0.3, 0.5])
def test_below_the_resonance_the_design_is_integral_plus_derivative(max_crossover):
    h = 0.1
    loop = tune_pid(control.tf([1.0], [1.0, 0.04, 1.0]), LoopTarget(max_crossover=max_crossover, min_damping=0.3), h=h)
    g = loop.gains
    assert g.kp == 0.0 and g.ki > 0 and g.kd > 0
    assert loop.explanation.startswith("I + D (kp = 0) with the derivative chosen first for damping")
    wc = loop.crossover
    assert wc == pytest.approx(max_crossover, rel=1e-9)
    jw = 1j * wc
    C = g.ki / jw + g.kd * jw / (g.t_f * jw + 1)
    L = C / (jw**2 + 0.04 * jw + 1.0) * cmath.exp(-jw * h / 2)
    assert abs(L) == pytest.approx(1.0, rel=1e-6)


# --- test_tuning_given_crossover --------------------------------------------------
# A PID tuned at a given crossover says so, and a design whose gain margin equals the
# target exactly is accepted (the margin is a closed bound: '>=').

G_TUNING_GIVEN_CROSSOVER = control.tf([1.0], [1.0, 1.0, 0.0])  # 1 / (s (s + 1))


def test_the_explanation_says_the_crossover_was_given():
    loop = tune_pid(G_TUNING_GIVEN_CROSSOVER, LoopTarget(crossover=0.3), h=0.1)
    assert loop.crossover == pytest.approx(0.3)
    assert "at crossover 0.3 rad/s (given);" in loop.explanation


def test_a_gain_margin_met_exactly_is_accepted():
    target = LoopTarget(crossover=0.5)
    first = tune_pid(G_TUNING_GIVEN_CROSSOVER, target, h=0.1)
    gm_db = first.margins.gain_margin_db
    assert 6.0 < gm_db < 60.0
    again = tune_pid(G_TUNING_GIVEN_CROSSOVER, dataclasses.replace(target, gain_margin_db=gm_db), h=0.1)
    assert again.gains == first.gains


# --- test_tuning_noise_limit_fallback ---------------------------------------------
# A PID target with a noise limit settles for its PI when the PID's derivative is what
# breaks the limit, before it filters the measurement or lowers the crossover.

G_TUNING_NOISE_LIMIT_FALLBACK = control.tf([1], [1, 1, 0])  # 1 / (s (s + 1)): an attitude-like plant
H_TUNING_NOISE_LIMIT_FALLBACK = 0.1


def _L(g, w):
    """C(jw) G_TUNING_NOISE_LIMIT_FALLBACK(jw) of a PI, written out: kp + ki / (j w) over j w (j w + 1)."""
    s = 1j * w
    return (g.kp + g.ki / s) / (s * (s + 1))


def test_the_pi_is_taken_at_the_cap_when_only_the_derivative_breaks_the_limit():
    cap = 0.4
    pid = tune_pid(G_TUNING_NOISE_LIMIT_FALLBACK, LoopTarget(max_crossover=cap), h=H_TUNING_NOISE_LIMIT_FALLBACK)
    assert pid.gains.kd > 0 and pid.crossover == pytest.approx(cap)  # unlimited: a PID at the cap
    # the PI alone at the cap is a proportional gain to the noise (kp); the PID's derivative
    # more than doubles it
    limit = 0.6
    assert noise_gain(pid.gains, cap, H_TUNING_NOISE_LIMIT_FALLBACK) > 2 * limit
    noisy = tune_pid(G_TUNING_NOISE_LIMIT_FALLBACK, LoopTarget(max_crossover=cap, max_noise_gain=limit), h=H_TUNING_NOISE_LIMIT_FALLBACK)
    g = noisy.gains
    assert g.kd == 0.0 and g.t_y == 0.0 and g.ki > 0
    assert noisy.crossover == pytest.approx(cap)
    assert noisy.noise_gain == pytest.approx(g.kp, rel=1e-12) and g.kp <= limit
    # the PI is designed at the cap: |C G_TUNING_NOISE_LIMIT_FALLBACK| = 1 there, and 60 deg of phase margin with the
    # ZOH's half-sample delay
    L = _L(g, cap)
    assert abs(L) == pytest.approx(1.0, rel=1e-9)
    pm = 180.0 + math.degrees(cmath.phase(L * cmath.exp(-1j * cap * H_TUNING_NOISE_LIMIT_FALLBACK / 2)))
    assert pm == pytest.approx(60.0, abs=1e-6)


@pytest.mark.parametrize("structure", ["PD", "P"])
@pytest.mark.parametrize("limit", [0.3, 0.5, 1.0])
def test_a_target_without_an_integral_never_falls_back_to_one(structure, limit):
    loop = tune_pid(G_TUNING_NOISE_LIMIT_FALLBACK, LoopTarget(max_crossover=1.0, structure=structure, max_noise_gain=limit), h=H_TUNING_NOISE_LIMIT_FALLBACK)
    g = loop.gains
    assert g.ki == 0.0 and (structure == "PD" or g.kd == 0.0)
    assert noise_gain(g, loop.crossover, H_TUNING_NOISE_LIMIT_FALLBACK) <= limit


# --- test_tuning_fixed_derivative_designs -----------------------------------------
# The tuner's designs around a derivative chosen first (for damping), against the crossover
# conditions written out: C(jw) = kp + ki / (jw) + kd jw / (t_f jw + 1) with |C G| = 1 at the
# crossover, and arg C G = -180 + PM where kp and ki are both free; a PI target never gets a
# derivative; a damping-first PID says how it met the margin.

def _C(g, w):
    s = 1j * w
    return g.kp + g.ki / s + g.kd * s / (g.t_f * s + 1)


def test_kp_and_ki_meet_magnitude_and_phase_at_the_crossover():
    Gd, wc, kd, t_f = 0.5 * cmath.exp(-1j * math.radians(100.0)), 1.0, 0.2, 0.05  # 20 deg of lag to add
    (g,) = _design_fixed_d(Gd, wc, LoopTarget(phase_margin_deg=60.0), kd, t_f)
    assert g.kp > 0 and g.ki > 0 and (g.kd, g.t_f) == (kd, t_f)
    L = _C(g, wc) * Gd
    assert abs(L) == pytest.approx(1.0, rel=1e-12)
    assert math.degrees(cmath.phase(L)) == pytest.approx(-120.0, abs=1e-9)


def test_without_room_for_kp_the_integral_alone_meets_the_magnitude():
    # the plant has more phase than 60 deg of margin needs: kp would be negative
    Gd, wc, kd, t_f = 2.0 * cmath.exp(-0.5j), 1.0, 1.0, 0.05
    designs = _design_fixed_d(Gd, wc, LoopTarget(phase_margin_deg=60.0), kd, t_f)
    assert len(designs) == 2
    for g in designs:
        assert g.kp == 0.0 and g.ki > 0 and (g.kd, g.t_f) == (kd, t_f)
        assert abs(_C(g, wc) * Gd) == pytest.approx(1.0, rel=1e-12)


def test_a_tangent_magnitude_circle_gives_the_double_root():
    # D(j1) = 1j / (1 + 1j) = 0.5 + 0.5j exactly and |G| = 2: |ki / j + D| = 1/2 touches once
    Gd = 2.0 * cmath.exp(-0.3j)
    designs = _design_fixed_d(Gd, 1.0, LoopTarget(phase_margin_deg=60.0), 1.0, 1.0)
    assert [g.ki for g in designs] == [pytest.approx(0.5, abs=1e-12)] * 2
    assert all(g.kp == 0.0 for g in designs)


def test_a_pi_target_never_gets_a_derivative():
    P = control.tf([1.0], [1.0, 0.04, 1.0])  # a pendulum at zeta = 0.02: PI cannot damp it
    with pytest.raises(TuningError, match="no PI controller"):
        tune_pid(P, LoopTarget(structure="PI", max_crossover=0.15, min_damping=0.3), h=0.5)


def test_a_damping_first_pid_meets_the_margin_with_kp_and_ki():
    P = control.tf([1.0], [1.0, 0.04, 1.0])
    h = 0.1
    loop = tune_pid(P, LoopTarget(max_crossover=2.0, min_damping=0.3), h=h)
    g = loop.gains
    assert g.kp > 0 and g.kd > 0 and "derivative chosen first for damping" in loop.explanation
    assert "then kp and ki meet PM at the crossover" in loop.explanation
    wc = loop.crossover
    Gjw = 1.0 / ((1j * wc) ** 2 + 0.04j * wc + 1.0)
    L = _C(g, wc) * Gjw * cmath.exp(-1j * wc * h / 2)  # the ZOH's half-sample delay
    assert abs(L) == pytest.approx(1.0, rel=1e-9)
    assert 180.0 + math.degrees(cmath.phase(L)) == pytest.approx(60.0, abs=1e-6)


# --- test_damping_derivative_search -----------------------------------------------
# The damping derivative (rate feedback chosen first to damp the plant's least-damped
# mode) against an independent search: the inner loop 1 + kd s / (t_f s + 1) G(s) e^(-s h/2)
# (the half-sample delay as a 3rd-order Pade, as the tuner's docstring states), scanned over
# 500 gains from 1e-4 to 1e3 times 1 / (w_r |G(j w_r)|) with the gain margin kept; the
# tuner's kd gives the damping that scan finds best (to the grids' resolution), below
# that nominal gain when a long sample leaves room only there, and it damps the
# least-damped of several oscillatory modes, the slower or the faster.  Where the best gain lies near the gain-margin
# bound (a short sample, a fast derivative filter: above half the bound, so a margin check
# 6 dB too strict would miss it), the tuner finds it there.

def _mode(w, z):
    """A unit-gain second-order mode at w [rad/s] with damping ratio z."""
    return control.tf([w * w], [1.0, 2.0 * z * w, w * w])


def _zeta(poles, h):
    w_max = math.pi / h if h > 0 else math.inf
    osc = [p for p in poles if p.imag > 1e-9 and abs(p) < w_max]
    return min((-p.real / abs(p) for p in osc), default=1.0)


def _scan(Gs, h, t_f, w_r, gain_margin_db, lo=1e-4, hi=1e3, n=500):
    """Over n gains from lo to hi times k0 = 1 / (w_r |G(j w_r)|), up to the first that
    loses the gain margin: (best damping, its kd, the last kd that keeps the margin, k0)."""
    s = control.tf("s")
    base = control.tf(s / (t_f * s + 1) * Gs * control.tf(*control.pade(h / 2, 3)))
    k0 = 1.0 / (w_r * abs(Gs(1j * w_r)))
    k_gm = 10 ** (gain_margin_db / 20)
    best, kd_best, kd_last = -math.inf, None, None
    for kd in k0 * np.geomspace(lo, hi, n):
        if not np.all(control.feedback(kd * k_gm * base, 1).poles().real < 0):
            break
        kd_last = kd
        z = _zeta(control.feedback(kd * base, 1).poles(), h)
        if z > best:
            best, kd_best = z, kd
    return best, kd_best, kd_last, k0


@pytest.mark.parametrize("zeta, h", [(0.05, 2.0), (0.1, 2.0)])
def test_the_derivative_gives_the_best_damping_an_independent_scan_finds(zeta, h):
    Gs = control.tf([1.0], [1.0, 2 * zeta, 1.0])
    target = LoopTarget(derivative_filter=2.0)
    kd, t_f, zeta_r, w_r, zeta_in = _damping_derivative(Gs, h, target)
    assert w_r == pytest.approx(1.0) and zeta_r == pytest.approx(zeta)
    assert t_f == pytest.approx(1.0 / (2.0 * w_r))
    best, _, _, k0 = _scan(Gs, h, t_f, w_r, target.gain_margin_db)
    assert zeta_r < zeta_in
    # the two grids differ: each finds the other's best to a tenth of the improvement
    assert zeta_in == pytest.approx(best, abs=0.1 * (best - zeta_r) + 1e-4)
    assert kd < k0  # the 2 s sample's delay leaves room only under the nominal gain


def test_of_two_oscillatory_modes_the_least_damped_is_damped():
    # 1 rad/s at zeta 0.02 and 3 rad/s at zeta 0.2 (the static gain 1)
    Gs = control.tf([9.0], np.polymul([1.0, 0.04, 1.0], [1.0, 1.2, 9.0]))
    kd, t_f, zeta_r, w_r, zeta_in = _damping_derivative(Gs, 0.1, LoopTarget(derivative_filter=10.0))
    assert w_r == pytest.approx(1.0) and zeta_r == pytest.approx(0.02)
    assert t_f == pytest.approx(1.0 / (10.0 * w_r)) and zeta_in > 0.02 and kd > 0


def test_the_least_damped_mode_is_damped_when_it_is_the_faster():
    # 1 rad/s at zeta 0.05 beside 0.1 rad/s at zeta 0.3 (a slow mode with the smaller |Re p|
    # and |p|: the least damped is not the slowest, nor the one of least |Re p| |p|)
    Gs = _mode(1.0, 0.05) + _mode(0.1, 0.3)
    kd, t_f, zeta_r, w_r, zeta_in = _damping_derivative(Gs, 0.5, LoopTarget(derivative_filter=10.0))
    assert w_r == pytest.approx(1.0) and zeta_r == pytest.approx(0.05)
    assert t_f == pytest.approx(0.1) and zeta_in > 0.05 and kd > 0


def test_no_derivative_when_none_damps_the_mode_more():
    # 1 rad/s at zeta 0.05 in series with 0.1 rad/s at zeta 0.3, a 0.5 s sample: the
    # independent scan finds no gain (with the margin kept) that damps the 1 rad/s mode past
    # its own 0.05, so the tuner proposes none
    Gs = _mode(1.0, 0.05) * _mode(0.1, 0.3)
    target = LoopTarget(derivative_filter=10.0)
    best, _, _, _ = _scan(Gs, 0.5, 1.0 / (10.0 * 1.0), 1.0, target.gain_margin_db, n=150)
    assert best <= 0.05
    assert _damping_derivative(Gs, 0.5, target) is None


@pytest.mark.parametrize("zeta", [0.02, 0.05])
def test_the_derivative_reaches_the_gain_margin_bound(zeta):
    Gs = control.tf([1.0], [1.0, 2 * zeta, 1.0])
    h, target = 1.0, LoopTarget(derivative_filter=10.0)
    kd, t_f, zeta_r, w_r, zeta_in = _damping_derivative(Gs, h, target)
    best, kd_best, kd_last, _ = _scan(Gs, h, t_f, w_r, target.gain_margin_db, 1e-3, 1e2, 1000)
    # the scan's best is past half the bound (0.71 and 0.68 of it) ...
    assert kd_best > 0.6 * kd_last
    # ... and the tuner's kd (8 % steps) is within one of its steps of it, with the damping
    # the scan finds to a twentieth of the improvement
    assert kd_best / 1.09 < kd < kd_best * 1.09 and kd <= kd_last
    assert zeta_in == pytest.approx(best, abs=0.05 * (best - zeta_r))
