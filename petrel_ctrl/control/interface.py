"""What every controller of the workbench takes and gives: the measurement and reference
records of one sample, and the ``Controller`` protocol the closed loop flies.

Both records are in SI units and radians, the frames of the model (docs/model.md sec. 1).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

__all__ = ["Measurement", "References", "Controller", "sawtooth_phase", "sawtooth_start"]


@dataclass(frozen=True)
class Measurement:
    """One sample of the sensors, as noisy as they are.

    Attributes
    ----------
    z : float
        Depth [m, positive down] (pressure sensor).
    phi, theta, psi : float
        Roll, pitch, heading [rad] (attitude and heading reference; psi is not wrapped).
    u : float
        Surge speed through the water [m/s] (a speed log).
    q, r : float
        Pitch and yaw rates [rad/s] (rate gyros).
    act : ndarray, shape (6,)
        The actuators' positions (encoders, exact), in ``CONTROL_NAMES`` order and Table 3
        units [kg, m, rad, rev/s, rad, rad].
    """

    z: float
    phi: float
    theta: float
    psi: float
    u: float
    q: float
    r: float
    act: np.ndarray

    def __getitem__(self, name: str) -> Any:
        """A field by name (``meas["z"]``), for code that picks the measured outputs it uses."""
        return getattr(self, name)


@dataclass(frozen=True)
class References:
    """The set points of one sample: depth [m], heading [rad], speed [m/s]; NaN for one the
    controller's mode has none of (a glide has no depth or speed set point)."""

    depth: float
    heading: float
    speed: float


class Controller(Protocol):
    """What :func:`petrel_ctrl.closed_loop.run` flies: a discrete controller, called once a
    sample.

    ``name`` (e.g. 'pid', 'mpc') and ``mode`` ('cruise' or 'glide') say what it is;
    ``start(meas, refs, u0)`` engages it (``u0``: the actuators' current commands, (6,));
    ``step(t, meas, refs)`` returns the six commands [Table 3 units] for the sample at
    ``t`` [s], inside Table 3 (the closed loop checks); ``events`` is what it reports
    (saturation, solver statuses, switches, fallbacks).
    """

    name: str
    mode: str

    def start(self, meas: Measurement, refs: References, u0: np.ndarray) -> None: ...

    def step(self, t: float, meas: Measurement, refs: References) -> np.ndarray: ...

    @property
    def events(self) -> dict[str, Any]: ...


def sawtooth_start(z: float, depth_bottom: float) -> str:
    """The glide phase a glide controller engages in at depth ``z`` [m, down]: the dive
    above the band's bottom, the climb at or below it."""
    return "dive" if z < depth_bottom else "climb"


def sawtooth_phase(phase: str, z: float, depth_top: float, depth_bottom: float) -> str:
    """The glide sawtooth's rule, the one every glide controller follows: a dive turns to a
    climb at the band's bottom (``z >= depth_bottom``), a climb to a dive at its top
    (``z <= depth_top``), depths [m, down]; otherwise the phase goes on."""
    if phase == "dive" and z >= depth_bottom:
        return "climb"
    if phase == "climb" and z <= depth_top:
        return "dive"
    return phase
