"""Benchmark: MPC solve time per step for horizons 20/40/60, in the same run as (a) the
identical QP through CVXPY (parametrised, OSQP, same tolerances) and (b) python-control's
``control.optimal`` MPC for a few steps; the wall time of a 600 s closed-loop cruise
at 10 Hz; and the MPC build time with the sparse KKT factorisation against the dense solve
it replaced, quiet and with two BLAS-busy processes loading the cores.  Each three times:
as the controller runs by default (the QP's exact unconstrained optimum when it meets every
bound, else the active-set iteration, else OSQP), with OSQP on every step, and with the
second QP backend, DAQP on the condensed QP, for the constrained steps (``[mpc] qp_backend
= "daqp"``).  Its last line is one JSON object with median_ms_n40, ratio_vs_cvxpy and
ratio_vs_python_control (default), the same with ``_osqp_only`` and ``_daqp``, the p99 and
max at horizon 40, and the closed-loop wall times (ratios > 1: petrel-ctrl is faster).

    python analyses/bench_mpc.py [--quick]

CVXPY is a benchmark-only dependency (``pip install -e ".[bench]"``); without it its
ratio is null.  A benchmark, not a test: the machine is shared, so read the ratios.
"""

from __future__ import annotations

import argparse
import json
import time
import warnings

import numpy as np

from petrel_ctrl import autopilots
from petrel_ctrl import closed_loop as cl
from petrel_ctrl import params
from petrel_ctrl.control import mpc
from petrel_ctrl.scenario import load_scenario


def _autopilot(v, sc, horizon=40, shortcut=True, backend="osqp"):
    a = autopilots.mpc_autopilot(v, sc, mpc.MPCWeights(horizon=horizon))
    for M in a.mpcs.values():
        M.shortcut = shortcut
        M.use_backend(backend)
    return a


def _recorded_run(v, sc, horizon, duration, shortcut, backend="osqp"):
    a = _autopilot(v, sc, horizon, shortcut, backend)
    M = a.mpcs["cruise"]
    seen = []
    solve = M.solve

    def record(x0, up, d, r, y_shift=None):
        # a level cruise: the depth reference stays at the trim's (y_shift None), so the
        # recorded QPs are the ones the other solvers are timed on
        out = solve(x0, up, d, r, y_shift)
        seen.append((x0.copy(), up.copy(), d.copy(), r.copy()))
        return out

    M.solve = record
    t0 = time.perf_counter()
    cl.run(v, sc, a, duration=duration)
    return a, M, seen, time.perf_counter() - t0


def _cvxpy_times(M, seen, n):
    try:
        import cvxpy as cp
    except ImportError:
        return None
    P, q, A, l, u = M.qp_matrices(*seen[0])
    # The same QP as a CVXPY user would write it: the dynamics as equalities, and only the
    # finite side of each inequality row (the pattern is fixed; the values are parameters).
    n_eq = M._n_eq
    A = A.tocsr()
    Aeq, Ain = A[:n_eq], A[n_eq:]
    fin_l, fin_u = np.isfinite(l[n_eq:]), np.isfinite(u[n_eq:])
    z = cp.Variable(M.nz)
    qp, beq = cp.Parameter(M.nz), cp.Parameter(n_eq)
    lp, up = cp.Parameter(int(fin_l.sum())), cp.Parameter(int(fin_u.sum()))
    prob = cp.Problem(cp.Minimize(0.5 * cp.quad_form(z, cp.psd_wrap(P)) + qp @ z),
                      [Aeq @ z == beq, Ain[fin_l] @ z >= lp, Ain[fin_u] @ z <= up])

    def set_values(args):
        _, q_, _, l_, u_ = M.qp_matrices(*args)
        qp.value, beq.value = q_, l_[:n_eq]
        lp.value, up.value = l_[n_eq:][fin_l], u_[n_eq:][fin_u]

    # Two settings, the faster kept (a conservative ratio): ours exactly (CVXPY passes them
    # through), and OSQP's defaults at our tolerances (CVXPY's own reformulation may suit
    # the default scaling and polishing better than ours).
    keys = ("eps_abs", "eps_rel", "polishing", "scaling", "max_iter", "check_termination")
    configs = {"our settings": {k: mpc.OSQP_SETTINGS[k] for k in keys},
               "OSQP defaults at our tolerances": {k: mpc.OSQP_SETTINGS[k] for k in ("eps_abs", "eps_rel", "max_iter")}}
    best = None
    for label, opts in configs.items():
        times, inaccurate = [], 0
        for args in seen[:n]:
            set_values(args)
            t0 = time.perf_counter()
            with warnings.catch_warnings():  # counted below instead of one warning per solve
                warnings.simplefilter("ignore", UserWarning)
                prob.solve(solver=cp.OSQP, warm_start=True, **opts)
            times.append(time.perf_counter() - t0)
            inaccurate += prob.status != cp.OPTIMAL
        times = np.array(times)
        print(f"  CVXPY+OSQP, {label}: median {1e3 * np.median(times):.2f} ms, "
              f"{inaccurate} of {len(times)} not optimal")
        if best is None or np.median(times) < np.median(best):
            best = times
    return best


