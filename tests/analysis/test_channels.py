"""The design channels (analysis.channels): SISO channels and their names, pole-zero
cancellation, batched frequency responses, classical, delay and disk margins against closed
forms and python-control, and the arguments each function refuses."""

from __future__ import annotations

import math
import re

import control
import numpy as np
import pytest

from petrel_ctrl import analysis as an
from petrel_ctrl import trim
from petrel_ctrl.analysis.channels import (
    _cancel,
    batched_response,
    disk_margin_curve,
    frequency_response,
    margins,
    siso,
)
from petrel_ctrl.errors import InputError
from petrel_ctrl.linearization import linearize


# --- test_channel_functions_arguments ---------------------------------------------
# frequency_response, margins and disk_margin_curve take SISO loops and finite frequencies
# >= 0; anything else is a named error (a MIMO model's responses were returned flattened, a
# NaN frequency passed on as a NaN response, a pole on the grid was a LinAlgError).

MIMO = control.ss(-np.eye(2), np.eye(2), np.eye(2), np.zeros((2, 2)))
L = control.tf([1.0], [1.0, 1.0, 0.0])  # an integrator and a lag


@pytest.mark.parametrize("call, what", [
    (lambda: frequency_response(MIMO, [1.0]), "frequency_response"),
    (lambda: margins(MIMO), "margins"),
    (lambda: disk_margin_curve(MIMO, np.array([1.0])), "disk_margin_curve"),
    (lambda: margins(control.ss(-np.eye(2), np.ones((2, 1)), np.eye(2), np.zeros((2, 1)))), "margins"),
])
def test_a_system_that_is_not_siso_is_named(call, what):
    with pytest.raises(InputError, match=f"^{what}: the system has [12] inputs and 2 outputs; expected a "
                                         "single-input single-output loop$"):
        call()


@pytest.mark.parametrize("omega, shown", [
    ([-1.0, 1.0], "[-1.  1.]"),
    ([math.nan], "[nan]"),
    ([1.0, math.inf], "[ 1. inf]"),
    (np.ones((2, 2)), "[[1. 1.]\n [1. 1.]]"),
    ("fast", "['fast']"),
    ("1.5", "['1.5']"),  # not read as a number
    ([True, False], "[ True False]"),
    ([1j], "[0.+1.j]"),
    ([None], "[None]"),
    ([[1.0], [1.0, 2.0]], "[[1.0], [1.0, 2.0]]"),  # ragged: shown as given
])
@pytest.mark.parametrize("fn", [frequency_response, disk_margin_curve])
def test_frequencies_must_be_finite_and_not_negative(fn, omega, shown):
    with pytest.raises(InputError, match="^" + re.escape(f"{fn.__name__}: omega = {shown}; expected a frequency "
                                                         "or a 1-D array of finite frequencies >= 0 [rad/s]")):
        fn(L, omega)


@pytest.mark.parametrize("fn", [frequency_response, disk_margin_curve])
def test_integer_frequencies_are_frequencies(fn):
    np.testing.assert_array_equal(fn(L, [1, 2]), fn(L, np.array([1.0, 2.0])))
    np.testing.assert_array_equal(fn(L, 3), fn(L, np.array([3.0])))


def test_a_pole_on_the_grid_is_named_and_the_grid_beside_it_is_not():
    with pytest.raises(InputError, match="^disk_margin_curve: the loop has a pole on the frequency grid"):
        disk_margin_curve(L, np.array([0.0, 1.0]))
    # at 1 rad/s: L = 1 / (j (1 + j)) = (-1 - j) / 2, alpha = 2 |1 + L| / |1 - L|
    Lw = 1.0 / (1j * (1j + 1.0))
    assert disk_margin_curve(L, np.array([1.0]))[0] == pytest.approx(2 * abs(1 + Lw) / abs(1 - Lw), rel=1e-12)
    # zero itself is a frequency a loop without an integrator is evaluated at
    assert frequency_response(control.tf([2.0], [1.0, 1.0]), [0.0])[0] == pytest.approx(2.0)


# --- test_channel_sets ------------------------------------------------------------
# Which design channels a trim point gets: cruise ones when the propeller turns, glide ones
# otherwise (or as asked), an integrating channel without a DC gain, a bad mode refused.

CRUISE = ["delta_h -> theta", "delta_h -> z", "delta_v -> r", "delta_v -> psi", "n -> u"]
GLIDE = ["lp -> theta", "m0 -> path_angle", "m0 -> depth_rate", "gamma_r -> r", "gamma_r -> psi"]


@pytest.fixture(scope="module")
def points(r1):
    return trim.trim_cruise(r1, speed=1.2), trim.trim_glide(r1, math.radians(-30), speed=0.4)


def test_the_propeller_decides_the_default_set(points):
    cruise, glide = points
    assert [c.name for c in an.channels(cruise)] == CRUISE
    assert [c.name for c in an.channels(glide)] == GLIDE
    assert [c.name for c in an.channels(glide, "glide")] == GLIDE
    # a glide set asked for at a cruise point (n has a channel only in cruise)
    assert [c.name for c in an.channels(cruise, "glide")] == GLIDE


