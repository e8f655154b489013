"""Actuator limits (Table 3) and optional first-order, rate-limited actuator dynamics.

A command outside its Table 3 range is an error (:class:`ControlLimitError`), never clipped
in silence.  The actuator model, when used, is per control i

    a_i_dot = clip((c_i - a_i) / tau_i, -rate_i, +rate_i)

(a first-order lag whose speed saturates at the rate limit), with tau and rate from the
``[actuators]`` table of the parameter file.  Starting inside the limits and driven by an
in-range command, the actuator stays inside the limits.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from typing import Any

import casadi as ca
import numpy as np

from .errors import ControlLimitError
from .params import Vehicle
from .signals import CONTROL_NAMES, CONTROL_UNITS

__all__ = ["control_vector", "check_controls", "actuator_rates"]

# Tolerance on the limit check, relative to the range: floating-point round-off only.
_LIMIT_RTOL = 1e-12


def control_vector(controls: Mapping[str, float] | Any) -> np.ndarray:
    """Controls as an ndarray of shape (6,), in :data:`CONTROL_NAMES` order.

    A mapping may name any subset; missing controls are 0.  Unknown names are an error.
    """
    if isinstance(controls, Mapping):
        unknown = sorted(set(controls) - set(CONTROL_NAMES))
        if unknown:
            raise ControlLimitError(f"unknown control(s) {unknown}; expected {list(CONTROL_NAMES)}")
        return np.array([float(controls.get(n, 0.0)) for n in CONTROL_NAMES])
    u = np.asarray(controls, dtype=float)
    if u.shape != (len(CONTROL_NAMES),):
        raise ControlLimitError(
            f"controls of shape {u.shape}: expected shape ({len(CONTROL_NAMES)},) "
            f"in the order {list(CONTROL_NAMES)}"
        )
    return u


@functools.lru_cache(maxsize=64)
def _bounds(limits: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    # every closed-loop step checks its commands: the arrays once per parameter set
    lo, hi = np.array(limits.lower, dtype=float), np.array(limits.upper, dtype=float)
    return lo, hi, _LIMIT_RTOL * np.maximum(hi - lo, 1.0)


def check_controls(vehicle: Vehicle, u: Any, where: str = "control") -> np.ndarray:
    """Validate a control vector against Table 3 and return it as an ndarray (6,).

    Raises
    ------
    ControlLimitError
        Naming the control, its value, its unit and the allowed range.
    """
    u = control_vector(u)
    lo, hi, tol = _bounds(vehicle.limits)
    # one vector test (every closed-loop step calls this), naming the first bad control
    bad = ~(np.isfinite(u) & (u >= lo - tol) & (u <= hi + tol))
    if bad.any():
        i = int(np.argmax(bad))
        name = CONTROL_NAMES[i]
        if not np.isfinite(u[i]):
            raise ControlLimitError(f"{where} {name} = {u[i]}: expected a finite number")
        raise ControlLimitError(
            f"{where} {name} = {u[i]:.6g} {CONTROL_UNITS[i]} is outside its Table 3 range "
            f"[{lo[i]:.6g}, {hi[i]:.6g}] {CONTROL_UNITS[i]}"
        )
    return u


def actuator_rates(vehicle: Vehicle, a: Any, command: Any) -> Any:
    """Rate of the actuator states ``a`` (6,) driven by ``command`` (6,) [unit/s]."""
    tau = ca.DM(vehicle.actuators.tau)
    rate = ca.DM(vehicle.actuators.rate)
    return ca.fmin(ca.fmax((command - a) / tau, -rate), rate)