def _dense_kkt(K, rhs):
    """The KKT solve as it was before the sparse factorisation: dense, symmetric, BLAS."""
    import scipy.linalg

    return scipy.linalg.solve(K.toarray(), rhs, assume_a="sym")


def _burners(n: int) -> list:
    """n background processes keeping the cores busy with BLAS work (a loaded machine)."""
    import subprocess
    import sys

    code = "import numpy as np\na = np.random.rand(600, 600)\nwhile True: a = a @ a / 600.0"
    return [subprocess.Popen([sys.executable, "-c", code]) for _ in range(n)]


def _build_times(v, sc, repeats: int) -> dict:
    """MPC build time [s] at horizon 40, sparse (now) and dense (before) KKT solve, each
    quiet and with two BLAS-busy processes on the machine, median of ``repeats``."""
    out = {}
    original = mpc.active_set.solve_kkt

    def timed(solver) -> float:
        mpc.active_set.solve_kkt = solver
        try:
            ts = []
            for _ in range(repeats):
                t0 = time.perf_counter()
                autopilots.mpc_autopilot(v, sc, mpc.MPCWeights(horizon=40))
                ts.append(time.perf_counter() - t0)
            return float(np.median(ts))
        finally:
            mpc.active_set.solve_kkt = original

    autopilots.mpc_autopilot(v, sc)  # warm the trim and linearisation caches
    for load in ("quiet", "loaded"):
        procs = _burners(2) if load == "loaded" else []
        try:
            time.sleep(0.5 if procs else 0.0)
            for label, solver in (("sparse", original), ("dense", _dense_kkt)):
                out[f"build_s_{label}_{load}"] = timed(solver)
        finally:
            for p in procs:
                p.kill()
                p.wait()
        print(f"  MPC build, horizon 40, {load}: sparse KKT {out[f'build_s_sparse_{load}']:.3f} s, "
              f"dense KKT (before) {out[f'build_s_dense_{load}']:.3f} s: "
              f"{out[f'build_s_dense_{load}'] / out[f'build_s_sparse_{load}']:.1f}x")
    return out


