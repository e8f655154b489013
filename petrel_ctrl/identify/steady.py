"""Steady motions with free parameters as CasADi symbols.

A steady motion at fixed controls (a straight glide or cruise, a turn, a spiral) has
constant body velocities, rates, roll and pitch: with s = (u, v, w, p, q, r, phi, theta),
the eight equations nu_dot = 0, phi_dot = 0, theta_dot = 0 (heading and position change,
and do not enter).  Its observable quantities (:data:`petrel_ctrl.identify.QUANTITIES`)
are functions of s: speed |nu|, pitch, roll, attack angle atan2(w, u), the path angle and
vertical speed of the NED velocity, and the turn diameter 2 V_h / |psi_dot|.

Free parameters are dotted keys of the parameter file (:data:`FREE_SECTIONS`: the viscous
and propeller coefficients and ``mass.z_w``), replaced by symbols in a copy of the
parameter set that only the model's expressions see.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from collections.abc import Sequence

import casadi as ca
import numpy as np

from ..errors import InputError, TrimError
from ..frames import R_nb, T_euler
from ..hydrodynamics import flow_angles
from ..model import N_STATES, symbolic_rhs
from ..params import Vehicle
from ..simulate import Segment, simulate
from .observations import QUANTITIES, SteadyCase

__all__ = ["FREE_SECTIONS", "FREE_MASS", "symbolic_vehicle", "steady_functions", "solve_steady", "parameter_value"]

#: sections whose every numeric field may be free
FREE_SECTIONS = ("viscous", "propeller")
#: free fields of the mass section (the others enter the mass matrix numerically)
FREE_MASS = ("z_w",)
_N_STEADY = 8


def parameter_value(vehicle: Vehicle, key: str) -> float:
    """The value of a dotted key ('viscous.Z_alpha')."""
    section, _, name = key.partition(".")
    return float(getattr(getattr(vehicle, section), name))


def _check_key(vehicle: Vehicle, key: str) -> None:
    section, _, name = key.partition(".")
    ok = (section in FREE_SECTIONS and name in {f.name for f in dataclasses.fields(getattr(vehicle, section))}) or (
        section == "mass" and name in FREE_MASS)
    if not ok:
        allowed = [f"{s}.{f.name}" for s in FREE_SECTIONS for f in dataclasses.fields(getattr(vehicle, s))]
        raise InputError(f"free parameter {key!r}: not identifiable here; expected one of "
                         f"{allowed + [f'mass.{n}' for n in FREE_MASS]}")


def symbolic_vehicle(vehicle: Vehicle, keys: Sequence[str]) -> tuple[Vehicle, ca.SX]:
    """A copy of ``vehicle`` whose ``keys`` are CasADi symbols, and those symbols (in order).

    The copy bypasses validation (a symbol has no range) and must only be handed to
    :func:`petrel_ctrl.model.symbolic_rhs`."""
    if len(set(keys)) != len(keys):
        raise InputError(f"free parameters {list(keys)}: a key is given twice")
    syms = []
    v = copy.copy(vehicle)
    sections: dict[str, object] = {}
    for key in keys:
        _check_key(vehicle, key)
        section, _, name = key.partition(".")
        sec = sections.setdefault(section, copy.copy(getattr(vehicle, section)))
        s = ca.SX.sym(key)
        object.__setattr__(sec, name, s)
        syms.append(s)
    for section, sec in sections.items():
        object.__setattr__(v, section, sec)
    return v, ca.vertcat(*syms) if syms else ca.SX(0, 1)


def _quantities(s: ca.SX) -> dict[str, ca.SX]:
    """Observable quantities of the steady state s = (u, v, w, p, q, r, phi, theta) (signed),
    from the model's own kinematics (heading 0: none of them depends on it)."""
    phi, theta = s[6], s[7]
    V, alpha, _ = flow_angles(s[0:3])
    v_n = ca.mtimes(R_nb(phi, theta, 0.0), s[0:3])            # NED velocity, z down
    psi_dot = ca.mtimes(T_euler(phi, theta), s[3:6])[2]
    Vh = ca.sqrt(v_n[0] ** 2 + v_n[1] ** 2 + 1e-12)
    return {"speed": V, "pitch_deg": theta * 180 / math.pi, "roll_deg": phi * 180 / math.pi,
            "attack_deg": alpha * 180 / math.pi, "path_angle_deg": ca.atan2(-v_n[2], Vh) * 180 / math.pi,
            "vertical_speed": v_n[2], "turn_diameter": 2 * Vh / ca.sqrt(psi_dot**2 + 1e-30)}


def steady_functions(vehicle: Vehicle, keys: Sequence[str]) -> tuple[ca.Function, ca.Function]:
    """(F, Y): ``F(s, u, p)`` the eight steady-state residuals, ``Y(s)`` the quantities in
    :data:`QUANTITIES` order (signed), for the free parameters ``p`` (``keys``)."""
    vs, p = symbolic_vehicle(vehicle, keys)
    s = ca.SX.sym("s", _N_STEADY)
    u = ca.SX.sym("u", 6)
    x = ca.vertcat(s, ca.SX.zeros(N_STATES - _N_STEADY))
    xdot, _ = symbolic_rhs(vs, x, u)
    F = ca.Function("F", [s, u, p], [xdot[:_N_STEADY]], ["s", "u", "p"], ["residual"])
    qs = _quantities(s)
    Y = ca.Function("Y", [s], [ca.vertcat(*[qs[k] for k in QUANTITIES])], ["s"], ["y"])
    return F, Y


def solve_steady(vehicle: Vehicle, case: SteadyCase, F: ca.Function, p: np.ndarray,
                 guess: np.ndarray | None = None) -> np.ndarray:
    """The steady state s (8,) of ``case`` at parameters ``p``: Newton from ``guess``, or
    from the end of a long open-loop run of the nominal model (600 s under thrust, 4000 s
    gliding), polished by Newton.  Raises :class:`TrimError` naming the case if none."""
    if guess is None:
        thrust = case.controls[3] != 0
        res = simulate(vehicle, [Segment(duration=600.0 if thrust else 4000.0, controls=list(case.controls))],
                       dt=5.0)
        guess = np.asarray(res.x[-1][:_N_STEADY], dtype=float)
    s = ca.SX.sym("s", _N_STEADY)
    G = ca.Function("G", [s], [F(s, list(case.controls), p)])
    rf = ca.rootfinder("rf", "newton", G, {"abstol": 1e-12, "max_iter": 100, "error_on_fail": False})
    sol = np.array(rf(guess)).ravel()
    if not np.all(np.isfinite(sol)) or np.max(np.abs(np.array(G(sol)).ravel())) > 1e-9:
        raise TrimError(f"steady motion of case '{case.name}' (controls {list(case.controls)}): Newton from the "
                        f"{'given guess' if guess is not None else 'end of a long run'} did not converge")
    return sol
