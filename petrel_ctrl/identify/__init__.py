"""Identification of the flight model from steady observations.

:mod:`.observations` (the TOML format and the bundled ``paper`` set), :mod:`.steady`
(steady motions with free parameters as CasADi symbols), :mod:`.fit` (the IPOPT fit,
standard errors from the exact Jacobian, identifiability, leave-one-out validation),
:mod:`.series` (time series by multiple shooting), :mod:`.output` (the fitted set as a
parameter file).
Units: each parameter its own (the parameter file's), observed quantities SI and degrees.
"""

from .fit import REJECT_BELOW, UNIDENTIFIABLE_RATIO, FitResult, fit_steady, leave_one_out, predict
from .observations import (BUNDLED_OBSERVATIONS, CHANNELS, QUANTITIES, ObservationError, Observations, Series,
                           SteadyCase, load_observations, loads_observations, read_series_csv, write_series_csv)
from .series import fit_series, simulate_series
from .output import PAPER_QUANTITY, fitted_toml
from .steady import FREE_MASS, FREE_SECTIONS, parameter_value, solve_steady, steady_functions, symbolic_vehicle

__all__ = ["FitResult", "fit_steady", "leave_one_out", "predict", "UNIDENTIFIABLE_RATIO", "REJECT_BELOW", "BUNDLED_OBSERVATIONS",
           "QUANTITIES", "ObservationError", "Observations", "SteadyCase", "load_observations",
           "loads_observations", "FREE_MASS", "FREE_SECTIONS", "parameter_value", "solve_steady",
           "steady_functions", "symbolic_vehicle", "fitted_toml", "PAPER_QUANTITY", "CHANNELS", "Series",
           "read_series_csv", "write_series_csv", "fit_series", "simulate_series"]
