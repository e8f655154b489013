"""Trim results: a steady motion of the nonlinear model (:class:`TrimPoint`) and a sweep of
them (:class:`Family`)."""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..model import dynamics
from ..params import Vehicle
from ..signals import CONTROL_NAMES, STATE_NAMES

__all__ = ["TRIM_VARIABLES", "RESIDUAL_TOL", "FLOW_ANGLE_MAX", "TrimPoint", "Family"]


TRIM_VARIABLES: tuple[str, ...] = ("u", "v", "w", "phi", "theta", "psi_dot", *CONTROL_NAMES)
RESIDUAL_TOL = 1e-9
#: largest attack or sideslip angle of an accepted trim [rad]: Table 2's derivatives are
#: linear (no stall, docs/model.md sec. 15); the envelope's trims stay below ~12 deg
FLOW_ANGLE_MAX = math.radians(30.0)


@functools.lru_cache(maxsize=32)
def _state_jacobian(vehicle: Vehicle) -> ca.Function:
    """d xdot / d x of the model, exact (for :attr:`TrimPoint.eigenvalues`)."""
    f = dynamics(vehicle)
    x, u = ca.SX.sym("x", f.size1_in(0)), ca.SX.sym("u", f.size1_in(1))
    return ca.Function("A", [x, u], [ca.jacobian(f(x, u)[0], x)])


@dataclass(frozen=True)
class TrimPoint:
    """A steady motion of the nonlinear model.

    Attributes
    ----------
    kind : str
        'cruise', 'glide', 'turn', 'spiral' or 'equilibrium'.
    spec : dict
        What was asked, SI units and radians (e.g. ``{'speed': 1.5, 'm0': 0.0}``).
    x : ndarray, shape (12,)
        State (:data:`STATE_NAMES`); psi = x = y = 0 and z = the requested depth.
    u : ndarray, shape (6,)
        Controls (:data:`CONTROL_NAMES`) [kg, m, rad, rev/s, rad, rad].
    psi_dot : float
        Turn rate [rad/s] (0 for straight motion; + to starboard).
    residual : float
        Scaled residual of the momentum equations (see the module docstring).
    free, fixed : tuple of str
        Trim variables solved for, and those held at given values.
    active_limits : tuple of str
        Controls at a Table 3 limit, as ``'name=min'`` or ``'name=max'`` (a control
        whose limits are equal, one the vehicle lacks, as ``'name=min'``).
    iterations : int
        Solver iterations (IPOPT plus Newton).
    vehicle : Vehicle
        The parameter set it was solved for.
    """

    kind: str
    spec: dict[str, float]
    x: np.ndarray
    u: np.ndarray
    psi_dot: float
    residual: float
    free: tuple[str, ...]
    fixed: tuple[str, ...]
    active_limits: tuple[str, ...]
    iterations: int
    vehicle: Vehicle = field(repr=False)

    @property
    def x_named(self) -> dict[str, float]:
        """State as {name: value}."""
        return {n: float(v) for n, v in zip(STATE_NAMES, self.x)}

    @property
    def u_named(self) -> dict[str, float]:
        """Controls as {name: value}."""
        return {n: float(v) for n, v in zip(CONTROL_NAMES, self.u)}

    @property
    def eigenvalues(self) -> np.ndarray:
        """Eigenvalues [1/s] of the exact linearisation at this trim with the ignorable
        states x, y, z and psi dropped, sorted by real part (their modes, labelled:
        :func:`petrel_ctrl.analysis.modes` of this point)."""
        keep = [i for i, n in enumerate(STATE_NAMES) if n not in ("x", "y", "z", "psi")]
        A = np.array(_state_jacobian(self.vehicle)(self.x, self.u))[np.ix_(keep, keep)]
        ev = np.linalg.eigvals(A)
        return ev[np.lexsort((ev.imag, ev.real))]

    @property
    def outputs(self) -> dict[str, float]:
        """speed [m/s], alpha, beta, path_angle [rad], depth [m] and turn radius [m] (inf if straight)."""
        f = dynamics(self.vehicle)
        out = f(x=self.x, u=self.u)
        d = {n: float(out[n]) for n in ("speed", "alpha", "beta", "path_angle", "depth")}
        v_h = d["speed"] * math.cos(d["path_angle"])
        d["radius"] = v_h / abs(self.psi_dot) if abs(self.psi_dot) > 1e-12 else math.inf
        return d

    @property
    def depth_rate(self) -> float:
        """z_dot [m/s, down positive]: 0 in level cruise, V sin(-gamma) in a glide (the one
        state a steady motion does not hold; round-off below 1e-12 m/s is 0)."""
        zd = float(dynamics(self.vehicle)(x=self.x, u=self.u)["xdot"][STATE_NAMES.index("z")])
        return zd if abs(zd) > 1e-12 else 0.0


@dataclass(frozen=True)
class Family:
    """Trim points along a sweep, solved by continuation.

    ``points[i]`` belongs to ``values[i]``.  Values before the first solvable one are
    listed in ``skipped`` with why; the sweep stops at the first failure after that (the
    edge of the envelope: a control at its limit, or no equilibrium), with
    ``stop_reason`` saying which.
    """

    kind: str
    sweep: str
    values: np.ndarray
    points: tuple[TrimPoint, ...]
    skipped: tuple[tuple[float, str], ...]
    stop_reason: str | None
