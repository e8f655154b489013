"""Linear analysis at trim points: modes, controllability, design channels, margins and the
validity of the linearisation.  Results are dataclasses; nothing here plots.

Conventions: eigenvalues in 1/s, natural frequency in rad/s, damping ratio dimensionless,
time constants and periods in s; frequency responses over omega in rad/s.

Submodules: :mod:`.modal` (eigenvalues, labelled modes), :mod:`.reachability`
(controllability and observability Gramians), :mod:`.channels` (SISO design channels,
frequency responses, margins), :mod:`.validity` (the linear model against the nonlinear one).
"""

from __future__ import annotations

from .channels import CHANNELS, Channel, Margins, channels, disk_margin_curve, frequency_response, margins, siso
from .modal import MODE_GROUPS, Mode, modes
from .reachability import STATE_SCALES, Reachability, controllability, observability
from .validity import Validity, linear_validity

__all__ = [
    "MODE_GROUPS", "STATE_SCALES", "Mode", "modes", "Reachability", "controllability",
    "observability", "Channel", "CHANNELS", "channels", "siso", "frequency_response",
    "Margins", "margins", "disk_margin_curve", "Validity", "linear_validity"
]
