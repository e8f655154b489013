"""Identification from time series by multiple shooting.

A series is sampled at times t_0..t_N with the controls applied over each interval (held,
Table 3 units) and measured channels (:data:`CHANNELS`), each with a one-sigma noise.  The
unknowns are the free parameters, the initial state (its measured or dynamically relevant
components; north and east position, and the heading when it is not measured, are
ignorable) and the state at every sample; the constraints are the shooting conditions
x_{k+1} = Phi(x_k, u_k; p), Phi an RK4 step of the model (``substeps`` a sample); the
objective the squared weighted residuals of every measured sample.  IPOPT, exact
derivatives; the uncertainty of the parameters accounts for that of the initial state
(:func:`petrel_ctrl.identify.fit.uncertainty`).

:func:`simulate_series` makes a synthetic series from a parameter set (the same RK4, so a
noiseless series is reproduced exactly at the true parameters).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import casadi as ca
import numpy as np

from ..errors import InputError
from ..model import N_STATES, symbolic_rhs
from ..params import Vehicle
from ..signals import STATE_INDEX
from .fit import FitResult, _scale, bounds_of, uncertainty
from .observations import CHANNELS, Series, SteadyCase
from .steady import parameter_value, solve_steady, steady_functions, symbolic_vehicle

__all__ = ["simulate_series", "fit_series", "steady_start"]

def _step_function(vehicle: Vehicle, keys: Sequence[str], dt: float, substeps: int) -> ca.Function:
    """Phi(x, u, p): RK4 over one sample of the 12-state model with free parameters p."""
    vs, p = symbolic_vehicle(vehicle, keys)
    x, u = ca.SX.sym("x", N_STATES), ca.SX.sym("u", 6)
    f = ca.Function("f", [x, u, p], [symbolic_rhs(vs, x, u)[0]])
    h = dt / substeps
    xk = x
    for _ in range(substeps):
        k1 = f(xk, u, p)
        k2 = f(xk + h / 2 * k1, u, p)
        k3 = f(xk + h / 2 * k2, u, p)
        k4 = f(xk + h * k3, u, p)
        xk = xk + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return ca.Function("Phi", [x, u, p], [xk])


def _channel(x: ca.SX | np.ndarray, c: str):
    i = STATE_INDEX
    if c == "z":
        return x[i["z"]]
    if c == "speed":
        return ca.sqrt(x[0] ** 2 + x[1] ** 2 + x[2] ** 2) if isinstance(x, ca.SX) else float(np.linalg.norm(x[:3]))
    return x[i[{"theta_deg": "theta", "phi_deg": "phi", "psi_deg": "psi"}[c]]] * 180 / math.pi


def _substeps(dt: float) -> int:
    # RK4 steps of at most 0.25 s: the fastest mode (roll rate, 0.25 s) at |lambda h| <= 1
    return max(1, math.ceil(dt / 0.25 - 1e-9))


def simulate_series(vehicle: Vehicle, x0: np.ndarray, t: np.ndarray, controls: np.ndarray,
                    sigma: Mapping[str, float], *, seed: int | None = None, name: str = "synthetic") -> Series:
    """A series of ``vehicle`` from ``x0`` (12,) under ``controls`` (held), the channels of
    ``sigma`` with Gaussian noise of those sigmas (``seed`` None: noiseless)."""
    dt = float(t[1] - t[0])
    Phi = _step_function(vehicle, (), dt, _substeps(dt))
    X = [np.asarray(x0, dtype=float)]
    for k in range(len(t) - 1):
        X.append(np.array(Phi(X[-1], controls[k], ca.DM(0, 1))).ravel())
    rng = np.random.default_rng(seed) if seed is not None else None
    ch = {}
    for c, s in sigma.items():
        y = np.array([_channel(x, c) for x in X])
        ch[c] = (y + (s * rng.standard_normal(len(y)) if rng is not None else 0.0), float(s))
    return Series(name, np.asarray(t, dtype=float), np.asarray(controls, dtype=float), ch)


def steady_start(vehicle: Vehicle, controls: Sequence[float], depth: float = 0.0) -> np.ndarray:
    """The full state (12,) of ``vehicle`` in steady motion at ``controls``, at ``depth`` [m]
    (heading and position 0): a series' natural start."""
    F, _ = steady_functions(vehicle, ())
    st = solve_steady(vehicle, SteadyCase("start", tuple(float(c) for c in controls), ()), F, np.zeros(0))
    x0 = np.zeros(N_STATES)
    x0[:8] = st
    x0[STATE_INDEX["z"]] = depth
    return x0


