"""The nonlinear 6-DOF model of PETREL as named CasADi functions.

One symbolic definition (docs/model.md sec. 2-8, paper eq. 1-39 with quasi-static internal
masses) serves numeric evaluation, simulation, trim and exact linearisation.

    (M_RB + M_A) nu6_dot = [ P x Omega + F_g+b + F_prop + F_visc + F_A       ]
                           [ Pi x Omega + P x nu + M_g + T_prop + M_visc + M_A ]
    P = m_v (nu + Omega x r_G),  Pi = J_B Omega + m_v r_G x nu          (eq. 25-34)
    eta_dot = [R_nb nu; T(Theta) Omega]                                  (eq. 6-7)

State, control and output names and units: :mod:`petrel_ctrl.signals`.
"""

from __future__ import annotations

import dataclasses
import functools

import casadi as ca

from .actuators import actuator_rates
from .frames import R_nb, T_euler, gravity_dir_b
from .hydrodynamics import (
    V_EPS,
    added_mass_coriolis,
    added_mass_matrix,
    flow_angles,
    propeller_loads,
    restoring_loads,
    viscous_loads,
)
from .mass import M_RB, mass_properties
from .params import Vehicle
from .signals import CONTROL_NAMES, OUTPUT_NAMES, STATE_NAMES

__all__ = [
    "dynamics",
    "dynamics_with_actuators",
    "outputs",
    "dynamics_in_current",
    "current_n",
    "CURRENT_PARAMETERS",
    "kinetic_energy",
    "parametric_dynamics",
    "parametric_key",
    "parametric_values",
    "PARAMETRIC_SECTIONS",
    "symbolic_rhs",
    "N_STATES",
    "N_CONTROLS",
]

N_STATES = len(STATE_NAMES)
N_CONTROLS = len(CONTROL_NAMES)


def _spd_solve(M: ca.SX, b: ca.SX) -> ca.SX:
    """``M \\ b`` for a symmetric positive definite ``M`` by Cholesky, M = L L^T: stable
    with no pivoting, whatever entries are numerically zero.  CasADi's symbolic solve
    (QR without pivoting on the structural non-zeros) divides 0 by 0 where an entry that
    is a symbol here (a mass parameter) is zero at the point evaluated; a constant entry
    would have been folded away."""
    n = M.size1()
    L = [[None] * n for _ in range(n)]
    for j in range(n):
        d = M[j, j] - sum((L[j][k] * L[j][k] for k in range(j)), ca.SX(0))
        L[j][j] = ca.sqrt(d)
        for i in range(j + 1, n):
            L[i][j] = (M[i, j] - sum((L[i][k] * L[j][k] for k in range(j)), ca.SX(0))) / L[j][j]
    y = []
    for i in range(n):  # L y = b
        y.append((b[i] - sum((L[i][k] * y[k] for k in range(i)), ca.SX(0))) / L[i][i])
    x = [None] * n
    for i in reversed(range(n)):  # L^T x = y
        x[i] = (y[i] - sum((L[k][i] * x[k] for k in range(i + 1, n)), ca.SX(0))) / L[i][i]
    return ca.vertcat(*x)