def test_heading_and_depth_channels_integrate(points):
    cruise, _ = points
    for c in an.channels(cruise):
        integrates = c.output in ("psi", "z")
        assert (c.dc_gain is None) == integrates, c.name
        assert np.any(np.abs(c.poles) < 1e-7) == integrates, c.name
        if not integrates:
            assert c.dc_gain == pytest.approx(float(np.real(c.tf(0))), rel=1e-12)


def test_a_mode_that_is_not_a_channel_set_is_refused(points):
    with pytest.raises(InputError) as err:
        an.channels(points[0], "hover")
    assert str(err.value) == "mode = 'hover'; expected one of ['cruise', 'glide']"


# --- test_siso_names --------------------------------------------------------------
# A design channel's transfer function is named after its input and output, and carries
# them as its signal names, so that an interconnection of channels connects by name.

@pytest.mark.parametrize("inp, out", [("delta_h", "theta"), ("n", "u"), ("delta_v", "psi")])
def test_the_channel_is_named_input_to_output(r1, inp, out):
    sys = linearize(trim.trim_cruise(r1, speed=1.5), drop=("x", "y"))
    tf = siso(sys, inp, out)
    assert tf.name == f"{inp}_to_{out}"
    assert list(tf.input_labels) == [inp] and list(tf.output_labels) == [out]


# --- test_pole_zero_cancel_scale --------------------------------------------------
# The pole-zero cancellation of the SISO channels is relative for fast poles: a pair closer
# than tol * max(1, |p|) cancels (a decoupling zero computed from the same matrices sits at its
# pole to round-off relative to the pole's size), a farther pair stays.

def test_a_fast_pole_cancels_with_a_zero_within_its_relative_tolerance():
    # |p| = 100: tolerance 1e-6 * 100 = 1e-4; the zero is 1e-5 away
    p, z = _cancel(np.array([-100.0, -1.0]), np.array([-100.0 + 1e-5, -3.0]), 1e-6)
    np.testing.assert_array_equal(p, [-1.0])
    np.testing.assert_array_equal(z, [-3.0])


def test_a_fast_pole_keeps_a_zero_beyond_its_relative_tolerance():
    p, z = _cancel(np.array([-100.0, -1.0]), np.array([-100.0 + 2e-4]), 1e-6)
    np.testing.assert_array_equal(p, [-100.0, -1.0])
    np.testing.assert_array_equal(z, [-100.0 + 2e-4])


def test_a_slow_pole_uses_the_absolute_tolerance():
    # |p| < 1: max(1, |p|) = 1, tolerance 1e-6 absolute
    p, z = _cancel(np.array([-0.01]), np.array([-0.01 + 5e-7]), 1e-6)
    assert p.size == 0 and z.size == 0
    p, z = _cancel(np.array([-0.01]), np.array([-0.01 + 2e-6]), 1e-6)
    np.testing.assert_array_equal(p, [-0.01])


# --- test_disk_margin -------------------------------------------------------------
# The batched disk margin against python-control's.

@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("dt", [0.0, 0.1])
def test_disk_margin_equals_python_controls(seed, dt):
    """The batched evaluation of the disk margin against control.disk_margins (which builds
    S by feedback and evaluates it point by point), on random loops with and without a
    sample time, and through margins() for a loop with an integrator."""
    rng = np.random.default_rng(seed)
    L = control.rss(int(rng.integers(2, 12)), 1, 1) * rng.uniform(0.3, 3.0)
    L = control.c2d(L, dt) if dt else L
    w = np.geomspace(1e-4, np.pi / dt if dt else 1e3, 500)
    expected, _, _ = control.disk_margins(L, w, returnall=True)
    np.testing.assert_allclose(an.disk_margin_curve(L, w), expected, rtol=1e-9)
    s = control.tf("s")
    Li = control.ss(1.5 * (s + 0.3) / (s * (s + 1) * (0.5 * s + 1)))
    Li = control.c2d(Li, dt) if dt else Li
    w = np.geomspace(1e-4, np.pi / dt if dt else 1e3, 4000)
    assert an.margins(Li).disk_margin == pytest.approx(float(np.min(control.disk_margins(Li, w)[0])), rel=1e-9)


def test_the_batched_response_equals_python_controls_evaluation():
    """MIMO, continuous and discrete, more points than one block (256)."""
    rng = np.random.default_rng(7)
    for dt in (0.0, 0.2):
        sys = control.rss(7, 2, 3) if not dt else control.c2d(control.rss(7, 2, 3), dt)
        w = np.geomspace(1e-3, 0.99 * np.pi / dt if dt else 1e2, 300) * rng.uniform(0.99, 1.01)
        x = np.exp(1j * w * dt) if dt else 1j * w
        got = batched_response(*(np.asarray(m) for m in (sys.A, sys.B, sys.C, sys.D)), x)
        expected = np.moveaxis(sys(x), -1, 0)
        np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-12)


