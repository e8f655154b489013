"""Trim (issue 3): residuals, agreement with long simulations, envelope edges."""

from __future__ import annotations

import ast
import dataclasses
import math
import re

import numpy as np
import pytest

from petrel_ctrl import closed_loop as cl
from petrel_ctrl import linearization as lin
from petrel_ctrl import trim
from petrel_ctrl.errors import TrimError
from petrel_ctrl.model import dynamics
from petrel_ctrl.scenario import load_scenario
from petrel_ctrl.signals import STATE_NAMES
from petrel_ctrl.simulate import Segment, simulate
from petrel_ctrl.trim import kinds, solver
from petrel_ctrl.trim.kinds import _glide_guess
from petrel_ctrl.trim.point import TRIM_VARIABLES
from petrel_ctrl.trim.solver import _SCALE, _solvers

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


# --- test_equilibrium_at_a_control_limit ------------------------------------------
# A control exactly at its limit is inside the vehicle's range (the limits are closed):
# the forward problem trims full buoyancy (m0 at its lower limit) into a climb; a hair past
# the limit is refused with the control, its value and the range.

def test_full_buoyancy_at_its_limit_trims_a_climb(r1):
    lo, hi = r1.limits.bounds("m0")
    tp = trim.equilibrium(r1, {"m0": lo})
    assert tp.residual < trim.RESIDUAL_TOL and tp.u_named["m0"] == lo
    x = tp.x_named
    # z is down: a climb has z_dot = -u sin(theta) + w cos(theta) < 0 (wings level, phi = 0)
    assert abs(x["phi"]) < 1e-9
    assert -x["u"] * math.sin(x["theta"]) + x["w"] * math.cos(x["theta"]) < 0.0
    with pytest.raises(TrimError) as err:
        trim.equilibrium(r1, {"m0": lo - 1e-6})
    assert str(err.value) == f"equilibrium trim: m0 = {lo - 1e-6:.6g} kg is outside [{lo:.6g}, {hi:.6g}] kg"


# --- test_glide_guess -------------------------------------------------------------
# The glide trim's starting guess (a force balance at 4 deg angle of attack) is close to
# the glide it starts: the signs of ballast, pitch and heave, and the ballast within 25 %.

W, THETA = STATE_NAMES.index("w"), STATE_NAMES.index("theta")


@pytest.mark.parametrize("sign", [-1.0, 1.0])  # dive, climb
@pytest.mark.parametrize("speed", [0.25, 0.4])
def test_the_guess_is_near_the_trim(r1, sign, speed):
    angles = sign * np.radians([30.0, 28.0, 26.0])
    fam = trim.family(r1, "glide", "path_angle", angles, speed=speed)
    assert len(fam.points) == 3
    for gamma, tp in zip(angles, fam.points):
        g = _glide_guess(r1, float(gamma), speed)
        m0 = tp.u_named["m0"]
        assert np.sign(g["m0"]) == np.sign(m0) == -sign  # heavy to dive
        assert g["m0"] / m0 == pytest.approx(1.0, abs=0.25)
        assert np.sign(g["theta"]) == np.sign(tp.x[THETA]) and abs(g["theta"] - tp.x[THETA]) < math.radians(2.0)
        assert np.sign(g["w"]) == np.sign(tp.x[W])
        assert math.hypot(g["u"], g["w"]) == pytest.approx(speed, rel=1e-12)


# --- test_initial_trim_of_a_glide -------------------------------------------------
# A glide scenario starts in its first leg, the dive: nose down on the scenario's glide
# angle, heavy by its m0, at its initial depth.

@pytest.mark.parametrize("angle_deg, m0", [(22.0, 0.3), (35.0, 0.5)])
def test_a_glide_scenario_starts_in_the_dive_it_names(r1, angle_deg, m0):
    sc = load_scenario("glide_sawtooth")
    sc = dataclasses.replace(sc, glide=dataclasses.replace(sc.glide, path_angle_deg=angle_deg, m0=m0))
    tp = cl.initial_trim(r1, sc)
    assert tp.kind == "glide"
    assert tp.outputs["path_angle"] == pytest.approx(-math.radians(angle_deg), abs=1e-9)
    assert tp.u_named["m0"] == m0                      # heavy: sinks
    assert tp.x_named["z"] == sc.initial_depth


# --- test_trim_failure_report -----------------------------------------------------
# A trim that is not found says so in full: what was asked, the best residual against the
# tolerance, what was tried, the limits active at the best point (which the best point shows at
# their bounds), the unknowns and the fixed values, and the best point itself.

