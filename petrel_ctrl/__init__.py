"""petrel-ctrl: control-design and linear-analysis workbench for the PETREL glider.

The public API gathers the main entry points; the modules hold the rest
(:mod:`petrel_ctrl.analysis`, :mod:`petrel_ctrl.paper`, :mod:`petrel_ctrl.stability_report`, ...).
Units are SI and radians throughout (the propeller speed in rev/s, as in Table 3); depth
is the state ``z`` [m, positive down] everywhere (``depth`` is the same value as a named
model output).  ``petrel_ctrl.linearize`` is the function (its module is
:mod:`petrel_ctrl.linearization`); the module ``petrel_ctrl.simulate`` keeps its name (its
main function is ``simulate.simulate``).
"""

from .analysis import modes
from .errors import (
    ControlLimitError,
    GainsError,
    InputError,
    ParameterError,
    PetrelError,
    ScenarioError,
    SimulationError,
    TrimError,
    TuningError,
)
from .linearization import linearize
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
    "GainsError",
    "InputError",
    "ParameterError",
    "PetrelError",
    "Segment",
    "SimResult",
    "ScenarioError",
    "SimulationError",
    "TrimError",
    "TuningError",
    "TrimPoint",
    "Vehicle",
    "dynamics",
    "dynamics_with_actuators",
    "equilibrium",
    "family",
    "linearize",
    "load",
    "modes",
    "trim_cruise",
    "trim_glide",
    "trim_spiral",
    "trim_turn",
]
