"""Trim (issue 3): residuals, agreement with long simulations, envelope edges."""

from __future__ import annotations

import math

import numpy as np
import pytest

from petrel_ctrl import linearization as lin
from petrel_ctrl import trim
from petrel_ctrl.errors import TrimError
from petrel_ctrl.simulate import Segment, simulate

SPECS = [
    ("cruise", dict(speed=1.5)),
    ("cruise", dict(n=13.3)),
    ("cruise", dict(speed=1.0, m0=0.3)),
    ("glide", dict(path_angle=math.radians(-30), speed=0.4)),
    ("glide", dict(path_angle=math.radians(35), m0=0.5)),
    ("turn", dict(n=13.3, delta_v=0.78)),
    ("turn", dict(n=10.0, radius=-25.0)),
    ("turn", dict(n=13.3, delta_v=0.35, level=False, delta_h=-0.09)),
    ("spiral", dict(m0=0.5, lp=0.01, gamma_r=0.35)),
    ("spiral", dict(m0=-0.4, lp=-0.03, radius=300.0)),
    ("equilibrium", dict(m0=0.5, lp=0.05)),
    ("equilibrium", dict(n=13.3, delta_h=-0.139)),
]


@pytest.mark.parametrize("kind, spec", SPECS)
def test_trim_residual_and_spec(r1, kind, spec):
    tp = trim.solve(r1, kind, **dict(spec))
    assert tp.residual < trim.RESIDUAL_TOL
    out = tp.outputs
    if "speed" in spec:
        assert out["speed"] == pytest.approx(spec["speed"], abs=1e-9)
    if "path_angle" in spec:
        assert out["path_angle"] == pytest.approx(spec["path_angle"], abs=1e-9)
    if kind == "cruise" or (kind == "turn" and spec.get("level", True)):
        assert abs(out["path_angle"]) < 1e-9  # level
    if "radius" in spec:
        assert out["radius"] * math.copysign(1, tp.psi_dot) == pytest.approx(spec["radius"], rel=1e-8)
    for name, value in spec.items():
        if name in tp.u_named:
            if kind == "glide" and name == "m0":  # a magnitude; heavy to dive, light to climb
                value = -math.copysign(value, spec["path_angle"])
            assert tp.u_named[name] == pytest.approx(value, abs=1e-12)
    # An independent check of the residual: evaluate the model at the trim.
    from petrel_ctrl.model import dynamics
    xdot = np.array(dynamics(r1)(tp.x, tp.u)[0]).ravel()
    assert np.max(np.abs(xdot[:6])) < 1e-8
    assert np.max(np.abs(xdot[6:8])) < 1e-9  # roll and pitch steady
    assert xdot[8] == pytest.approx(tp.psi_dot, abs=1e-9)


def test_zigzag_equilibrium_matches_a_long_simulation(r1):
    tp = trim.equilibrium(r1, {"m0": 0.5, "lp": 0.05})
    res = simulate(r1, [Segment(duration=1500.0, controls={"m0": 0.5, "lp": 0.05})], dt=5.0)
    x_end = res.x[-1]
    for i in range(8):  # u v w p q r phi theta
        assert x_end[i] == pytest.approx(tp.x[i], abs=1e-4)


def test_cruise_trim_matches_the_simulated_steady_speed(r1):
    tp = trim.trim_cruise(r1, n=13.3)
    res = simulate(r1, [Segment(duration=300.0, controls={"n": 13.3})], dt=1.0)
    assert res["speed"][-1] == pytest.approx(tp.outputs["speed"], rel=1e-6)
    # and the closed form of docs/model.md sec. 11: V = n D^2 sqrt(C_F / (A |X0| / 2))
    assert tp.outputs["speed"] == pytest.approx(1.955, abs=5e-4)


@pytest.mark.parametrize("kind, spec", [SPECS[0], SPECS[3], SPECS[5], SPECS[8]])
def test_a_trimmed_point_stays_put(r1, kind, spec):
    tp = trim.solve(r1, kind, **dict(spec))
    sys = lin.linearize(tp, drop=("x", "y", "z", "psi"))
    unstable = np.max(np.linalg.eigvals(sys.A).real) > 1e-9
    res = simulate(r1, [Segment(duration=500.0, controls=tp.u)], tp.x, dt=5.0)
    scale = np.array([1, 1, 1, 0.1, 0.1, 0.1, 1, 1])
    drift = np.max(np.abs(res.x[:, :8] - tp.x[:8]) / scale)
    if unstable:
        pytest.fail(f"{kind} trim is open-loop unstable here; drift {drift:.2e} is not a trim check")
    assert drift < 1e-6