_PATTERN = re.compile(
    r"^no equilibrium found for (?P<what>\w+ trim \(.*\)): best scaled residual (?P<res>[0-9.e+-]+) "
    r"\(tolerance 1e-09\) after Newton from the guess, then IPOPT \((?P<status>\w+)\) and Newton; "
    r"limits active at the best point: (?P<limits>[^;]+); solved for (?P<free>\[.*?\]) "
    r"with (?P<fixed>\{.*?\}) fixed; best point: (?P<best>.*)$")


@pytest.mark.parametrize("call, what, limit, free", [
    (lambda v: trim.trim_cruise(v, 2.6), "cruise trim (speed=2.6, m0=0)", "n=max",
     ["u", "v", "w", "phi", "theta", "n", "delta_h", "delta_v"]),
    (lambda v: trim.trim_glide(v, math.radians(45), m0=0.05), "glide trim (path_angle=45 deg, m0=-0.05)",
     "lp=min", ["u", "v", "w", "phi", "theta", "lp", "gamma_r"]),
    (lambda v: trim.trim_turn(v, n=13.3, radius=3.0), "turn trim (n=13.3, radius=3)", "delta_v=max",
     ["u", "v", "w", "phi", "theta", "psi_dot", "delta_h", "delta_v"]),
])
def test_the_failure_report_is_complete_and_consistent(r1, call, what, limit, free):
    with pytest.raises(TrimError) as err:
        call(r1)
    m = _PATTERN.match(str(err.value))
    assert m, str(err.value)
    assert m["what"] == what
    assert float(m["res"]) > trim.RESIDUAL_TOL
    assert m["limits"] == limit
    assert ast.literal_eval(m["free"]) == free
    fixed = ast.literal_eval(m["fixed"])
    assert set(fixed) | set(free) == set(trim.TRIM_VARIABLES) and not set(fixed) & set(free)
    best = dict(kv.split("=") for kv in m["best"].split(", "))
    assert list(best) == list(trim.TRIM_VARIABLES)
    for k, v in fixed.items():
        assert float(best[k]) == pytest.approx(v, abs=1e-12)
    name, side = limit.split("=")
    lo, hi = r1.limits.bounds(name)
    assert float(best[name]) == pytest.approx(hi if side == "max" else lo, rel=1e-4)


# --- test_trim_first_guesses ------------------------------------------------------
# The first guesses of every trim kind put Newton within reach of the root across the
# envelope: a cold trim never needs the IPOPT fallback, and converges in a few Newton steps.
# (The guesses are physical estimates: a glide's attack angle and buoyancy from the drag, a
# cruise's propeller speed from thrust = drag, a turn's rudder from its radius.)

_D = math.radians
CASES = [
    ("glide", dict(path_angle=_D(-25), speed=0.3)), ("glide", dict(path_angle=_D(-35), speed=0.5)),
    ("glide", dict(path_angle=_D(-45), speed=0.5)), ("glide", dict(path_angle=_D(25), speed=0.3)),
    ("glide", dict(path_angle=_D(35), speed=0.5)), ("glide", dict(path_angle=_D(45), speed=0.5)),
    ("glide", dict(path_angle=_D(-25), m0=0.5)), ("glide", dict(path_angle=_D(-35), m0=0.2)),
    ("glide", dict(path_angle=_D(25), m0=0.2)), ("glide", dict(path_angle=_D(45), m0=0.5)),
    ("cruise", dict(speed=0.5)), ("cruise", dict(speed=2.0)), ("cruise", dict(n=5.0)), ("cruise", dict(n=15.0)),
    ("cruise", dict(speed=1.0, m0=0.3)),
    ("equilibrium", dict(m0=0.3, lp=0.03)), ("equilibrium", dict(m0=-0.3, lp=0.0)),
    ("equilibrium", dict(m0=0.6, lp=0.0)), ("equilibrium", dict(n=13.3, delta_h=-0.1)),
    ("turn", dict(n=13.3, delta_v=0.3)), ("turn", dict(n=13.3, radius=20.0)), ("turn", dict(n=10.0, radius=-25.0)),
    ("spiral", dict(m0=0.5, lp=0.01, gamma_r=0.35)),
]


@pytest.mark.parametrize("kind, spec", CASES)
def test_a_cold_trim_is_found_by_newton_from_its_first_guess(r1, kind, spec, ipopt_calls):
    tp = trim.solve(r1, kind, **dict(spec))
    assert ipopt_calls == [], f"IPOPT was needed for {kind} {spec}"
    assert tp.residual < trim.RESIDUAL_TOL
    # Newton converges quadratically from a good start: a handful of iterations (of the
    # last solve, for the kinds that continue from a simpler motion)
    assert tp.iterations <= 9, tp.iterations


