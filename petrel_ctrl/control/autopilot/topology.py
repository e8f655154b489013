"""The PID autopilots' loop topology, as data: which loop commands what from which sensor.

One table per mode, read by the tuner (:func:`~petrel_ctrl.control.autopilot.design_cruise`,
:func:`~petrel_ctrl.control.autopilot.design_glide`), the autopilots (each loop's limits
are its command's), the LTI form (:func:`petrel_ctrl.loops.lti.pid_controller`) and the
campaign's screen (:mod:`petrel_ctrl.kinds.pid`), so the wiring is written once.  The
glide's sawtooth rule (which phase's loops fly) is one function every kind shares,
:func:`petrel_ctrl.control.interface.sawtooth_phase`.

Signals: measured outputs and rates by state name (``z`` [m], ``theta``, ``psi`` [rad],
``q``, ``r`` [rad/s], ``u`` [m/s]); actuator commands by control name (``delta_h``,
``delta_v``, ``n``, ``lp``, ``gamma_r``); references ``ref:<state>``; an inner loop's
set-point is its outer loop's command (``theta_cmd``).
"""

from __future__ import annotations

from dataclasses import dataclass

from ...errors import InputError
from ...signals import CONTROL_NAMES

__all__ = ["PIDLoop", "LOOPS", "gains_key", "actuator_loops", "outer_loop", "inner_loop", "loop_named"]


@dataclass(frozen=True)
class PIDLoop:
    """One loop of a PID autopilot.

    Attributes
    ----------
    name : str
        The loop's name (``'pitch'``); its gains' key is :func:`gains_key`.
    command : str
        What it commands: an actuator (a control name) or its inner loop's set-point.
    sensor : str
        The measured output it feeds back.
    rate : str or None
        The measured rate its derivative acts on (the gyro), or None: the derivative of the
        filtered measurement (differences).
    reference : str
        Its set-point: a reference (``ref:<state>``) or its outer loop's command.
    """

    name: str
    command: str
    sensor: str
    rate: str | None
    reference: str

    @property
    def drives_actuator(self) -> bool:
        return self.command in CONTROL_NAMES


#: the loops by mode, outer loops before the loops they command (the LTI form's block order)
LOOPS: dict[str, tuple[PIDLoop, ...]] = {
    "cruise": (
        PIDLoop("depth", command="theta_cmd", sensor="z", rate=None, reference="ref:z"),
        PIDLoop("pitch", command="delta_h", sensor="theta", rate="q", reference="theta_cmd"),
        PIDLoop("heading", command="delta_v", sensor="psi", rate="r", reference="ref:psi"),
        PIDLoop("speed", command="n", sensor="u", rate=None, reference="ref:u"),
    ),
    # the glide's pitch set-point is the phase's trim pitch (0 in deviations); m0 is the
    # sawtooth's, not a loop's
    "glide": (
        PIDLoop("pitch", command="lp", sensor="theta", rate="q", reference="ref:theta"),
        PIDLoop("heading", command="gamma_r", sensor="psi", rate="r", reference="ref:psi"),
    ),
}


def _mode(mode: str) -> tuple[PIDLoop, ...]:
    if mode not in LOOPS:
        raise InputError(f"mode = {mode!r}: expected one of {sorted(LOOPS)}")
    return LOOPS[mode]


def gains_key(loop: PIDLoop, phase: str) -> str:
    """The key of the loop's gains in a design or gains file: its name in cruise
    (``phase`` 'cruise'), ``'<name> <phase>'`` in the glide's 'dive' and 'climb'."""
    return loop.name if phase == "cruise" else f"{loop.name} {phase}"


def loop_named(mode: str, name: str) -> PIDLoop:
    """The mode's loop called ``name``."""
    for loop in _mode(mode):
        if loop.name == name:
            return loop
    raise InputError(f"loop = {name!r}: the {mode} autopilot's loops are {[lp.name for lp in _mode(mode)]}")


def actuator_loops(mode: str) -> tuple[PIDLoop, ...]:
    """The mode's loops that command an actuator (the loops broken at the plant input)."""
    return tuple(loop for loop in _mode(mode) if loop.drives_actuator)


def outer_loop(mode: str, loop: PIDLoop) -> PIDLoop | None:
    """The loop whose command is ``loop``'s set-point (cruise pitch: depth), or None."""
    return next((o for o in _mode(mode) if o.command == loop.reference), None)


def inner_loop(mode: str, loop: PIDLoop) -> PIDLoop:
    """The loop whose set-point ``loop`` commands (cruise depth: pitch); an actuator loop has
    none (an :class:`~petrel_ctrl.errors.InputError`)."""
    inner = next((i for i in _mode(mode) if i.reference == loop.command), None)
    if inner is None:
        raise InputError(f"loop {loop.name!r} commands {loop.command!r}, an actuator: it has no inner loop")
    return inner