def test_spiral_and_helix_match_the_paper_runs(r1):
    """The forward trim reproduces the steady values measured on the paper runs."""
    sp = trim.trim_spiral(r1, m0=0.5, lp=0.01, gamma_r=0.35)
    assert 2 * sp.outputs["radius"] == pytest.approx(949.0, rel=0.002)  # docs/model.md sec. 14
    hx = trim.equilibrium(r1, {"n": 13.3, "delta_h": -0.09, "delta_v": 0.35})
    assert 2 * hx.outputs["radius"] == pytest.approx(21.4, rel=0.002)


@pytest.mark.parametrize("call, match", [
    (lambda v: trim.trim_cruise(v, 2.6), r"cruise trim \(speed=2\.6.*limits active at the best point: n=max"),
    (lambda v: trim.trim_glide(v, math.radians(-30), 1.2), r"glide trim.*m0=max"),
    (lambda v: trim.trim_glide(v, math.radians(-10), 0.4), r"no equilibrium found for glide trim \(path_angle=-10 deg"),
    (lambda v: trim.trim_turn(v, n=13.3, radius=3.0), r"turn trim.*delta_v=max"),
    (lambda v: trim.trim_cruise(v, 1.0, n=10.0), "exactly one of speed"),
    (lambda v: trim.trim_cruise(v, -1.0), r"speed = -1 m/s is outside \[0\.05, 3\] m/s"),
    (lambda v: trim.trim_glide(v, 0.0, 0.4), r"\|path angle\| >= 1 deg"),
    (lambda v: trim.equilibrium(v, {"n": 30.0}), r"n = 30 rev/s is outside \[-17, 17\]"),
    (lambda v: trim.equilibrium(v, {}), "no steady motion"),
    (lambda v: trim.equilibrium(v, {"rudder": 1.0}), r"unknown control\(s\) \['rudder'\]"),
])
def test_outside_the_envelope_is_a_clear_trim_error(r1, call, match):
    with pytest.raises(TrimError, match=match):
        call(r1)


def test_families_stop_at_the_envelope_edge(r1):
    fam = trim.family(r1, "cruise", "speed", np.linspace(0.5, 2.6, 22))
    assert len(fam.points) == 20 and "n=max" in fam.stop_reason
    speeds = [p.outputs["speed"] for p in fam.points]
    np.testing.assert_allclose(speeds, fam.values, atol=1e-9)
    # thrust = drag: n grows linearly with speed (docs/model.md sec. 11)
    n = np.array([p.u_named["n"] for p in fam.points])
    np.testing.assert_allclose(n / fam.values, n[0] / fam.values[0], rtol=1e-6)

    glide = trim.family(r1, "glide", "path_angle", np.radians(np.arange(-10, -62, -2)), speed=0.4)
    assert glide.skipped and math.degrees(glide.skipped[-1][0]) > -22  # no shallow glides (< ~21 deg)
    assert "lp=max" in glide.stop_reason and "deg" in glide.stop_reason
    assert all(p.residual < trim.RESIDUAL_TOL for p in glide.points)
    with pytest.raises(TrimError, match="no glide equilibrium for any path_angle"):
        trim.family(r1, "glide", "path_angle", np.radians([-5.0, -8.0]), speed=0.4)


def test_a_trim_outside_the_linear_hydrodynamics_is_refused(r1):
    """A 60 deg dive at |m0| = 0.5 kg has a root of the equations at alpha = 58 deg (pitch
    -2 deg): the linear Table 2 derivatives mean nothing there, so it is not an equilibrium
    of this model; the steepest real dive ends near 49 deg with lp at its limit."""
    with pytest.raises(TrimError, match=r"alpha = .* outside the linear hydrodynamic model's domain"):
        trim.trim_glide(r1, -math.radians(60.0), m0=0.5)
    tp = trim.trim_glide(r1, -math.radians(48.0), m0=0.5)
    assert abs(tp.outputs["alpha"]) < trim.FLOW_ANGLE_MAX