def _rhs(vehicle: Vehicle, x: ca.SX, u: ca.SX, *, spd_solve: bool = False) -> tuple[ca.SX, list[ca.SX]]:
    """State derivative and named outputs for state ``x`` (12) and controls ``u`` (6)
    (``spd_solve``: the mass matrix solved by :func:`_spd_solve`, for symbolic masses)."""
    nu_b, omega_b = x[0:3], x[3:6]
    phi, theta, psi = x[6], x[7], x[8]
    m_b, l_p, gamma_r, n_rps, delta_h, delta_v = (u[i] for i in range(N_CONTROLS))

    m_v, r_G_b, J_B = mass_properties(vehicle, m_b, l_p, gamma_r)
    M = M_RB(m_v, r_G_b, J_B) + ca.DM(added_mass_matrix(vehicle))

    g_b = gravity_dir_b(phi, theta)
    P = m_v * (nu_b + ca.cross(omega_b, r_G_b))                    # eq. 25-28, frozen masses
    Pi = ca.mtimes(J_B, omega_b) + m_v * ca.cross(r_G_b, nu_b)
    # Net mass m0 = m_v - m (eq. 9); with m_v = m_fixed + m_b this is m_b plus any
    # mismatch between the fixed masses and the displacement (zero for Table 1).
    m_0 = m_v - vehicle.mass.m_displaced
    F_gb, M_gb = restoring_loads(vehicle, m_0, m_v, r_G_b, g_b)
    F_prop, T_prop = propeller_loads(vehicle, n_rps)
    F_visc, M_visc = viscous_loads(vehicle, nu_b, omega_b, delta_h, delta_v)
    F_A, M_A = added_mass_coriolis(vehicle, nu_b, omega_b)

    force = ca.cross(P, omega_b) + F_gb + F_prop + F_visc + F_A       # eq. 33
    moment = ca.cross(Pi, omega_b) + ca.cross(P, nu_b) + M_gb + T_prop + M_visc + M_A  # eq. 34
    nu6_dot = (_spd_solve if spd_solve else ca.solve)(M, ca.vertcat(force, moment))

    v_n = ca.mtimes(R_nb(phi, theta, psi), nu_b)
    xdot = ca.vertcat(nu6_dot, ca.mtimes(T_euler(phi, theta), omega_b), v_n)
    return xdot, _outputs(x, v_n)


def symbolic_rhs(vehicle: Vehicle, x: ca.SX, u: ca.SX) -> tuple[ca.SX, list[ca.SX]]:
    """(xdot, [speed, alpha, beta, path_angle, depth]) as CasADi expressions of the state
    ``x`` (12) and controls ``u`` (6), for a parameter set whose viscous, propeller and
    ``mass.z_w`` values may themselves be CasADi symbols (identification differentiates
    the model with respect to them)."""
    return _rhs(vehicle, x, u)


def _outputs(x: ca.SX, v_n: ca.SX) -> list[ca.SX]:
    """speed, alpha, beta, path_angle, depth for state ``x`` and NED velocity ``v_n``."""
    V, alpha, beta = flow_angles(x[0:3])
    # Glide-path angle of the velocity over still water: + climbing, - diving.
    path_angle = ca.atan2(-v_n[2], ca.sqrt(v_n[0] ** 2 + v_n[1] ** 2 + V_EPS**2))
    return [V, alpha, beta, path_angle, x[11]]


@functools.lru_cache(maxsize=32)
def dynamics(vehicle: Vehicle) -> ca.Function:
    """The model as the CasADi function ``f(x, u) -> (xdot, speed, alpha, beta, path_angle, depth)``.

    Parameters
    ----------
    vehicle : Vehicle
        Parameter set (its ``model`` readings select the equations).

    Returns
    -------
    casadi.Function
        Named ``f``; inputs ``x`` (12,) state [m/s, rad/s, rad, m] and ``u`` (6,) controls
        [kg, m, rad, rev/s, rad, rad]; outputs ``xdot`` (12,) and the scalars ``speed``
        [m/s], ``alpha``, ``beta``, ``path_angle`` [rad] and ``depth`` [m].  Call as
        ``f(x=x, u=u)['xdot']`` or ``f(x, u)[0]``.  Finite for every finite input: zero
        speed and pitch at +-90 deg are regularised (see :mod:`petrel_ctrl.hydrodynamics`,
        :func:`petrel_ctrl.frames.T_euler`).
    """
    x = ca.SX.sym("x", N_STATES)
    u = ca.SX.sym("u", N_CONTROLS)
    xdot, outputs = _rhs(vehicle, x, u)
    return ca.Function("f", [x, u], [xdot, *outputs], ["x", "u"], ["xdot", *OUTPUT_NAMES])


