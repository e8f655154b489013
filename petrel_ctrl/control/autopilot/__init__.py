"""PID autopilots for PETREL, designed from the linear models.

**Cruise** (propeller and rudders): depth -> pitch command -> delta_h (cascade), heading ->
delta_v, speed -> n.  **Glide** (buoyancy and internal masses): pitch -> l_p, heading ->
gamma_r (bank to turn), and a sawtooth supervisor that commands m0 = +|m0| (dive) until
the lower depth of the yo band and -|m0| (climb) until the upper one, holding the
commanded glide angle through the pitch of the glide trim at that angle.

Loops are tuned by :func:`petrel_ctrl.control.tuning.tune_pid` on the linear model with
the first-order actuators included (the loop sees the commanded actuator), inner loops
first.  Crossovers are capped per loop by what the actuators can follow (rate limits:
20 deg/s rudders, 0.01 m/s pitch battery) and, in glide, by the right-half-plane zero of
gamma_r -> yaw rate.  Each controller's output is limited to Table 3 and to its
actuator's rate limit, so the plant never receives an out-of-range command.

A cruise design can be gain-scheduled across a trim family on the measured speed:
gains are interpolated linearly between the design speeds and held at the end values
outside them (the schedule records its range).

Submodules: :mod:`.settings` (the settings every autopilot takes, gain files, PID limits
from the vehicle), :mod:`.cruise` and :mod:`.glide` (each mode's targets, design and
controller).
"""

from __future__ import annotations

from .cruise import CruiseAutopilot, CruiseDesign, CruiseTargets, GainSchedule, design_cruise, schedule_cruise
from .glide import GlideAutopilot, GlideDesign, GlideTargets, design_glide
from .settings import AutopilotGains, AutopilotSettings, gains_dict, gains_from_dict, load_gains, save_gains

__all__ = [
    "AutopilotSettings", "AutopilotGains", "save_gains", "load_gains", "gains_dict", "gains_from_dict", "CruiseTargets",
    "CruiseDesign", "design_cruise", "GainSchedule", "schedule_cruise", "CruiseAutopilot",
    "GlideTargets", "GlideDesign", "design_glide", "GlideAutopilot"
]
