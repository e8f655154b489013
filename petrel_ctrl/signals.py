"""Names, units and order of the model's states, controls and outputs.

The state is the paper's eq. (4) order (docs/model.md sec. 1): body-frame velocities of the
centre of buoyancy ``nu = [u v w]`` [m/s] and ``Omega = [p q r]`` [rad/s], z-y-x Euler
angles ``Theta = [phi theta psi]`` [rad] and the NED position of the CB ``[x y z]`` [m]
(z is depth, positive down).
"""

from __future__ import annotations


__all__ = [
    "STATE_NAMES",
    "STATE_UNITS",
    "STATE_INDEX",
    "CONTROL_NAMES",
    "CONTROL_UNITS",
    "CONTROL_INDEX",
    "OUTPUT_NAMES",
    "OUTPUT_UNITS",
]

STATE_NAMES: tuple[str, ...] = (
    "u", "v", "w", "p", "q", "r", "phi", "theta", "psi", "x", "y", "z",
)
STATE_UNITS: tuple[str, ...] = (
    "m/s", "m/s", "m/s", "rad/s", "rad/s", "rad/s", "rad", "rad", "rad", "m", "m", "m",
)

#: Table 3 controls in the model's sign convention (docs/model.md sec. 1).
#: position of each state in the state vector, for code above the model (``x[STATE_INDEX["z"]]``)
STATE_INDEX: dict[str, int] = {n: i for i, n in enumerate(STATE_NAMES)}

CONTROL_NAMES: tuple[str, ...] = ("m0", "lp", "gamma_r", "n", "delta_h", "delta_v")
CONTROL_UNITS: tuple[str, ...] = ("kg", "m", "rad", "rev/s", "rad", "rad")

#: position of each control in the control vector (``u[CONTROL_INDEX["n"]]``)
CONTROL_INDEX: dict[str, int] = {n: i for i, n in enumerate(CONTROL_NAMES)}

#: Named outputs of the model function besides ``xdot``.
OUTPUT_NAMES: tuple[str, ...] = ("speed", "alpha", "beta", "path_angle", "depth")
OUTPUT_UNITS: tuple[str, ...] = ("m/s", "rad", "rad", "rad", "m")
