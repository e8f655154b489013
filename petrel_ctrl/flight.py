"""The plant side of every closed loop the workbench flies (a scenario, a mission, a
frequency-response measurement): what the sensors read, one zero-order-hold sample of the
nonlinear model with its actuators (and a current), and the domain the state must stay in.

:class:`Flight` is the kernel: ``measure(x)`` (seeded white noise on depth, attitude, speed
and rates, the encoders exact; or exact everywhere), ``step(x, u)`` (one sample of the
compiled RK4 flight step, :data:`petrel_ctrl.simulate.RK4_MAX_STEP` per integrator step)
and ``violation(x)`` (the :class:`Guard`'s reason, or None).  The loops around it
(:func:`petrel_ctrl.closed_loop.run`, :func:`petrel_ctrl.mission.run_mission`,
:func:`petrel_ctrl.loops.measure_response`) keep only what is their own: references, the
mission's supervisor and navigation, the excitation.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass

import casadi as ca
import numpy as np

from .codegen import c_compiler, compile_function
from .control.interface import Measurement
from .errors import InputError
from .model import CURRENT_PARAMETERS, N_STATES, parametric_key, parametric_values
from .params import Vehicle
from .scenario import Noise
from .signals import STATE_INDEX
from .simulate import array_call, flight_step, parametric_flight_step

__all__ = ["Guard", "Flight", "measure", "exact_measurement", "PLANT_CODES", "PLANT_CODE_ENV", "plant_code"]

#: how a flight evaluates the plant: CasADi's interpreter, compiled C (an error without a
#: compiler), or compiled where a compiler exists and interpreted elsewhere
PLANT_CODES = ("interpreted", "compiled", "auto")
#: the environment variable giving the default (``sim`` and ``campaign run --compiled-plant``
#: set it, so a campaign's local workers inherit it; set it on a cluster's workers yourself)
PLANT_CODE_ENV = "PETREL_CTRL_PLANT"


def plant_code(code: str | None = None) -> str:
    """The plant evaluation a flight uses: ``code``, else ``$PETREL_CTRL_PLANT``, else
    'interpreted'; 'auto' resolved to what this machine can do."""
    code = code if code is not None else os.environ.get(PLANT_CODE_ENV, "interpreted")
    if code not in PLANT_CODES:
        raise InputError(f"plant code = {code!r} (argument or ${PLANT_CODE_ENV}): expected one of {PLANT_CODES}")
    if code == "auto":
        return "compiled" if c_compiler() is not None else "interpreted"
    return code


#: compiled flight steps by (what the parametric model builds in, h): one library serves
#: every plant of a campaign's box (petrel_ctrl.model.parametric_dynamics)
_COMPILED: dict[tuple[object, ...], tuple[ca.Function, tuple[str, ...]]] = {}


def _compiled_step(plant: Vehicle, h: float) -> tuple[ca.Function, tuple[str, ...]]:
    key = (parametric_key(plant), h)
    if key not in _COMPILED:
        F, names = parametric_flight_step(plant, h)
        _COMPILED[key] = (compile_function(F), names)
    return _COMPILED[key]


@dataclass(frozen=True, kw_only=True)
class Guard:
    """The domain a closed-loop run must stay in, checked every sample; leaving it stops the
    run with :class:`DivergenceError` (time, state, commands).

    The default is the model's own domain (finite state, |pitch| below 85 deg: the Euler
    angles' singularity is at 90); a campaign asks for more (e.g. |pitch| <= 80 deg, depth
    in the vehicle's range, speed <= 3 m/s) to call a run diverged before it is lost.
    """

    pitch_max_deg: float = 85.0
    depth_min: float = -math.inf  #: [m], NED z (negative: above the surface)
    depth_max: float = math.inf   #: [m]
    speed_max: float = math.inf   #: [m/s], |v_b| over the water

    def __post_init__(self) -> None:
        if not (0.0 < self.pitch_max_deg <= 85.0):
            raise InputError(f"Guard.pitch_max_deg = {self.pitch_max_deg!r} deg: expected a value in (0, 85] deg")
        if not self.depth_min < self.depth_max:
            raise InputError(f"Guard.depth_min = {self.depth_min!r} m must be < depth_max = {self.depth_max!r} m")
        if not self.speed_max > 0.0:
            raise InputError(f"Guard.speed_max = {self.speed_max!r} m/s: expected a value > 0 m/s")

    def violation(self, x: np.ndarray) -> str | None:
        """Why the state x (SI, rad) is outside the domain, or None if it is inside."""
        if not np.isfinite(x).all():
            return "non-finite state"
        theta = x[STATE_INDEX["theta"]]
        if abs(theta) > math.radians(self.pitch_max_deg):
            return f"|pitch| = {math.degrees(abs(theta)):.1f} deg > {self.pitch_max_deg:g} deg"
        z = x[STATE_INDEX["z"]]
        if not self.depth_min <= z <= self.depth_max:
            return f"depth {z:.1f} m outside [{self.depth_min:g}, {self.depth_max:g}] m"
        speed = math.sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2])  # |v_b|; np.linalg.norm was 4 us
        if speed > self.speed_max:
            return f"speed {speed:.2f} m/s > {self.speed_max:g} m/s"
        return None


def measure(x: np.ndarray, noise: Noise, rng: np.random.Generator) -> Measurement:
    """The sensors' reading of the state ``x`` (18,): ``noise``'s seeded white noise on depth,
    attitude, speed and rates; the actuator encoders exact."""
    n, d = noise, math.radians
    e = rng.standard_normal(7)
    i = STATE_INDEX
    return Measurement(z=x[i["z"]] + n.depth * e[0], theta=x[i["theta"]] + d(n.pitch_deg) * e[1],
                       phi=x[i["phi"]] + d(n.roll_deg) * e[2], psi=x[i["psi"]] + d(n.heading_deg) * e[3],
                       u=x[i["u"]] + n.speed * e[4], q=x[i["q"]] + d(n.rate_degps) * e[5],
                       r=x[i["r"]] + d(n.rate_degps) * e[6], act=x[N_STATES:].copy())  # encoders (exact)


def exact_measurement(x: np.ndarray) -> Measurement:
    """The sensors' reading of the state ``x`` (18,) without noise (a measurement of the
    loop's own response, not of its sensors)."""
    i = STATE_INDEX
    return Measurement(z=x[i["z"]], phi=x[i["phi"]], theta=x[i["theta"]], psi=x[i["psi"]], u=x[i["u"]],
                       q=x[i["q"]], r=x[i["r"]], act=x[N_STATES:].copy())