def _initial_guess(vehicle: Vehicle, s: Series, keys: Sequence[str], p0: np.ndarray) -> np.ndarray:
    """x0: the steady motion at the first controls (nominal parameters), with the measured
    depth and heading."""
    F, _ = steady_functions(vehicle, keys)
    st = solve_steady(vehicle, SteadyCase(s.name, tuple(s.controls[0]), ()), F, p0)
    x0 = np.zeros(N_STATES)
    x0[:8] = st
    if "z" in s.channels:
        x0[STATE_INDEX["z"]] = s.channels["z"][0][0]
    if "psi_deg" in s.channels:
        x0[STATE_INDEX["psi"]] = math.radians(s.channels["psi_deg"][0][0])
    return x0


def _free_initial_state(s: Series, x0g: np.ndarray) -> tuple[ca.MX, ca.MX, np.ndarray]:
    """A series' initial state as unknowns: every component but the ignorable positions
    (and psi unless measured), the rest held at the guess ``x0g``: (x0 expression, its free
    symbols, their guess)."""
    fixed = {STATE_INDEX["x"], STATE_INDEX["y"]} | ({STATE_INDEX["psi"]} if "psi_deg" not in s.channels else set())
    free = [i for i in range(N_STATES) if i not in fixed]
    x0_free = ca.MX.sym(f"x0[{s.name}]", len(free))
    sel = np.zeros((N_STATES, len(free)))
    for j, i in enumerate(free):
        sel[i, j] = 1.0
    const = np.where(np.isin(np.arange(N_STATES), list(fixed)), x0g, 0.0)
    return ca.mtimes(ca.DM(sel), x0_free) + ca.DM(const), x0_free, x0g[free]


def _nominal_run(vehicle: Vehicle, s: Series, x0g: np.ndarray) -> np.ndarray:
    """The starting model's run from the guess through the series' controls, for the
    states' initial values (column by column, as ``ca.vec`` of the state matrix)."""
    Phi0 = _step_function(vehicle, (), s.dt, _substeps(s.dt))
    xg = [x0g]
    for k in range(len(s.t) - 1):
        xg.append(np.array(Phi0(xg[-1], s.controls[k], ca.DM(0, 1))).ravel())
    return np.array(xg[1:]).ravel()