@functools.lru_cache(maxsize=32)
def dynamics_with_actuators(vehicle: Vehicle) -> ca.Function:
    """The model with six actuator states: ``f_act(x, u) -> (xdot, ...)``.

    ``x`` (18,) is the 12 vehicle states followed by the actual control positions (in
    :data:`CONTROL_NAMES` order), ``u`` (6,) the commands; see :mod:`petrel_ctrl.actuators`.
    Outputs as :func:`dynamics`.
    """
    x = ca.SX.sym("x", N_STATES + N_CONTROLS)
    cmd = ca.SX.sym("u", N_CONTROLS)
    a = x[N_STATES:]
    xdot, outputs = _rhs(vehicle, x[:N_STATES], a)
    xdot = ca.vertcat(xdot, actuator_rates(vehicle, a, cmd))
    return ca.Function("f_act", [x, cmd], [xdot, *outputs], ["x", "u"], ["xdot", *OUTPUT_NAMES])


#: Current profile parameters: [north, east] at the surface, [north, east] at and below
#: ``depth_deep``, then ``depth_deep`` [m/s, m/s, m/s, m/s, m].
CURRENT_PARAMETERS = ("north_surface", "east_surface", "north_deep", "east_deep", "depth_deep", "down")


def current_n(z: ca.SX, c: ca.SX) -> ca.SX:
    """Water velocity in NED [m/s] at depth z [m] for profile parameters c (6,).

    Horizontal: linear from the surface value at z <= 0 to the deep value at z >= depth_deep,
    constant beyond.  Vertical: uniform, c[5] (positive down).
    """
    s = ca.fmin(ca.fmax(z / ca.fmax(c[4], 1e-6), 0.0), 1.0)
    return ca.vertcat(c[0] + (c[2] - c[0]) * s, c[1] + (c[3] - c[1]) * s, c[5])


@functools.lru_cache(maxsize=32)
def dynamics_in_current(vehicle: Vehicle, actuators: bool = False) -> ca.Function:
    """``f_c(x, u, c) -> xdot`` with a current (profile :func:`current_n`).

    The velocity states are then relative to the water: the equations of motion are those
    of still water (exact for a uniform current, where the water frame is inertial) and
    the position rates gain the current, ``p_dot_n = R_nb nu_r + v_c(z)``.  In a sheared
    profile the vehicle's drift through the shear is neglected (quasi-uniform current).
    """
    f = dynamics_with_actuators(vehicle) if actuators else dynamics(vehicle)
    x = ca.SX.sym("x", f.size1_in(0))
    u = ca.SX.sym("u", N_CONTROLS)
    c = ca.SX.sym("c", len(CURRENT_PARAMETERS))
    return ca.Function("f_c", [x, u, c], [f(x, u)[0] + _current_rates(x, c)], ["x", "u", "c"], ["xdot"])


def _current_rates(x: ca.SX, c: ca.SX) -> ca.SX:
    """What the current adds to the state's rates: the water's velocity at the depth to
    the position rates, nothing to the others (x: 12 states, or 18 with the actuators)."""
    return ca.vertcat(ca.DM.zeros(9), current_n(x[11], c), ca.DM.zeros(x.numel() - N_STATES))


#: the parameter sections whose numbers :func:`parametric_dynamics` takes as an input
#: (every float of them: what the robustness campaigns sample, Table 2's coefficients and the
#: mass layout among them), so one compiled model serves every plant of a campaign's box;
#: the readings (``model``), the added masses (made a matrix by numpy), the inertia
#: tuples, limits and actuators stay built in
PARAMETRIC_SECTIONS = ("environment", "mass", "geometry", "propeller", "viscous")


def _parametric_fields(vehicle: Vehicle) -> list[tuple[str, str]]:
    return [(s, f.name) for s in PARAMETRIC_SECTIONS for f in dataclasses.fields(getattr(vehicle, s))
            if isinstance(getattr(getattr(vehicle, s), f.name), float)]


def parametric_key(vehicle: Vehicle) -> tuple[object, ...]:
    """What :func:`parametric_dynamics` builds in (hashable): two parameter sets with the
    same key share one parametric function, whatever their parametric numbers."""
    numbers = set(_parametric_fields(vehicle))
    return tuple((s, f.name, getattr(getattr(vehicle, s), f.name))
                 for s in PARAMETRIC_SECTIONS + ("model", "actuators", "added_mass")
                 for f in dataclasses.fields(getattr(vehicle, s)) if (s, f.name) not in numbers)


