"""Exact linearisation at a trim point into named python-control state-space models.

A and B are CasADi's exact Jacobians of the model at (x*, u*); C and D map to the kept
states and to the named outputs (speed, attack angle, sideslip, glide-path angle) and the
depth rate.  Ignorable states can be dropped: x and y never feed back, psi does not either
(the dynamics are invariant under a change of heading), and z never does in this model (no
depth-dependent term), so dropping z leaves A's other columns unchanged.

At a straight trim the model splits into a longitudinal part (u, w, q, theta, z |
m0, lp, n, delta_h) and a lateral part (v, p, r, phi, psi | gamma_r, delta_v);
:func:`split` returns both with a number saying how strong the neglected coupling is.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass

import casadi as ca
import control
import numpy as np

from .errors import InputError
from .model import N_CONTROLS, dynamics, dynamics_with_actuators
from .signals import CONTROL_NAMES, STATE_NAMES
from .trim import TrimPoint
from .validate import finite_real

__all__ = [
    "LONGITUDINAL_STATES",
    "LONGITUDINAL_INPUTS",
    "LATERAL_STATES",
    "LATERAL_INPUTS",
    "EXTRA_OUTPUTS",
    "jacobians",
    "linearize",
    "Split",
    "split",
    "DT_RANGE",
]

#: Sample times accepted for a discrete model [s]: from a fast servo loop to a slow glide
#: supervisor; beyond them the zero-order hold is meaningless or overflows.
DT_RANGE = (1e-3, 100.0)

LONGITUDINAL_STATES = ("u", "w", "q", "theta", "z")
LONGITUDINAL_INPUTS = ("m0", "lp", "n", "delta_h")
LATERAL_STATES = ("v", "p", "r", "phi", "psi")
LATERAL_INPUTS = ("gamma_r", "delta_v")
#: Outputs besides the kept states: the model's named outputs and the depth rate [m/s].
EXTRA_OUTPUTS = ("speed", "alpha", "beta", "path_angle", "depth_rate")


@functools.lru_cache(maxsize=32)
def _jacobian_function(vehicle, actuators: bool) -> ca.Function:
    f = dynamics_with_actuators(vehicle) if actuators else dynamics(vehicle)
    nx = f.size1_in(0)
    x, u = ca.SX.sym("x", nx), ca.SX.sym("u", N_CONTROLS)
    out = f(x, u)
    xdot = out[0]
    # named outputs (speed, alpha, beta, path_angle) and the depth rate z_dot
    y = ca.vertcat(out[1], out[2], out[3], out[4], xdot[11])
    return ca.Function("jacobians", [x, u], [ca.jacobian(xdot, x), ca.jacobian(xdot, u),
                                        ca.jacobian(y, x), ca.jacobian(y, u)],
                       ["x", "u"], ["A", "B", "Cy", "Dy"])


def jacobians(tp: TrimPoint, actuators: bool = False) -> tuple[np.ndarray, ...]:
    """Exact (A, B, Cy, Dy) of the full model at a trim point.

    ``A`` (12, 12) or (18, 18) with actuators, ``B`` (.., 6); ``Cy``/``Dy`` are the
    Jacobians of :data:`EXTRA_OUTPUTS`.
    """
    x = tp.x if not actuators else np.r_[tp.x, tp.u]
    return tuple(np.array(m) for m in _jacobian_function(tp.vehicle, actuators)(x, tp.u))


def linearize(
    tp: TrimPoint,
    *,
    drop: Sequence[str] = ("x", "y"),
    actuators: bool = False,
    states: Sequence[str] | None = None,
    inputs: Sequence[str] | None = None,
    outputs: Sequence[str] | None = None,
    dt: float | None = None,
    name: str | None = None,
) -> control.StateSpace:
    """Linear model at a trim point, in deviation variables (x - x*, u - u*).

    Parameters
    ----------
    tp : TrimPoint
    drop : sequence of str
        States to leave out (default the ignorable positions x, y).  Only states that
        do not feed back may be dropped (x, y, psi, z in this model).
    actuators : bool
        Include the six first-order actuator states ``<control>_actual``; the inputs
        are then the commands.
    states, inputs : sequence of str, optional
        Keep only these states / inputs (a sub-model; e.g. :data:`LONGITUDINAL_STATES`).
    outputs : sequence of str, optional
        Output names among the kept states and :data:`EXTRA_OUTPUTS`; default all.
    dt : float, optional
        Sample time [s]: return the zero-order-hold discretisation.
    name : str, optional

    Returns
    -------
    control.StateSpace
        With state, input and output names; units those of :mod:`petrel_ctrl.signals`
        (SI, radians; n in rev/s).
    """
    A, B, Cy, Dy = jacobians(tp, actuators)
    all_states = list(STATE_NAMES) + ([f"{n}_actual" for n in CONTROL_NAMES] if actuators else [])
    for n in drop:
        if n not in STATE_NAMES:
            raise InputError(f"drop: unknown state {n!r}; expected among {STATE_NAMES}")
        i = STATE_NAMES.index(n)
        others = [j for j in range(len(all_states)) if all_states[j] not in drop]
        if np.any(np.abs(A[others, i]) > 1e-12):
            raise InputError(f"drop: state {n!r} feeds back into the dynamics at this trim; keep it")
    keep = [s for s in all_states if s not in drop]
    if states is not None:
        unknown = sorted(set(states) - set(keep))
        if unknown:
            raise InputError(f"states: {unknown} are not among the kept states {keep}")
        keep = [s for s in keep if s in states]
    ix = [all_states.index(s) for s in keep]
    in_names = list(CONTROL_NAMES) if inputs is None else list(inputs)
    unknown = sorted(set(in_names) - set(CONTROL_NAMES))
    if unknown:
        raise InputError(f"inputs: unknown {unknown}; expected among {CONTROL_NAMES}")
    iu = [CONTROL_NAMES.index(n) for n in in_names]
    out_names = keep + list(EXTRA_OUTPUTS) if outputs is None else list(outputs)
    C, D = _output_rows(out_names, keep, all_states, Cy, Dy)
    C, D = C[:, ix], D[:, iu]
    sys = control.ss(A[np.ix_(ix, ix)], B[np.ix_(ix, iu)], C, D, states=keep, inputs=in_names,
                     outputs=out_names, name=name or f"petrel_{tp.kind}")
    if dt is not None:
        lo, hi = DT_RANGE
        dt = finite_real("dt", dt, lo=lo, hi=hi, unit="s")
        # python-control names may not contain '.': the sample time goes in as milliseconds
        sys = sys.sample(float(dt), method="zoh",
                         name=(name or f"petrel_{tp.kind}") + f"_zoh{round(dt * 1e3)}ms")
    bad = [k for k in ("A", "B", "C", "D") if not np.all(np.isfinite(getattr(sys, k)))]
    if bad:  # e.g. an actuator time constant so small that 1/tau overflows
        raise InputError(f"the linear model at this {tp.kind} trim has non-finite entries in {bad} "
                         f"(actuators={actuators}, dt={dt}); check the parameter set's time constants")
    return sys


def _output_rows(out_names: Sequence[str], keep: Sequence[str], all_states: Sequence[str], Cy: np.ndarray,
                 Dy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """C and D rows (over every state and control) of the named outputs: a kept state
    itself, or one of :data:`EXTRA_OUTPUTS` (``Cy``, ``Dy``)."""
    C_rows, D_rows = [], []
    for o in out_names:
        if o in keep:
            row = np.zeros(len(all_states))
            row[list(all_states).index(o)] = 1.0
            C_rows.append(row)
            D_rows.append(np.zeros(N_CONTROLS))
        elif o in EXTRA_OUTPUTS:
            C_rows.append(Cy[EXTRA_OUTPUTS.index(o)])
            D_rows.append(Dy[EXTRA_OUTPUTS.index(o)])
        else:
            raise InputError(f"outputs: {o!r} is neither a kept state {list(keep)} nor one of {EXTRA_OUTPUTS}")
    return np.array(C_rows), np.array(D_rows)


@dataclass(frozen=True)
class Split:
    """Longitudinal and lateral sub-models and the strength of their coupling.

    Attributes
    ----------
    longitudinal, lateral : control.StateSpace
    coupling : float
        ||off-diagonal blocks of [A B]||_F / ||diagonal blocks||_F: 0 when decoupled.
    eigenvalue_shift : float
        Largest distance from an eigenvalue of the coupled model to the nearest one of
        the two sub-models, relative to max(1, |lambda|) [-].
    """

    longitudinal: control.StateSpace
    lateral: control.StateSpace
    coupling: float
    eigenvalue_shift: float


def split(tp: TrimPoint, *, drop_heading: bool = True) -> Split:
    """Split the linear model into longitudinal and lateral parts (see module docstring).

    With ``drop_heading`` (default) psi and z are left out of the sub-models (they are
    pure integrators that do not feed back); the coupling is measured on the rest.
    """
    lon_s = [s for s in LONGITUDINAL_STATES if not (drop_heading and s == "z")]
    lat_s = [s for s in LATERAL_STATES if not (drop_heading and s == "psi")]
    drop = ("x", "y", "psi", "z") if drop_heading else ("x", "y")
    full = linearize(tp, drop=drop)
    names = list(full.state_labels)
    A, B = full.A, full.B
    il = [names.index(s) for s in lon_s]
    ia = [names.index(s) for s in lat_s]
    ul = [CONTROL_NAMES.index(n) for n in LONGITUDINAL_INPUTS]
    ua = [CONTROL_NAMES.index(n) for n in LATERAL_INPUTS]
    diag = np.linalg.norm(np.hstack([A[np.ix_(il, il)], B[np.ix_(il, ul)]])) ** 2 + \
        np.linalg.norm(np.hstack([A[np.ix_(ia, ia)], B[np.ix_(ia, ua)]])) ** 2
    off = np.linalg.norm(np.hstack([A[np.ix_(il, ia)], B[np.ix_(il, ua)]])) ** 2 + \
        np.linalg.norm(np.hstack([A[np.ix_(ia, il)], B[np.ix_(ia, ul)]])) ** 2
    lon = linearize(tp, drop=drop, states=lon_s, inputs=LONGITUDINAL_INPUTS,
                    outputs=lon_s, name=f"petrel_{tp.kind}_lon")
    lat = linearize(tp, drop=drop, states=lat_s, inputs=LATERAL_INPUTS,
                    outputs=lat_s, name=f"petrel_{tp.kind}_lat")
    ev_full = np.linalg.eigvals(A[np.ix_(il + ia, il + ia)])
    ev_split = np.r_[np.linalg.eigvals(lon.A), np.linalg.eigvals(lat.A)]
    shift = max(np.min(np.abs(ev_split - lam)) / max(1.0, abs(lam)) for lam in ev_full)
    return Split(lon, lat, float(np.sqrt(off / diag)), float(shift))

