"""Exceptions raised by petrel-ctrl.

Every error names what was wrong, the offending value and what was expected, so that a
user's mistake never surfaces as a traceback from inside CasADi, SciPy or OSQP.
"""

from __future__ import annotations

__all__ = [
    "PetrelError",
    "ParameterError",
    "ControlLimitError",
    "SimulationError",
    "TrimError",
]


class PetrelError(Exception):
    """Base class of every petrel-ctrl error."""


class ParameterError(PetrelError, ValueError):
    """A parameter file or parameter value is invalid (names the key, value, expectation)."""


class ControlLimitError(PetrelError, ValueError):
    """A control command lies outside its Table 3 range (never clipped in silence)."""


class SimulationError(PetrelError, RuntimeError):
    """The integrator failed or the state left the model's domain (gives time, state, input)."""


class TrimError(PetrelError, RuntimeError):
    """No equilibrium was found for a trim specification (gives the spec, residual, limits)."""