def parametric_values(vehicle: Vehicle, names: tuple[str, ...]) -> list[float]:
    """The parametric numbers of ``vehicle`` in the order ``names`` ('section.field')."""
    return [getattr(getattr(vehicle, n.split(".")[0]), n.split(".")[1]) for n in names]


def parametric_dynamics(vehicle: Vehicle) -> tuple[ca.Function, tuple[str, ...]]:
    """``f_p(x, u, c, p) -> xdot``: :func:`dynamics_in_current` with the actuators, the
    floats of the :data:`PARAMETRIC_SECTIONS` (``p``) an input instead of constants.

    Returns the function and the numbers' names ('section.field', ``p``'s order).  Every
    other parameter of ``vehicle`` is built in (:func:`parametric_key`), so one function
    (one compiled library) serves every plant that differs from ``vehicle`` in those numbers
    only.  At ``p`` equal to a plant's numbers it gives that plant's
    :func:`dynamics_in_current` to round-off (constants folded there, and the mass
    matrix solved by Cholesky here, :func:`_spd_solve`).
    """
    fields = _parametric_fields(vehicle)
    p = ca.SX.sym("p", len(fields))
    # the loads read the numbers as attributes of the sections: a stand-in vehicle whose
    # sections hold the symbols, made outside the validating constructors
    stand_in = object.__new__(type(vehicle))
    for f in dataclasses.fields(vehicle):
        object.__setattr__(stand_in, f.name, getattr(vehicle, f.name))
    for s in PARAMETRIC_SECTIONS:
        sec = getattr(vehicle, s)
        sym = object.__new__(type(sec))
        for f in dataclasses.fields(sec):
            key = (s, f.name)
            object.__setattr__(sym, f.name, p[fields.index(key)] if key in fields else getattr(sec, f.name))
        object.__setattr__(stand_in, s, sym)
    x = ca.SX.sym("x", N_STATES + N_CONTROLS)
    u = ca.SX.sym("u", N_CONTROLS)
    c = ca.SX.sym("c", len(CURRENT_PARAMETERS))
    a = x[N_STATES:]
    xdot, _ = _rhs(stand_in, x[:N_STATES], a, spd_solve=True)
    xdot = ca.vertcat(xdot, actuator_rates(vehicle, a, u))
    names = tuple(f"{s}.{n}" for s, n in fields)
    return ca.Function("f_p", [x, u, c, p], [xdot + _current_rates(x, c)], ["x", "u", "c", "p"], ["xdot"]), names


@functools.lru_cache(maxsize=1)
def outputs() -> ca.Function:
    """Named outputs alone, ``h(x) -> (speed, alpha, beta, path_angle, depth)``.

    The same expressions as the outputs of :func:`dynamics` (they depend on the state
    only), without the cost of the equations of motion; ``x`` is (12,).
    """
    x = ca.SX.sym("x", N_STATES)
    v_n = ca.mtimes(R_nb(x[6], x[7], x[8]), x[0:3])
    return ca.Function("h", [x], _outputs(x, v_n), ["x"], list(OUTPUT_NAMES))


@functools.lru_cache(maxsize=32)
def kinetic_energy(vehicle: Vehicle) -> ca.Function:
    """Kinetic energy T = nu6' (M_RB + M_A) nu6 / 2 [J] as ``T(x, u)`` (rigid body + added mass)."""
    x = ca.SX.sym("x", N_STATES)
    u = ca.SX.sym("u", N_CONTROLS)
    m_v, r_G_b, J_B = mass_properties(vehicle, u[0], u[1], u[2])
    M = M_RB(m_v, r_G_b, J_B) + ca.DM(added_mass_matrix(vehicle))
    nu6 = x[0:6]
    return ca.Function("T", [x, u], [0.5 * ca.mtimes([nu6.T, M, nu6])], ["x", "u"], ["T"])
