"""Trim: steady glides, cruises, turns and spirals of the nonlinear model.

A steady motion has constant body velocities, constant roll and pitch and a constant
turn rate psi_dot (zero for straight motion), so the body rates are those of a steady
turn, ``Omega = psi_dot [-sin th, sin ph cos th, cos ph cos th]`` (T^-1 with
phi_dot = theta_dot = 0), and the six momentum equations must vanish.  The trim
variables are

    z = [u, v, w, phi, theta, psi_dot | m0, lp, gamma_r, n, delta_h, delta_v]

Each kind fixes some of them and adds output conditions (speed, glide-path angle, level
flight, turning radius) so that the system is square: as many free variables as the six
momentum equations plus the conditions.  Where the paper leaves a choice, the kind makes it
and says so (e.g. a cruise turn uses the vertical rudder with the roll mass centred), so no
objective is needed and a solution is exact.

Solution: Newton from the initial guess (a family's neighbour, or a simple physical
estimate); if that fails or leaves the bounds, IPOPT on the feasibility problem with the
Table 3 bounds (globalised, so a spec outside the envelope ends at a best point with its
active limits), then a Newton polish to machine precision.  Solvers are built once per problem shape and cached; the
spec enters as parameters, so a family of trims re-uses them.

Residual: the largest of |u_dot, v_dot, w_dot| / g0 and |p_dot, q_dot, r_dot| l / g0
(dimensionless accelerations, g0 = 9.81 m/s^2); a trim is accepted below 1e-9.

Submodules: :mod:`.point` (the result types), :mod:`.solver` (the residual and the
Newton/IPOPT solve), :mod:`.kinds` (each kind's conditions and first guess), :mod:`.families`
(continuation along a sweep; the dispatcher :func:`solve`).
"""

from __future__ import annotations

from .families import KINDS, family, solve
from .kinds import equilibrium, trim_cruise, trim_glide, trim_spiral, trim_turn
from .point import FLOW_ANGLE_MAX, RESIDUAL_TOL, TRIM_VARIABLES, Family, TrimPoint

__all__ = [
    "TRIM_VARIABLES", "RESIDUAL_TOL", "FLOW_ANGLE_MAX", "TrimPoint", "Family",
    "trim_cruise", "trim_glide", "trim_turn", "trim_spiral", "equilibrium", "family",
    "solve", "KINDS"
]
