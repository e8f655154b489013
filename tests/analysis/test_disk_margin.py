"""The batched disk margin against python-control's."""

from __future__ import annotations

import control
import numpy as np
import pytest

from petrel_ctrl import analysis as an
from petrel_ctrl.analysis.channels import batched_response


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