def _python_control_times(M, steps, horizon):
    import control
    import control.optimal as opt

    m = M.model
    sys = control.ss(m.A, m.B, np.eye(M.nx), 0, dt=m.h)
    Qx, Ru = M.Qx, np.diag(np.array([1.0, 1.0, 1.0]))
    cost = opt.quadratic_cost(sys, Qx, Ru)
    cons = [opt.input_range_constraint(sys, m.u_lo, m.u_hi)]
    T = np.arange(horizon) * m.h
    times = []
    x0 = np.zeros(M.nx)
    x0[list(m.states).index("z")] = 20.0 / m.s_x[list(m.states).index("z")]
    for _ in range(steps):
        t0 = time.perf_counter()
        res = opt.solve_ocp(sys, T, x0, cost, cons, print_summary=False)
        times.append(time.perf_counter() - t0)
        x0 = m.A @ x0 + m.B @ res.inputs[:, 0]
    return np.array(times)


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="short runs, a few comparison steps")
    args = ap.parse_args(argv)
    v = params.load()
    sc = load_scenario("cruise_depth_heading")
    duration = 30.0 if args.quick else 120.0
    out: dict = {}
    print("MPC build (target < 0.3 s with the cores loaded)")
    out.update(_build_times(v, sc, 2 if args.quick else 5))
    # the default (unconstrained optimum, active set, OSQP); OSQP every step; the default
    # path with DAQP for the constrained steps ([mpc] qp_backend = "daqp")
    modes = {"": (True, "osqp"), "_osqp_only": (False, "osqp"), "_daqp": (True, "daqp")}
    titles = {"": "default (the QP's unconstrained optimum when no bound is active, else the active set, else OSQP)",
              "_osqp_only": "OSQP every step",
              "_daqp": "qp_backend daqp (the unconstrained optimum, else DAQP on the condensed QP)"}
    M40, seen40 = None, None
    for suffix, (shortcut, backend) in modes.items():
        print(titles[suffix])
        for N in (20, 40, 60):
            a, M, seen, _ = _recorded_run(v, sc, N, duration, shortcut, backend)
            st = np.array(a.solve_times) * 1e3
            it = np.array([i for i in a.iters if i > 0] or [0])  # OSQP's, where it ran
            out[f"n{N}{suffix}"] = {"median_ms": float(np.median(st)), "p95_ms": float(np.percentile(st, 95)),
                                    "p99_ms": float(np.percentile(st, 99)), "max_ms": float(st.max()),
                                    "daqp_steps": a.counts["solved_daqp"], "median_iterations": float(np.median(it)),
                                    "not_solved": a.counts["not_solved"],
                                    "unconstrained_steps": a.counts["solved_unconstrained"],
                                    "active_set_steps": a.counts["solved_active_set"], "steps": a.counts["steps"]}
            print(f"  horizon {N}: solve median {np.median(st):.3f} ms, p95 {np.percentile(st, 95):.2f}, "
                  f"p99 {np.percentile(st, 99):.2f}, max {st.max():.1f}; OSQP iterations median {np.median(it):.0f}; "
                  f"unconstrained optimum {a.counts['solved_unconstrained']}, active set "
                  f"{a.counts['solved_active_set']}, DAQP {a.counts['solved_daqp']} of {a.counts['steps']} steps; "
                  f"not solved {a.counts['not_solved']}")
            if N == 40 and suffix == "":
                M40, seen40 = M, seen
    # the whole recorded sequence (quiet cruise, the depth step riding the pitch bound, the
    # heading change): which QPs are compared moves the ratio
    n_cmp = 20 if args.quick else len(seen40)
    t_ours = {}
    for suffix, (shortcut, backend) in modes.items():
        fresh = mpc.LinearMPC(M40.model, M40.weights, dict(M40.settings), shortcut=shortcut,
                              slack_unit=M40.slack_unit, backend=backend)
        tt = []
        for s_ in seen40[:n_cmp]:
            t0 = time.perf_counter()
            fresh.solve(*s_)
            tt.append(time.perf_counter() - t0)
        t_ours[suffix] = np.array(tt)
    t_cvx = _cvxpy_times(M40, seen40, n_cmp)
    ratios = {}
    for suffix in modes:
        r = None if t_cvx is None else float(np.median(t_cvx) / np.median(t_ours[suffix]))
        ratios[suffix] = r
        if r is not None:
            q = t_cvx / t_ours[suffix]
            print(f"same {n_cmp} QPs (horizon 40), {titles[suffix].split(' (')[0]}: petrel-ctrl "
                  f"{1e3 * np.median(t_ours[suffix]):.3f} ms median (with vector updates), CVXPY+OSQP "
                  f"{1e3 * np.median(t_cvx):.2f} ms: ratio {r:.1f}x (per QP: median {np.median(q):.1f}x, "
                  f"range {np.min(q):.1f}-{np.max(q):.1f}x)")
    if t_cvx is None:
        print("CVXPY not installed (pip install -e '.[bench]'): no CVXPY ratio")
    steps = 1 if args.quick else 5  # each python-control step is seconds
    t_pc = _python_control_times(M40, steps, 40)
    ratio_pc = float(np.median(t_pc) / np.median(t_ours[""]))
    ratio_pc_osqp = float(np.median(t_pc) / np.median(t_ours["_osqp_only"]))
    print(f"python-control optimal.solve_ocp (horizon 40, input bounds only, SLSQP): "
          f"{1e3 * np.median(t_pc):.0f} ms a step over {steps} steps: ratio {ratio_pc:.0f}x "
          f"({ratio_pc_osqp:.0f}x against OSQP every step)")
    T = 30.0 if args.quick else 600.0
    walls = {}
    for suffix, (shortcut, backend) in modes.items():
        a = _autopilot(v, sc, 40, shortcut, backend)
        t0 = time.perf_counter()
        cl.run(v, sc, a, duration=T)
        walls[suffix] = time.perf_counter() - t0
        print(f"closed loop {T:.0f} s at 10 Hz (cruise depth + heading), "
              f"{titles[suffix].split(' (')[0]}: {walls[suffix]:.1f} s wall (target < 10 s for 600 s)")
    out.update({"median_ms_n40": out["n40"]["median_ms"], "ratio_vs_cvxpy": ratios[""],
                "ratio_vs_python_control": ratio_pc,
                "median_ms_n40_osqp_only": out["n40_osqp_only"]["median_ms"],
                "ratio_vs_cvxpy_osqp_only": ratios["_osqp_only"],
                "ratio_vs_python_control_osqp_only": ratio_pc_osqp,
                f"closed_loop_{T:.0f}s_wall_s": walls[""], f"closed_loop_{T:.0f}s_wall_s_osqp_only": walls["_osqp_only"],
                "p99_ms_n40": out["n40"]["p99_ms"], "max_ms_n40": out["n40"]["max_ms"],
                "p99_ms_n40_daqp": out["n40_daqp"]["p99_ms"], "max_ms_n40_daqp": out["n40_daqp"]["max_ms"],
                f"closed_loop_{T:.0f}s_wall_s_daqp": walls["_daqp"]})
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
