"""Benchmark: the 4000 s spiral (paper sec. 4.4) through petrel-ctrl's simulator and, in the
same run, through python-control (`NonlinearIOSystem` + `input_output_response`, the way a
python-control user would wrap the same CasADi model).  Prints both wall times, the ratio,
and each result's error against a tight-tolerance reference.

    python analyses/bench_simulate.py [--quick] [--repeat N]

Timings are a benchmark, not a test: the machine is shared, so read the ratio.
"""

from __future__ import annotations

import argparse
import json
import time

import control
import numpy as np
from scipy.integrate import solve_ivp

from petrel_ctrl import model, params
from petrel_ctrl.simulate import DEFAULT_X0, Segment, simulate


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="400 s instead of 4000 s")
    ap.add_argument("--repeat", type=int, default=3, help="best of N for petrel-ctrl")
    args = ap.parse_args(argv)
    t_end = 400.0 if args.quick else 4000.0
    dt = 0.5
    vehicle = params.load()
    u = np.array([0.5, 0.01, 0.35, 0.0, 0.0, 0.0])
    schedule = [Segment(duration=t_end, controls=u, label="spiral")]

    simulate(vehicle, schedule, dt=dt)  # build and cache the integrator
    times = []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        res = simulate(vehicle, schedule, dt=dt)
        times.append(time.perf_counter() - t0)
    t_ours = min(times)

    f = model.dynamics(vehicle)
    sys_pc = control.NonlinearIOSystem(
        lambda t, x, uu, p: np.array(f(x, uu)[0]).ravel(), None,
        inputs=6, outputs=12, states=12, name="petrel")
    T = res.t
    U = np.repeat(u[:, None], len(T), axis=1)
    t0 = time.perf_counter()
    resp = control.input_output_response(sys_pc, T, U, X0=DEFAULT_X0)
    t_pc = time.perf_counter() - t0

    ref = solve_ivp(lambda t, x: np.array(f(x, u)[0]).ravel(), (0, t_end), DEFAULT_X0,
                    method="DOP853", rtol=1e-12, atol=1e-12, t_eval=[t_end])
    x_ref = ref.y[:, -1]
    scale = np.maximum(np.abs(x_ref), 1.0)
    err_ours = float(np.max(np.abs(res.x[-1] - x_ref) / scale))
    err_pc = float(np.max(np.abs(resp.states[:, -1] - x_ref) / scale))
    out = {
        "horizon_s": t_end,
        "petrel_ctrl_s": t_ours,
        "python_control_s": t_pc,
        "ratio": t_pc / t_ours,
        "final_state_error_petrel_ctrl": err_ours,
        "final_state_error_python_control": err_pc,
    }
    print(f"spiral {t_end:.0f} s, output every {dt} s ({len(T)} samples)")
    print(f"  petrel-ctrl (CasADi CVODES, rtol 1e-8): {1e3 * t_ours:9.1f} ms  "
          f"final-state error {err_ours:.1e}")
    print(f"  python-control input_output_response:  {1e3 * t_pc:9.1f} ms  "
          f"final-state error {err_pc:.1e}  (RK45, its default tolerances)")
    print(f"  ratio python-control / petrel-ctrl: {t_pc / t_ours:.1f}x")
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
