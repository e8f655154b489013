"""How far the linearisation holds: its step responses against the nonlinear model's."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import control
import numpy as np

from ..errors import InputError, SimulationError
from ..linearization import linearize
from ..signals import CONTROL_NAMES
from ..simulate import Segment, simulate
from ..trim import TrimPoint

__all__ = ["Validity", "linear_validity"]


@dataclass(frozen=True)
class Validity:
    """How far the linearisation predicts the nonlinear response to steps of one input.

    ``errors[k]`` is the relative error of the linear prediction for a step of
    ``amplitudes[k]`` [input unit]; ``limit`` is the amplitude where it passes
    ``threshold`` (linearly interpolated; None if it never does within the amplitudes).
    ``t`` [s] and ``responses[k] = (y_nl, y_lin)`` (deviations from the trim, shape
    (len(outputs), len(t)); None for a skipped step) keep the time histories.
    """

    input: str
    outputs: tuple[str, ...]
    amplitudes: np.ndarray
    errors: np.ndarray
    threshold: float
    limit: float | None
    duration: float
    t: np.ndarray
    responses: tuple[tuple[np.ndarray, np.ndarray] | None, ...]


def _sim_channels(res, outputs: Sequence[str]) -> np.ndarray:
    """Named channels of a simulation, shape (len(outputs), N); depth_rate = -V sin(gamma)."""
    return np.array([-res["speed"] * np.sin(res["path_angle"]) if o == "depth_rate" else res[o]
                     for o in outputs])


def _check_arguments(sys: control.StateSpace, inp: str, outputs: Sequence[str],
                     amplitudes: Sequence[float], duration: float, dt: float, threshold: float) -> None:
    """InputError naming the first argument of :func:`linear_validity` that is out of range."""
    if inp not in sys.input_labels:
        raise InputError(f"linear_validity: input {inp!r} is not an input of the model; "
                         f"expected one of {list(sys.input_labels)}")
    if isinstance(outputs, str) or not len(outputs):
        raise InputError(f"linear_validity: outputs = {outputs!r}; expected a non-empty sequence of "
                         f"output names from {list(sys.output_labels)}")
    unknown = [o for o in outputs if o not in sys.output_labels]
    if unknown:
        raise InputError(f"linear_validity: outputs {unknown} are not outputs of the model; "
                         f"expected names from {list(sys.output_labels)}")
    amps = np.asarray(amplitudes, dtype=float)
    if amps.ndim != 1 or not amps.size or not np.all(np.isfinite(amps)):
        raise InputError(f"linear_validity: amplitudes = {np.atleast_1d(amps).tolist()}; expected a "
                         "non-empty sequence of finite step sizes [the input's unit]")
    for name, value in (("duration", duration), ("dt", dt), ("threshold", threshold)):
        if not (math.isfinite(value) and value > 0):
            raise InputError(f"linear_validity: {name} = {value!r}; expected a finite number > 0")
    if dt > duration:
        raise InputError(f"linear_validity: dt = {dt!r} s is longer than duration = {duration!r} s; "
                         "expected 0 < dt <= duration")


def linear_validity(
    tp: TrimPoint,
    inp: str,
    outputs: Sequence[str],
    amplitudes: Sequence[float],
    *,
    duration: float = 60.0,
    dt: float = 0.5,
    threshold: float = 0.10,
) -> Validity:
    """Nonlinear step responses of ``inp`` against the linear prediction.

    For each amplitude a (signed, in the input's unit) the nonlinear model and its
    linearisation at ``tp`` are stepped by a for ``duration`` s from the trim.  With each
    output scaled by its largest nonlinear excursion s_k, the error is
    max_t ||(y_nl - y_lin) / s|| / max_t ||y_nl / s|| (deviations from the trim).  A step
    that would leave Table 3 is skipped (error nan); one that drives the vehicle out of the
    model's domain (pitch past 85 deg) has error inf and counts as past the threshold:
    the limit is then at most the last amplitude below it (the crossing lies between).

    Raises :class:`InputError` for an input or output the linearisation lacks, no outputs
    or amplitudes, a non-finite amplitude, or a duration, dt or threshold that is not a
    finite number > 0 (dt at most the duration).
    """
    sys = linearize(tp, drop=("x", "y"))
    _check_arguments(sys, inp, outputs, amplitudes, duration, dt, threshold)
    rows = [list(sys.output_labels).index(o) for o in outputs]
    i = list(sys.input_labels).index(inp)
    T = np.arange(0.0, duration + dt / 2, dt)
    unit = control.ss(sys.A, sys.B[:, [i]], sys.C[rows], sys.D[rows][:, [i]])
    y_unit = np.atleast_2d(control.forced_response(unit, T, np.ones_like(T)).outputs)
    lo, hi = tp.vehicle.limits.bounds(inp)
    k_in = CONTROL_NAMES.index(inp)
    errs: list[float] = []
    responses: list[tuple[np.ndarray, np.ndarray] | None] = []
    for a in amplitudes:
        u = tp.u.copy()
        u[k_in] += a
        if not lo <= u[k_in] <= hi:
            errs.append(math.nan)
            responses.append(None)
            continue
        try:
            res = simulate(tp.vehicle, [Segment(duration=duration, controls=u)], tp.x, dt=dt)
        except SimulationError:
            errs.append(math.inf)  # the step drives the vehicle out of the model's domain
            responses.append(None)
            continue
        y = _sim_channels(res, outputs)
        y_nl = y - y[:, :1]  # the run starts at the trim: y(0) = y*
        s = np.maximum(np.max(np.abs(y_nl), axis=1, keepdims=True), 1e-12)
        num = np.max(np.linalg.norm((y_nl - a * y_unit) / s, axis=0))
        den = max(float(np.max(np.linalg.norm(y_nl / s, axis=0))), 1e-12)
        errs.append(float(num / den))
        responses.append((y_nl, a * y_unit))
    e = np.array(errs)
    amps = np.asarray(amplitudes, dtype=float)
    ok = ~np.isnan(e)  # skipped steps say nothing; a step out of the domain (inf) is past it
    order = np.argsort(np.abs(amps[ok]))
    a_ok, e_ok = np.abs(amps[ok])[order], e[ok][order]
    limit = None
    above = np.nonzero(e_ok > threshold)[0]
    if len(above):
        k = above[0]
        if k == 0:
            limit = float(a_ok[0])
        else:  # interpolate between the last amplitude below and the first above
            a0, a1, e0, e1 = a_ok[k - 1], a_ok[k], e_ok[k - 1], e_ok[k]
            limit = float(a0 if math.isinf(e1) else a0 + (threshold - e0) * (a1 - a0) / (e1 - e0))
    return Validity(inp, tuple(outputs), amps, e, threshold, limit, duration, T, tuple(responses))
