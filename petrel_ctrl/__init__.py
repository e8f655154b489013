"""petrel-ctrl: control-design and linear-analysis workbench for the PETREL glider.

The public API gathers the main entry points; the modules hold the rest
(:mod:`petrel_ctrl.analysis`, :mod:`petrel_ctrl.paper`, :mod:`petrel_ctrl.stability_report`, ...).
Units are SI and radians throughout (the propeller speed in rev/s, as in Table 3).
The modules ``petrel_ctrl.simulate`` and ``petrel_ctrl.linearize`` keep their names (their
main functions are ``simulate.simulate`` and ``linearize.linearize``).
"""

from .errors import ControlLimitError, ParameterError, PetrelError, SimulationError, TrimError
from .model import dynamics, dynamics_with_actuators
from .params import Vehicle, load
from .signals import CONTROL_NAMES, OUTPUT_NAMES, STATE_NAMES
from .simulate import Segment, SimResult
from .trim import (
    TrimPoint,
    equilibrium,
    family,
    trim_cruise,
    trim_glide,
    trim_spiral,
    trim_turn,
)

__version__ = "0.1.0"

__all__ = [
    "CONTROL_NAMES",
    "OUTPUT_NAMES",
    "STATE_NAMES",
    "ControlLimitError",
    "ParameterError",
    "PetrelError",
    "Segment",
    "SimResult",
    "SimulationError",
    "TrimError",
    "TrimPoint",
    "Vehicle",
    "dynamics",
    "dynamics_with_actuators",
    "equilibrium",
    "family",
    "load",
    "trim_cruise",
    "trim_glide",
    "trim_spiral",
    "trim_turn",
]