def fit_series(vehicle: Vehicle, series: Sequence[Series], keys: Sequence[str], *,
               bounds: Mapping[str, tuple[float, float]] | None = None) -> FitResult:
    """Fit ``keys`` to time series by multiple shooting (module docstring).  The result's
    residual rows are the measured channels' RMS normalised residuals per series."""
    keys = tuple(keys)
    if not keys or not series:
        raise InputError("fit_series: needs free parameters and at least one series")
    p0 = np.array([parameter_value(vehicle, k) for k in keys])
    sc = _scale(p0)
    lo, hi = bounds_of(keys, p0, sc, bounds)
    # MX with the step as a mapped function call: the RK4 is not expanded into every interval
    th = ca.MX.sym("theta", len(keys))
    p = ca.DM(p0) + ca.DM(sc) * th
    nuis, nuis0, states, states0, g, res, meta = [], [], [], [], [], [], []
    xs = ca.SX.sym("x", N_STATES)
    for s in series:
        Phi = _step_function(vehicle, keys, s.dt, _substeps(s.dt))
        x0g = _initial_guess(vehicle, s, keys, p0)
        x0, x0_free, x0_free_guess = _free_initial_state(s, x0g)
        nuis.append(x0_free)
        nuis0.append(x0_free_guess)
        N = len(s.t) - 1
        Xs = ca.MX.sym(f"X[{s.name}]", N_STATES, N)
        states.append(ca.vec(Xs))
        states0.append(_nominal_run(vehicle, s, x0g))
        Xall = ca.horzcat(x0, Xs)
        g.append(ca.vec(Xs - Phi.map(N)(Xall[:, :N], ca.DM(s.controls[:N].T), ca.repmat(p, 1, N))))
        chans = list(s.channels)
        Ych = ca.Function("Y", [xs], [ca.vertcat(*[_channel(xs, c) for c in chans])]).map(N + 1)
        Yall = Ych(Xall)  # (n_channels, N + 1)
        for j, c in enumerate(chans):
            y, sig = s.channels[c]
            res.append((Yall[j, :].T - ca.DM(y)) / sig)
            meta += [(s.name, c)] * (N + 1)
    k_par, n_nuis = len(keys), sum(v.numel() for v in nuis)
    W = ca.vertcat(th, *nuis, *states)
    r = ca.vertcat(*res)
    G = ca.vertcat(*g)
    solver = ca.nlpsol("fit_series", "ipopt", {"x": W, "f": 0.5 * ca.sumsqr(r), "g": G},
                       {"ipopt.print_level": 0, "print_time": False, "ipopt.tol": 1e-10, "ipopt.max_iter": 300,
                        "ipopt.sb": "yes"})
    n_states = sum(v.numel() for v in states)
    w0 = np.concatenate([np.zeros(k_par), *nuis0, *states0])
    lbx = np.r_[lo, -np.inf * np.ones(n_nuis + n_states)]
    ubx = np.r_[hi, np.inf * np.ones(n_nuis + n_states)]
    sol = solver(x0=w0, lbx=lbx, ubx=ubx, lbg=0.0, ubg=0.0)
    stats = solver.stats()
    wopt = np.array(sol["x"]).ravel()
    theta = wopt[:k_par]
    Jr = ca.Function("Jr", [W], [ca.jacobian(r, W)])(wopt).sparse()
    Jg = ca.Function("Jg", [W], [ca.jacobian(G, W)])(wopt).sparse()
    import scipy.sparse.linalg as spla
    kk = k_par + n_nuis
    Gs, Gt = Jg[:, kk:].tocsc(), Jg[:, :kk].toarray()
    ds = -spla.splu(Gs).solve(Gt)
    A = Jr[:, :kk].toarray() + Jr[:, kk:] @ ds
    se, corr, sv, unid = uncertainty(A, keys, sc, n_nuisance=n_nuis)
    rv = np.array(ca.Function("r", [W], [r])(wopt)).ravel()
    rows = []
    for s in series:
        for c in s.channels:
            m = [v for v, (n_, c_) in zip(rv, meta) if n_ == s.name and c_ == c]
            rows.append({"case": s.name, "quantity": c, "unit": CHANNELS[c], "samples": len(m),
                         "rms_normalised_residual": float(np.sqrt(np.mean(np.square(m))))})
    chi2 = float(np.sum(rv**2))
    n = len(rv)
    tol = 1e-6 * np.maximum(hi - lo, 1e-12)
    at_bound = tuple(key for key, t_, a, b, tl in zip(keys, theta, lo, hi, tol) if t_ - a < tl or b - t_ < tl)
    return FitResult(keys, p0, p0 + sc * theta, se, corr, sv, unid, rows, chi2, chi2 + 2 * k_par,
                     chi2 + k_par * math.log(n), n, bool(stats.get("success", False)),
                     str(stats.get("return_status", "")), {}, at_bound)