# --- test_trim_iteration_count ----------------------------------------------------
# A trim's reported iterations are every solver step it took: Newton from the guess, and
# when that fails IPOPT and the Newton polish after it (each call's count read from CasADi's
# own stats by the solver_calls fixture's wrapper).

def test_a_trim_through_ipopt_counts_newton_ipopt_and_the_polish(r1, solver_calls):
    fast = trim.trim_cruise(r1, 2.0)
    solver_calls.clear()
    # a 2 m/s cruise is far from a 0.4 m/s glide: Newton from it fails, IPOPT finds the glide
    tp = trim.trim_glide(r1, math.radians(-30), speed=0.4, guess=fast)
    assert [name for name, _ in solver_calls] == ["newton", "ipopt", "newton"]
    assert tp.residual < trim.RESIDUAL_TOL
    assert tp.iterations == sum(n for _, n in solver_calls) and solver_calls[-1][1] >= 1


# --- test_trim_residual_definition ------------------------------------------------
# The trim residual is the documented one: max |u_dot, v_dot, w_dot| / 9.81 and
# |p_dot, q_dot, r_dot| l / 9.81 over the momentum equations, at the state of a steady turn,
# checked away from any root (where every scaling gives ~0) against the model's own
# derivatives evaluated on a state built here.

def _state(z, depth):
    u, v, w, phi, theta, psi_dot = z[:6]
    x = dict.fromkeys(STATE_NAMES, 0.0)
    x.update(u=u, v=v, w=w, phi=phi, theta=theta, z=depth,
             p=-psi_dot * math.sin(theta),
             q=psi_dot * math.sin(phi) * math.cos(theta),
             r=psi_dot * math.cos(phi) * math.cos(theta))
    return np.array([x[n] for n in STATE_NAMES])


@pytest.mark.parametrize("seed", range(4))
def test_the_residual_is_the_scaled_momentum_and_condition_error(r1, seed):
    rng = np.random.default_rng(seed)
    # a turn problem: m0, lp, gamma_r, n fixed; conditions path angle and radius
    fixed = ("m0", "lp", "gamma_r", "n")
    free = tuple(n for n in TRIM_VARIABLES if n not in fixed)
    conditions = ("path_angle", "radius")
    # built afresh (not from the solver cache another test filled), so that this test
    # evaluates the residual's construction itself
    _, _, resid = _solvers.__wrapped__(r1, free, conditions)
    z = np.array([1.2, 0.05, 0.08, 0.1, -0.05, 0.06, 0.2, 0.01, 0.3, 12.0, -0.1, 0.2])
    z = z * (1 + 0.2 * rng.standard_normal(z.size))
    targets = np.array([math.radians(-3.0), 30.0])
    depth = 40.0
    zf = np.array([z[TRIM_VARIABLES.index(n)] for n in free]) / _SCALE[[TRIM_VARIABLES.index(n) for n in free]]
    zall = z.copy()
    r_mom, r_all = (float(v) for v in resid(zf, np.r_[zall, targets, depth]))

    out = dynamics(r1)(_state(z, depth), z[6:])
    xdot = np.asarray(out[0]).ravel()
    speed, path = float(out[1]), float(out[4])
    l = r1.geometry.l
    mom = max(np.max(np.abs(xdot[0:3])) / 9.81, np.max(np.abs(xdot[3:6])) * l / 9.81)
    v_h = speed * math.cos(path)
    cond = [abs(path - targets[0]), abs((v_h - targets[1] * z[5]) / max(abs(targets[1]), 1.0))]
    assert r_mom == pytest.approx(mom, rel=1e-9)
    assert r_all == pytest.approx(max([mom] + cond), rel=1e-9)
    # the angular part is weighted by l / 9.81, not some other scale: it matters here
    assert np.max(np.abs(xdot[3:6])) * l / 9.81 > 1e-4


# --- test_equilibrium_ramp --------------------------------------------------------
# The forward trim's fallback: when the controls cannot be solved for at once, the turning
# controls are ramped in from the straight motion, and the same equilibrium comes out.

@pytest.mark.parametrize("controls", [{"n": 13.3, "delta_v": 0.4, "delta_h": -0.05},
                                      {"m0": 0.5, "lp": 0.01, "gamma_r": 0.35}])
