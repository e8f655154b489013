"""A trim point (trim.point): its properties, and where its state is placed."""

from __future__ import annotations

import math

import numpy as np
import pytest

from petrel_ctrl import trim
from petrel_ctrl.linearization import linearize


# --- test_trim_point_properties ---------------------------------------------------
# A trim point's derived quantities against their definitions: the sink rate from the speed
# and path angle, the eigenvalues from the linearisation, the flow angles and turn radius from
# the state.

@pytest.fixture(scope="module")
def points(r1):
    return {
        "cruise": trim.trim_cruise(r1, speed=1.5, depth=30.0),
        "dive": trim.trim_glide(r1, math.radians(-30), speed=0.4, depth=50.0),
        "climb": trim.trim_glide(r1, math.radians(35), m0=0.5),
        "turn": trim.trim_turn(r1, n=10.0, radius=-25.0),
        "helix": trim.trim_turn(r1, n=13.3, delta_v=0.35, level=False, delta_h=-0.09),
    }


def test_level_motion_does_not_sink(points):
    assert points["cruise"].depth_rate == 0.0
    assert points["turn"].depth_rate == 0.0


@pytest.mark.parametrize("name", ["dive", "climb", "helix"])
def test_the_sink_rate_is_the_speed_along_the_path(points, name):
    tp = points[name]
    out = tp.outputs
    # z down: a dive (path angle < 0) sinks, z_dot = -V sin(gamma) > 0
    assert tp.depth_rate == pytest.approx(-out["speed"] * math.sin(out["path_angle"]), rel=1e-9)
    assert math.copysign(1.0, tp.depth_rate) == -math.copysign(1.0, out["path_angle"])
    assert abs(tp.depth_rate) > 1e-3


@pytest.mark.parametrize("name", ["cruise", "dive", "turn"])
def test_the_eigenvalues_are_the_linearisations_sorted_by_real_part(points, name):
    tp = points[name]
    ev = tp.eigenvalues
    A = np.asarray(linearize(tp, drop=("x", "y", "z", "psi")).A)
    assert ev.shape == (8,)
    ref = np.linalg.eigvals(A)
    # same set (each eigenvalue of one has a partner in the other)
    for e in ref:
        assert np.min(np.abs(ev - e)) < 1e-8 * max(1.0, abs(e))
    re = ev.real
    assert np.all(np.diff(re) >= 0)
    # a conjugate pair shares a real part: then ordered by the imaginary part
    for a, b in zip(ev[:-1], ev[1:]):
        if a.real == b.real:
            assert a.imag <= b.imag


@pytest.mark.parametrize("name", ["cruise", "dive", "turn", "helix"])
def test_flow_angles_depth_and_radius_from_the_state(points, name):
    tp = points[name]
    x = tp.x_named
    out = tp.outputs
    V = math.sqrt(x["u"] ** 2 + x["v"] ** 2 + x["w"] ** 2)
    assert out["speed"] == pytest.approx(V, rel=1e-9)  # V is regularised by 1e-6 m/s (docs/model.md sec. 7)
    assert out["alpha"] == pytest.approx(math.atan2(x["w"], x["u"]), abs=1e-12)
    assert out["beta"] == pytest.approx(math.asin(x["v"] / V), abs=1e-12)
    assert out["depth"] == x["z"]
    if tp.psi_dot == 0.0:
        assert out["radius"] == math.inf
    else:
        v_h = V * math.cos(out["path_angle"])
        assert out["radius"] == pytest.approx(v_h / abs(tp.psi_dot), rel=1e-12)


def test_named_views_follow_the_signal_order(points):
    tp = points["helix"]
    assert list(tp.x_named.values()) == [float(v) for v in tp.x]
    assert list(tp.u_named) == ["m0", "lp", "gamma_r", "n", "delta_h", "delta_v"]
    assert tp.u_named["delta_h"] == -0.09 and tp.u_named["n"] == 13.3


# --- test_trim_point_position -----------------------------------------------------
# A trim point's state is placed as its documentation says: heading psi = 0, north and
# east x = y = 0, and z the requested depth, for each kind of trim (the position does not
# enter the equations, so only this placement fixes it).

@pytest.mark.parametrize("kind", ["glide", "cruise", "turn", "spiral", "equilibrium"])
@pytest.mark.parametrize("depth", [0.0, 37.5])
def test_heading_and_position_are_zero_and_depth_as_asked(r1, kind, depth):
    tp = {
        "glide": lambda: trim.trim_glide(r1, math.radians(-30.0), 0.5, depth=depth),
        "cruise": lambda: trim.trim_cruise(r1, 1.5, depth=depth),
        "turn": lambda: trim.trim_turn(r1, n=13.3, radius=60.0, depth=depth),
        "spiral": lambda: trim.trim_spiral(r1, m0=0.5, lp=0.01, gamma_r=0.35, depth=depth),
        "equilibrium": lambda: trim.equilibrium(r1, {"n": 10.0, "delta_v": 0.1}, depth=depth),
    }[kind]()
    x = tp.x_named
    assert (x["psi"], x["x"], x["y"]) == (0.0, 0.0, 0.0)
    assert x["z"] == depth