# --- test_margins_closed_form -----------------------------------------------------
# Loop margins of loops whose margins are known in closed form.

s = control.tf("s")


def test_a_third_order_lag_has_its_textbook_margins():
    # L = 2 / (s + 1)^3: the phase is -180 deg at w = sqrt(3), where |L| = 2 / 8: GM = 4
    L = 2.0 / (s + 1) ** 3
    m = an.margins(L)
    assert m.w_phase_crossover == pytest.approx(math.sqrt(3.0), rel=1e-6)
    assert m.gain_margin == pytest.approx(4.0, rel=1e-6)
    assert m.gain_margin_db == pytest.approx(20 * math.log10(4.0), rel=1e-6)
    # |L| = 1 at (1 + w^2)^(3/2) = 2: w = sqrt(2^(2/3) - 1); PM = 180 - 3 atan(w)
    wc = math.sqrt(2 ** (2 / 3) - 1)
    pm = 180.0 - 3 * math.degrees(math.atan(wc))
    assert m.w_gain_crossover == pytest.approx(wc, rel=1e-6)
    assert m.phase_margin == pytest.approx(pm, abs=1e-4)
    assert m.delay_margin == pytest.approx(math.radians(pm) / wc, rel=1e-5)
    # disk margin: the minimum over w of 2 |1 + L| / |1 - L|, and its gain range
    w = np.geomspace(1e-4, 1e3, 200_000)
    Lw = 2.0 / (1j * w + 1) ** 3
    alpha = np.min(2 * np.abs(1 + Lw) / np.abs(1 - Lw))
    assert m.disk_margin == pytest.approx(alpha, rel=1e-4)
    lo, hi = m.disk_gain_range
    assert lo == pytest.approx((1 - alpha / 2) / (1 + alpha / 2), rel=1e-4)
    assert hi == pytest.approx((1 + alpha / 2) / (1 - alpha / 2), rel=1e-4)
    assert lo < 1 < hi < m.gain_margin


def test_an_integrator_never_crosses_minus_180_deg():
    # L = 2 / s: crossover at 2 rad/s, PM 90 deg, no phase crossover
    m = an.margins(2.0 / s)
    assert m.gain_margin == math.inf and math.isnan(m.w_phase_crossover)
    assert m.w_gain_crossover == pytest.approx(2.0, rel=1e-6)
    assert m.phase_margin == pytest.approx(90.0, abs=1e-6)
    assert m.delay_margin == pytest.approx(math.pi / 4, rel=1e-6)
    # |1 + L| = |1 - L| on the imaginary axis: alpha = 2 everywhere, gain range [0, inf)
    assert m.disk_margin == pytest.approx(2.0, rel=1e-9)
    assert m.disk_gain_range[1] == math.inf


def test_a_loop_below_unit_gain_has_no_crossover_and_an_infinite_delay_margin():
    m = an.margins(0.5 / (s + 1))
    assert math.isnan(m.w_gain_crossover)
    assert m.delay_margin == math.inf
    # 2 |1 + L| / |1 - L| falls from 6 at w = 0 to 2 as L -> 0: the grid's end, 1e3 rad/s
    w_end = 1e3
    L_end = 0.5 / (1j * w_end + 1)
    assert m.disk_margin == pytest.approx(2 * abs(1 + L_end) / abs(1 - L_end), rel=1e-9)


# --- test_delay_margin_known_answers ----------------------------------------------
# The delay margin against closed forms: L = 1 / (s (s + 1)) crosses over at
# w^2 = (sqrt(5) - 1) / 2 with PM = 180 - 90 - atan(w) deg, so the delay margin is
# PM [rad] / w; a loop with a negative phase margin (10 / (s + 1)^3, unstable closed) tolerates
# no delay, 0 s, not an infinite one; and a loop that never reaches gain 1 has no delay
# that destabilises it (inf).

def test_the_delay_margin_of_an_integrator_and_lag():
    w = math.sqrt((math.sqrt(5.0) - 1.0) / 2.0)
    pm = math.pi / 2 - math.atan(w)
    m = margins(control.tf([1.0], [1.0, 1.0, 0.0]))
    assert m.w_gain_crossover == pytest.approx(w, rel=1e-6)
    assert m.delay_margin == pytest.approx(pm / w, rel=1e-6)


def test_a_negative_phase_margin_tolerates_no_delay():
    m = margins(control.tf([10.0], [1.0, 3.0, 3.0, 1.0]))
    assert m.phase_margin < 0 and m.gain_margin < 1
    assert m.delay_margin == 0.0


def test_no_gain_crossover_no_destabilising_delay():
    m = margins(control.tf([0.5], [1.0, 1.0]))
    assert math.isnan(m.w_gain_crossover) and m.delay_margin == math.inf
