"""The closed loops as linear systems.

The autopilots while no limit binds are discrete LTI controllers (:mod:`.lti`: the PID
autopilots with every loop, the MPC with its Kalman disturbance estimator); closed on the
sampled linearisation they are analysed as MIMO loops (:mod:`.sensitivity`: closed-loop
poles, S and T at the plant inputs and outputs, loop-at-a-time classical and disk margins,
multi-loop disk margins).  :mod:`.frequency` measures the nonlinear vehicle's response to
sinusoids beside the exact linear one, open or closed loop.

Units: SI and radians, deviations from the trim; frequencies in rad/s; discrete loops are
judged in the z-plane.
"""

from .frequency import (
                          HARMONICS,
                          MeasuredResponse,
                          disturbance_response,
                          measure_response,
)
from .lti import (
                          REF_PREFIX,
                          ControllerLTI,
                          mpc_controller,
                          pid_controller,
                          pid_loop_lti,
                          sampled_plant,
)
from .sensitivity import (
                          ChannelMargins,
                          DiskMargin,
                          LoopAnalysis,
                          Response,
                          analyse_loop,
                          broken_loop,
                          classical_margins,
                          closed_loop,
                          disk_margin,
                          evaluate,
                          frequency_grid,
                          mu_upper,
)

__all__ = [
                          "HARMONICS",
                          "REF_PREFIX",
                          "ChannelMargins",
                          "ControllerLTI",
                          "DiskMargin",
                          "LoopAnalysis",
                          "MeasuredResponse",
                          "Response",
                          "analyse_loop",
                          "broken_loop",
                          "classical_margins",
                          "closed_loop",
                          "disk_margin",
                          "disturbance_response",
                          "evaluate",
                          "frequency_grid",
                          "measure_response",
                          "mpc_controller",
                          "mu_upper",
                          "pid_controller",
                          "pid_loop_lti",
                          "sampled_plant",
]
