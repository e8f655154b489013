"""Benchmark: trim and linearisation by petrel-ctrl against python-control's
`find_operating_point` + `linearize` (finite differences) on the same CasADi model, in
the same run.  Prints time ratios and each Jacobian's largest error against a
high-accuracy reference (Richardson-extrapolated central differences, O(h^4)).

    python analyses/bench_trim.py [--quick]

A benchmark, not a test: the machine is shared, so read the ratios.
"""

from __future__ import annotations

import argparse
import json
import time

import control
import numpy as np

from petrel_ctrl import linearization as lin
from petrel_ctrl import params, trim
from petrel_ctrl.model import dynamics

N8 = 8  # u v w p q r phi theta: heading and position never feed back


def _python_control_system(vehicle):
    f = dynamics(vehicle)

    def upd(t, x8, u, p):
        x = np.r_[x8, 0.0, 0.0, 0.0, 0.0]
        return np.array(f(x, u)[0]).ravel()[:N8]

    def out(t, x8, u, p):
        o = f(np.r_[x8, 0.0, 0.0, 0.0, 0.0], u)
        # speed, path angle and turn rate psi_dot (the conditions of a straight cruise trim)
        return np.array([float(o[1]), float(o[4]), float(o[0][8])])

    return control.nlsys(upd, out, states=N8, inputs=6, outputs=3, name="petrel8")


def _reference_jacobian(vehicle, x, u):
    f = dynamics(vehicle)
    fx = lambda z: np.array(f(np.r_[z[:12]], z[12:])[0]).ravel()[:N8]  # noqa: E731
    z0 = np.r_[x, u]
    idx = list(range(N8)) + list(range(12, 18))

    def D(h, i):
        e = np.eye(18)[i]
        return (fx(z0 + h * e) - fx(z0 - h * e)) / (2 * h)

    h = 1e-3
    cols = []
    for i in idx:
        if i == 15 and u[3] == 0.0:
            # thrust n|n| has a kink in its second derivative at n = 0, where Richardson's
            # premise fails; the odd term makes a plain 1e-6 central difference exact to ~1e-9
            cols.append(D(1e-6, i))
        else:
            cols.append((4 * D(h / 2, i) - D(h, i)) / 3)
    return np.column_stack(cols)


def _best(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="10-point family, one repeat")
    args = ap.parse_args(argv)
    repeat = 1 if args.quick else 5
    npts = 10 if args.quick else 50
    v = params.load()
    sys8 = _python_control_system(v)
    u_zig = np.array([0.5, 0.05, 0.0, 0.0, 0.0, 0.0])
    guess = np.array([0.45, 0.0, 0.03, 0.0, 0.0, 0.0, 0.0, -0.45])

    # 1. one trim: the zigzag equilibrium (forward problem), warm solvers
    t_build0 = time.perf_counter()
    tp = trim.equilibrium(v, {"m0": 0.5, "lp": 0.05})
    t_first = time.perf_counter() - t_build0
    t_ours, tp = _best(lambda: trim.equilibrium(v, {"m0": 0.5, "lp": 0.05}), repeat)
    t_pc, op = _best(lambda: control.find_operating_point(sys8, guess, u_zig), repeat)
    x_pc = np.asarray(op.states)
    trim_err = float(np.max(np.abs(x_pc - tp.x[:N8])))

    # 2. a family: level cruise at 50 speeds, continuation in both
    speeds = np.linspace(0.5, 2.4, npts)
    t_fam, fam = _best(lambda: trim.family(v, "cruise", "speed", speeds), repeat)

    def pc_family():
        x0, u0, pts = np.r_[0.5, np.zeros(7)], np.array([0, 0, 0, 3.4, 0, 0.0]), []
        for V in speeds:
            op = control.find_operating_point(sys8, x0, u0, y0=[V, 0.0, 0.0], iy=[0, 1, 2],
                                              iu=[0, 1, 2])
            x0, u0 = np.asarray(op.states), np.asarray(op.inputs)
            pts.append(u0[3])
        return np.array(pts)

    t_fam_pc, n_pc = _best(pc_family, 1 if args.quick else 2)
    n_ours = np.array([p.u_named["n"] for p in fam.points])
    fam_err = float(np.max(np.abs(n_pc[: len(n_ours)] - n_ours)))

    # 3. linearisation at the zigzag trim
    t_lin, sys = _best(lambda: lin.linearize(tp, drop=()), repeat)
    t_lin_pc, sys_pc = _best(lambda: control.linearize(sys8, tp.x[:N8], tp.u), repeat)
    J_ref = _reference_jacobian(v, tp.x, tp.u)
    J_ours = np.hstack([sys.A[:N8, :N8], sys.B[:N8]])
    J_pc = np.hstack([sys_pc.A, sys_pc.B])
    scale = np.abs(J_ref).max()
    err_ours = float(np.abs(J_ours - J_ref).max() / scale)
    err_pc = float(np.abs(J_pc - J_ref).max() / scale)

    out = {
        "trim_ms": 1e3 * t_ours, "trim_first_call_ms": 1e3 * t_first,
        "trim_python_control_ms": 1e3 * t_pc, "trim_ratio": t_pc / t_ours,
        "trim_state_difference": trim_err,
        "family_points": len(fam.points), "family_s": t_fam, "family_python_control_s": t_fam_pc,
        "family_ratio": t_fam_pc / t_fam, "family_n_difference_rps": fam_err,
        "linearize_ms": 1e3 * t_lin, "linearize_python_control_ms": 1e3 * t_lin_pc,
        "linearize_ratio": t_lin_pc / t_lin,
        "jacobian_error_petrel_ctrl": err_ours, "jacobian_error_python_control": err_pc,
    }
    print(f"one trim (zigzag equilibrium): petrel-ctrl {1e3 * t_ours:.1f} ms "
          f"(first call, building solvers: {1e3 * t_first:.0f} ms), python-control "
          f"{1e3 * t_pc:.1f} ms: ratio {t_pc / t_ours:.1f}x; states differ by {trim_err:.1e}")
    print(f"{len(fam.points)}-point cruise family: petrel-ctrl {t_fam:.3f} s, python-control "
          f"{t_fam_pc:.3f} s: ratio {t_fam_pc / t_fam:.1f}x; n differs by {fam_err:.1e} rev/s")
    print(f"linearisation: petrel-ctrl {1e3 * t_lin:.2f} ms, python-control {1e3 * t_lin_pc:.2f} ms: "
          f"ratio {t_lin_pc / t_lin:.1f}x")
    print(f"max Jacobian error vs Richardson reference (relative to max |J|): petrel-ctrl "
          f"{err_ours:.1e}, python-control {err_pc:.1e}")
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
