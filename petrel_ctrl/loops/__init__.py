"""The closed loops as linear systems.

The autopilots while no limit binds are discrete LTI controllers (:mod:`.lti`: the PID
autopilots with every loop, the MPC with its Kalman disturbance estimator); closed on the
sampled linearisation they are analysed as MIMO loops (:mod:`.sensitivity`: closed-loop
poles, S and T at the plant inputs and outputs; with :mod:`.margins`, loop-at-a-time
classical and disk margins, multi-loop disk margins).  :mod:`.frequency` measures the nonlinear vehicle's response to
sinusoids beside the exact linear one, open or closed loop.  :mod:`.designs` builds a
scenario's loops (per phase, on the design model or another plant) and their margins
across the trim family; :mod:`.checks` holds the review's vocabulary and the checks every
closed loop gets, :mod:`.review` puts a kind's review together (the kinds themselves:
:mod:`petrel_ctrl.kinds`).

Units: SI and radians, deviations from the trim; frequencies in rad/s; discrete loops are
judged in the z-plane.
"""

from .checks import DesignLoop
from .designs import (ENVELOPE, FREQUENCY_CHANNELS, design_loops, envelope_margins,
                      fixed_phase_autopilot, measure_design_channels)
from .frequency import HARMONICS, MeasuredResponse, disturbance_response, measure_response
from .lti import REF_PREFIX, ControllerLTI, mpc_controller, pid_controller, pid_loop_lti, sampled_plant
from .review import (DISK_FLOOR, STATUSES, Check, Review, envelope_checks, noise_to_command, review,
                     speed_range_checks)
from .sensitivity import (ChannelMargins, DiskMargin, LoopAnalysis, Response, analyse_loop, broken_loop,
                          classical_margins, closed_loop, disk_margin, evaluate, frequency_grid, mu_upper)

__all__ = ["ControllerLTI", "pid_controller", "mpc_controller", "pid_loop_lti", "sampled_plant", "REF_PREFIX",
           "ChannelMargins", "DiskMargin", "LoopAnalysis", "analyse_loop", "broken_loop", "classical_margins",
           "closed_loop", "disk_margin", "evaluate", "Response", "frequency_grid", "mu_upper",
           "HARMONICS", "MeasuredResponse", "disturbance_response", "measure_response",
           "DesignLoop", "design_loops", "envelope_margins", "fixed_phase_autopilot",
           "FREQUENCY_CHANNELS", "measure_design_channels", "ENVELOPE",
           "DISK_FLOOR", "STATUSES", "Check", "Review", "envelope_checks", "noise_to_command", "review",
           "speed_range_checks"]
