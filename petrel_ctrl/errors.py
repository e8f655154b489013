"""Exceptions raised by petrel-ctrl.

Every error names what was wrong, the offending value and what was expected, so that a
user's mistake never surfaces as a traceback from inside CasADi, SciPy or OSQP.
"""

from __future__ import annotations

import math

__all__ = [
    "PetrelError",
    "ParameterError",
    "ControlLimitError",
    "SimulationError",
    "DivergenceError",
    "TrimError",
    "InputError",
    "ScenarioError",
    "TuningError",
    "GainsError",
    "CampaignError",
    "ExportError",
]


class PetrelError(Exception):
    """Base class of every petrel-ctrl error."""


class ParameterError(PetrelError, ValueError):
    """A parameter file or parameter value is invalid (names the key, value, expectation)."""


class ControlLimitError(PetrelError, ValueError):
    """A control command lies outside its Table 3 range (never clipped in silence)."""


class SimulationError(PetrelError, RuntimeError):
    """The integrator failed or the state left the model's domain (gives time, state, input)."""


class DivergenceError(SimulationError):
    """A closed loop left its domain (non-finite state, pitch, depth or speed out of the
    guard's range): ``t`` [s] when, ``why`` what."""

    def __init__(self, message: str, t: float = math.nan, why: str = "") -> None:
        super().__init__(message)
        self.t = t
        self.why = why


class TrimError(PetrelError, RuntimeError):
    """No equilibrium was found for a trim specification (gives the spec, residual, limits).

    ``details``: the solver's account (what was tried, the best point), when the message
    itself says it in physical words.
    """

    def __init__(self, message: str, details: str | None = None) -> None:
        super().__init__(message)
        self.details = details


class InputError(PetrelError, ValueError):
    """An argument of a public function is invalid (names it, its value and the valid range)."""


class ScenarioError(PetrelError, ValueError):
    """A scenario file or scenario value is invalid (names the file, key, value, expectation)."""


class TuningError(PetrelError, ValueError):
    """No controller of the requested structure meets the target on this plant."""


class GainsError(PetrelError, ValueError):
    """A gains file is unreadable or incomplete (names the file, the key and what is expected)."""


class CampaignError(PetrelError, ValueError):
    """A campaign file, its results or a campaign value is invalid (names the key, value, expectation)."""


class ExportError(PetrelError, RuntimeError):
    """A controller could not be exported as C or flown from its generated code (names the
    tool or file missing, the command that failed and what it printed)."""
