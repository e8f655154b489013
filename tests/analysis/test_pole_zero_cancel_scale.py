"""The pole-zero cancellation of the SISO channels is relative for fast poles: a pair closer
than tol * max(1, |p|) cancels (a decoupling zero computed from the same matrices sits at its
pole to round-off relative to the pole's size), a farther pair stays."""

from __future__ import annotations

import numpy as np

from petrel_ctrl.analysis.channels import _cancel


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
