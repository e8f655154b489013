"""petrel-ctrl: control-design and linear-analysis workbench for the PETREL glider.

The public API gathers the main entry points; the modules hold the rest
(:mod:`petrel_ctrl.analysis`, :mod:`petrel_ctrl.paper`, :mod:`petrel_ctrl.stability_report`, ...).
Units are SI and radians throughout (the propeller speed in rev/s, as in Table 3); depth
is the state ``z`` [m, positive down] everywhere (``depth`` is the same value as a named
model output).  ``petrel_ctrl.linearize`` is the function (its module is
:mod:`petrel_ctrl.linearization`); the module ``petrel_ctrl.simulate`` keeps its name (its
main function is ``simulate.simulate``).
"""

from importlib import import_module
from typing import TYPE_CHECKING, Any

#: where each public name lives: imported on first use, so ``import petrel_ctrl`` (and the
#: command line's ``--help``) does not pay for python-control, CasADi and matplotlib
_WHERE = {
    "modes": ".analysis",
    **dict.fromkeys(("ControlLimitError", "GainsError", "InputError", "ParameterError", "PetrelError",
                     "ScenarioError", "SimulationError", "TrimError", "TuningError"), ".errors"),
    "linearize": ".linearization",
    "dynamics": ".model", "dynamics_with_actuators": ".model",
    "Vehicle": ".params", "load": ".params",
    "CONTROL_NAMES": ".signals", "OUTPUT_NAMES": ".signals", "STATE_NAMES": ".signals",
    "Segment": ".simulate", "SimResult": ".simulate",
    **dict.fromkeys(("TrimPoint", "equilibrium", "family", "trim_cruise", "trim_glide", "trim_spiral",
                     "trim_turn"), ".trim"),
}

if TYPE_CHECKING:  # pragma: no cover - for type checkers and IDEs
    from .analysis import modes
    from .errors import (ControlLimitError, GainsError, InputError, ParameterError, PetrelError, ScenarioError,
                         SimulationError, TrimError, TuningError)
    from .linearization import linearize
    from .model import dynamics, dynamics_with_actuators
    from .params import Vehicle, load
    from .signals import CONTROL_NAMES, OUTPUT_NAMES, STATE_NAMES
    from .simulate import Segment, SimResult
    from .trim import TrimPoint, equilibrium, family, trim_cruise, trim_glide, trim_spiral, trim_turn


def __getattr__(name: str) -> Any:
    # PEP 562: a public name is imported from its module when first asked for
    if name in _WHERE:
        value = getattr(import_module(_WHERE[name], __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_WHERE))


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