def test_a_failed_direct_solve_falls_back_to_the_ramp(r1, monkeypatch, controls):
    direct = trim.equilibrium(r1, controls)
    solve, seen = kinds._solve, []

    def first_fails(vehicle, kind, spec, fixed, conditions, guess, depth):
        seen.append(dict(fixed))
        if len(seen) == 1:
            raise TrimError("refused for the test")
        return solve(vehicle, kind, spec, fixed, conditions, guess, depth)

    monkeypatch.setattr(kinds, "_solve", first_fails)
    ramped = trim.equilibrium(r1, controls)
    # tried at once, then the straight motion and 4 steps of gamma_r and delta_v
    assert len(seen) == 1 + 1 + 4
    assert seen[1]["gamma_r"] == 0.0 and seen[1]["delta_v"] == 0.0
    for k, fixed in enumerate(seen[2:], start=1):
        for name in ("gamma_r", "delta_v"):
            assert fixed[name] == pytest.approx(controls.get(name, 0.0) * k / 4, abs=1e-15)
        # the other controls are held at their values all along
        for name in ("n", "m0", "lp", "delta_h"):
            assert fixed[name] == controls.get(name, 0.0)
    np.testing.assert_allclose(ramped.x, direct.x, atol=1e-9)
    assert ramped.psi_dot == pytest.approx(direct.psi_dot, abs=1e-10)


def test_every_attempt_failing_raises_the_last_error(r1, monkeypatch):
    calls = []

    def always_fails(*args):
        calls.append(args[3])
        raise TrimError(f"attempt {len(calls)}")

    monkeypatch.setattr(kinds, "_solve", always_fails)
    with pytest.raises(TrimError, match=r"attempt 3$"):
        trim.equilibrium(r1, {"n": 13.3, "delta_v": 0.4})
    # at once, then the straight motion of the 4-step and of the 12-step ramps
    assert len(calls) == 3


# --- test_trim_solver_bounds ------------------------------------------------------
# The trim solver takes Newton's root only inside the controls' bounds, and calls IPOPT
# only when Newton from the guess fails.

@pytest.mark.parametrize("gamma_deg, kw, limit", [
    # Newton's roots here lie past a control's lower bound: lp = -0.234 m (45 deg climb at
    # 0.05 kg) and m0 = -1.44 kg (15 deg climb at 0.6 m/s), both outside Table 3's range
    (45.0, {"m0": 0.05}, "lp=min"),
    (15.0, {"speed": 0.6}, "m0=min"),
])
def test_a_root_past_a_lower_bound_is_no_trim(r1, gamma_deg, kw, limit):
    with pytest.raises(TrimError, match=rf"limits active at the best point: [^;]*{limit}"):
        trim.trim_glide(r1, math.radians(gamma_deg), **kw)


def test_a_good_guess_needs_newton_only(r1, ipopt_calls):
    tp = trim.trim_cruise(r1, 1.2)
    ipopt_calls.clear()
    again = trim.trim_cruise(r1, 1.2, guess=tp)
    assert ipopt_calls == [] and again.residual < solver.RESIDUAL_TOL


# --- test_glide_trim_guards -------------------------------------------------------
# The glide trim's guards: the 1 deg path-angle floor and the speed range, as stated.

@pytest.mark.parametrize("deg", [0.0, 0.9, -0.99])
def test_a_path_angle_under_1_deg_is_refused(r1, deg):
    with pytest.raises(TrimError, match=r"glide trim: path_angle = .* deg: a buoyancy glide needs \|path angle\| >= 1 deg"):
        trim.trim_glide(r1, math.radians(deg), 0.4)


@pytest.mark.parametrize("deg", [-1.5, 1.5, -1.0001])
def test_a_path_angle_of_1_deg_or_more_passes_the_floor(r1, deg):
    # the floor does not refuse it: the trim is solved (or fails on the controls' limits,
    # with another message)
    try:
        tp = trim.trim_glide(r1, math.radians(deg), 0.4)
    except TrimError as exc:
        assert "needs |path angle| >= 1 deg" not in str(exc)
    else:
        assert tp.outputs["path_angle"] == pytest.approx(math.radians(deg), abs=1e-9)


@pytest.mark.parametrize("speed", [0.01, 2.5, -0.4])
def test_a_speed_outside_its_range_names_the_glide_trim(r1, speed):
    with pytest.raises(TrimError, match=r"^glide trim: speed = .* m/s is outside \[0\.02, 2\] m/s$"):
        trim.trim_glide(r1, math.radians(-30), speed)
