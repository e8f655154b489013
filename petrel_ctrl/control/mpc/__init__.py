"""Linear MPC on the CasADi-linearised model, solved by OSQP (the only module importing osqp).

Model: the zero-order-hold discretisation (sample h) of the linearisation at a trim with
the first-order actuators, in deviation variables x = X - X*, u = U - U*, plus constant
disturbances d (offset-free tracking: a bias on each actuator's effect, and a depth rate):

    x+ = A x + B u + E d,   d+ = d,   y = C_y x (tracked),   y_m = C_m x (measured)

estimated by a steady-state Kalman filter.  A target calculation gives the steady state
(x_s, u_s) that puts the tracked outputs on their references under d.  The QP over
z = [x_0..x_N, u_0..u_{N-1}, s_1..s_N] is

    min  sum_{k<N} |x_k - x_s|^2_Qx + |u_{k-1} - u_s|^2_Ru + |u_k - u_{k-1}|^2_Rd
         + |[x_N; u_{N-1}] - [x_s; u_s]|^2_P + rho 1's + |s|^2
    s.t. x_0 = x_hat, x_{k+1} = A x_k + B u_k + E d_hat,
         u_min <= u_k <= u_max (Table 3 less the trim), |u_k - u_{k-1}| <= rate h,
         y_lo - s_k <= C_c x_k <= y_hi + s_k, s_k >= 0  (pitch and depth, soft;
         the QP carries s in units of _SLACK_UNIT, for ADMM's sake)

with P the solution of the discrete Riccati equation of the augmented system
xi = [x; u_prev], input du: the unconstrained MPC is the LQR of that system.  The QP is
built once (fixed sparsity); each step updates q, l and u and warm-starts from the shifted
previous solution.  Before OSQP, each step evaluates the QP's optimum without its
inequalities (affine in the step's data, from one KKT factorisation made at build time);
when that point meets every bound it is the QP's exact optimum, and OSQP is not called
(in steady cruise, most steps).  When it breaks a bound, a few active-set iterations from
the previous step's active bounds (shifted a stage) look for the exact optimum with the
same factorisation: each imposes some bounds as equalities (a small dense solve) and checks
the KKT conditions, slacks included; OSQP solves only the steps where that does not
converge (on 3 robust_cruise MPC runs none of the 347 constrained steps; on the 2400 s
glide sawtooth 7 of 3516).  The linear penalty rho per unit of slack is exact (the soft constraints
hold whenever they can) as long as rho exceeds their multipliers, and keeps the QP always
feasible.

Solver handling: only an OSQP ``solved`` status is applied.  Any other (inaccurate,
maximum iterations, infeasible, non-finite data) is counted and logged with its step; the
controller then applies the shifted previous plan while one is left, then a safe hold (the
last applied input).  OSQP tolerances 3e-6 (absolute and relative), without polishing,
keep the applied input within 1e-3 of its range of a high-accuracy solution (tested against
Clarabel; see OSQP_SETTINGS for the measured trade-off).  The input and rate bounds then
hold to that tolerance, and the controller clips the applied input onto them exactly,
reporting the largest such clip.
"""

from .estimator import kalman
from .model import MPCModel, MPCWeights, augmented_lqr, mpc_model, unconstrained_poles
from .qp import LinearMPC
from .settings import OSQP_SETTINGS, OSQP_SETTINGS_GLIDE, SLACK_UNIT, SLACK_UNIT_GLIDE, OSQPSettings
from .status import SolveResult, SolveStatus, status_of
from .supervisor import MPCAutopilot

__all__ = ["SolveStatus", "SolveResult", "status_of", "MPCWeights", "MPCModel", "LinearMPC", "MPCAutopilot", "mpc_model",
           "unconstrained_poles", "augmented_lqr", "kalman", "OSQP_SETTINGS", "OSQP_SETTINGS_GLIDE", "OSQPSettings", "SLACK_UNIT",
           "SLACK_UNIT_GLIDE"]