class Flight:
    """One plant flown one controller sample at a time (see the module docstring).

    Parameters
    ----------
    plant : Vehicle
        The vehicle flown (the controller may be designed on another).
    h : float
        The controller's sample time [s] (the zero-order hold).
    current : sequence of float, optional
        The current's parameters (:meth:`petrel_ctrl.scenario.Current.parameters`); None:
        still water.
    noise : Noise, optional
        The sensors' one-sigma noise, drawn from ``np.random.default_rng(seed)``; None: exact.
    guard : Guard
        The domain the state must stay in (default: the model's).
    code : str, optional
        How the plant is evaluated (:data:`PLANT_CODES`; default :func:`plant_code`'s):
        compiled, the step is the C CasADi generates for the RK4 step with the current and
        the plant's numbers as inputs (:func:`petrel_ctrl.model.parametric_dynamics`), built once per machine and parameter set
        (:mod:`petrel_ctrl.codegen`): a step about 9x faster, the interpreter's to ~1e-15.
    """

    def __init__(self, plant: Vehicle, h: float, *, current: Sequence[float] | None = None,
                 noise: Noise | None = None, seed: int | None = None, guard: Guard | None = None,
                 code: str | None = None) -> None:
        self.plant, self.h, self.noise = plant, h, noise
        self.guard = guard if guard is not None else Guard()
        self._c = None if current is None else np.array(current, dtype=float)
        self.code = plant_code(code)
        if self.code == "compiled":
            F, names = _compiled_step(plant, h)
            c = self._c if self._c is not None else np.zeros(len(CURRENT_PARAMETERS))
            self._F = array_call(F, fixed={2: c, 3: parametric_values(plant, names)})
            self._c = None  # the current is bound into the compiled call
        else:
            self._F = array_call(flight_step(plant, h, current=current is not None))
        self._rng = np.random.default_rng(seed) if noise is not None else None

    def measure(self, x: np.ndarray) -> Measurement:
        """What the controller reads this sample (the noise stream advances by one draw)."""
        if self.noise is None:
            return exact_measurement(x)
        return measure(x, self.noise, self._rng)

    def step(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """The state (18,) one sample on, the commands ``u`` (6,) held over it."""
        return self._F(x, u, self._c) if self._c is not None else self._F(x, u)

    def violation(self, x: np.ndarray) -> str | None:
        """Why ``x`` is outside the guard's domain, or None."""
        return self.guard.violation(x)
