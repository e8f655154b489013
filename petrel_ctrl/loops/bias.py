"""Sensor bias to steady offset: what a constant error of each sensor does to the vehicle's
true outputs once the closed loop has settled, in physical units, judged against a floor.

A bias b on the measurements (the sensors read y + b) moves the true outputs by
-T_o(0) b, with T_o = I - S_o the complementary sensitivity at the plant outputs (the
measured outputs themselves move by S_o(0) b).  A loop with integral action on an output
has T_o = 1 on its own sensor there (no controller can tell its sensor is biased), so each
output's offset is at least its own sensor's bias; what the check looks for is the cross
terms, a small bias of one sensor turned into a large offset of another output (a pitch
gyro's bias into depth), which is what a large low-frequency S_o at the outputs means.

"Steady" is evaluated at :data:`STEADY_RADPS` (a period of a week: the offsets of the
bundled designs change by less than 2 % between 1e-4 and 1e-5 rad/s).
"""

from __future__ import annotations

import math

import numpy as np

from ..scenario import Scenario
from .lti import ControllerLTI
from .margins import evaluate
from .sensitivity import _plant_part

__all__ = ["SENSOR_BIAS", "OFFSET_FLOOR", "STEADY_RADPS", "bias_offsets", "bias_check_inputs"]

#: the frequency at which the loop is taken as settled [rad/s]
STEADY_RADPS = 1e-5
#: the bias of each sensor the check applies [SI, rad]: a glider's low-cost navigation
#: sensors (MEMS gyro 0.001 rad/s, AHRS pitch and roll 0.5 deg, compass 1 deg, pressure
#: sensor 0.1 m, speed 0.02 m/s) and the actuators' encoders (pitch battery 1 mm, roll mass
#: 0.5 deg, pump 5 g, propeller 0.05 rev/s)
SENSOR_BIAS = {
    "p": 1e-3, "q": 1e-3, "r": 1e-3,
    "phi": math.radians(0.5), "theta": math.radians(0.5), "psi": math.radians(1.0),
    "z": 0.1, "u": 0.02,
    "lp_actual": 1e-3, "gamma_r_actual": math.radians(0.5), "m0_actual": 5e-3, "n_actual": 0.05,
}
#: the offsets judged, per true output: (pass at or below, warn at or below) [SI, rad];
#: depth against the cruise depth spec's 0.5 m, heading against the 2 deg heading
#: tolerance, attitude and speed likewise
OFFSET_FLOOR = {
    "z": (0.5, 2.0), "psi": (math.radians(2.0), math.radians(5.0)),
    "theta": (math.radians(2.0), math.radians(5.0)), "phi": (math.radians(2.0), math.radians(5.0)),
    "u": (0.05, 0.1),
}
#: outputs a mode does not regulate: in a glide the depth sweeps the yo band (the sawtooth
#: switches on the depth sensor), so a depth shift is reported, not judged
NOT_REGULATED = {"cruise": frozenset(), "glide": frozenset({"z"})}


def bias_offsets(plant: object, ctrl: ControllerLTI, bias: dict[str, float] | None = None,
                 omega: float = STEADY_RADPS) -> dict[tuple[str, str], float]:
    """The steady offset [SI, rad] of each measured true output from each sensor's bias:
    ``{(output, sensor): |T_o[output, sensor](omega)| * bias[sensor]}`` for every measured
    output and every sensor with a bias (default :data:`SENSOR_BIAS`).

    ``plant``: the sampled plant of :func:`petrel_ctrl.loops.sampled_plant`; ``omega`` [rad/s].
    """
    bias = SENSOR_BIAS if bias is None else bias
    w = np.array([float(omega)])
    P = evaluate(_plant_part(plant, ctrl), w)[0]
    K = evaluate(ctrl.feedback, w)[0]
    ny = len(ctrl.measured)
    To = np.eye(ny) - np.linalg.inv(np.eye(ny) - P @ K)
    m = ctrl.measured
    return {(m[i], m[j]): float(abs(To[i, j]) * bias[m[j]]) for i in range(ny) for j in range(ny) if m[j] in bias}


def bias_check_inputs(plant: object, ctrl: ControllerLTI, sc: Scenario) -> tuple[str, float, str, str]:
    """The sensor-bias check's (status, value, limit, detail): the worst judged offset as a
    fraction of its pass floor; the depth shift of a glide (not regulated) in the detail."""
    off = bias_offsets(plant, ctrl)
    judged = {k: v for k, v in off.items() if k[0] in OFFSET_FLOOR and k[0] not in NOT_REGULATED[sc.mode]}
    unit = {"z": "m", "u": "m/s"}

    def show(out: str, v: float) -> str:
        return f"{v:.3g} {unit[out]}" if out in unit else f"{math.degrees(v):.3g} deg"

    limit = "offset <= floor (pass/warn: " + ", ".join(
        f"{o} {show(o, p)}/{show(o, w)}" for o, (p, w) in OFFSET_FLOOR.items()) + ")"
    if not judged:
        return "fail", math.nan, limit, "no regulated output is measured: nothing to judge"
    worst = max(judged, key=lambda k: judged[k] / OFFSET_FLOOR[k[0]][0])
    v = judged[worst]
    p, w = OFFSET_FLOOR[worst[0]]
    status = "pass" if v <= p else "warn" if v <= w else "fail"
    detail = (f"worst: a {worst[1]} bias of {_bias_text(worst[1])} moves the true {worst[0]} by "
              f"{show(worst[0], v)} once settled")
    for out in sorted(NOT_REGULATED[sc.mode]):
        shifts = {k: x for k, x in off.items() if k[0] == out}
        if shifts:
            k = max(shifts, key=shifts.get)
            detail += (f"; {out} is not regulated in a {sc.mode} (not judged): its largest shift is "
                       f"{show(out, shifts[k])}, from the {k[1]} bias")
    return status, v / p, limit, detail


_SENSOR_UNIT = {"p": "rad/s", "q": "rad/s", "r": "rad/s", "z": "m", "u": "m/s", "lp_actual": "m",
                "m0_actual": "kg", "n_actual": "rev/s"}


def _bias_text(sensor: str) -> str:
    b = SENSOR_BIAS[sensor]
    return f"{b:.3g} {_SENSOR_UNIT[sensor]}" if sensor in _SENSOR_UNIT else f"{math.degrees(b):.3g} deg"
