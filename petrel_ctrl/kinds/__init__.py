"""The registry of controller kinds: every kind the workbench designs, flies, screens and
reviews, by name (:class:`~petrel_ctrl.kinds.base.ControllerKind` says what a kind gives).

A new kind is one module beside :mod:`.pid` and :mod:`.mpc` that defines ``KIND``, and its
line in :data:`KINDS`; ``sim``, ``campaign``, ``mission``, ``review`` and their name checks
read this table.
"""

from __future__ import annotations

from ..errors import InputError
from . import lqi, mpc, pid
from .base import ControllerKind

__all__ = ["ControllerKind", "KINDS", "NAMES", "get"]

#: every registered kind by name, in the order help texts and reports list them
KINDS: dict[str, ControllerKind] = {k.name: k for k in (pid.KIND, mpc.KIND, lqi.KIND)}
#: the registered kinds' names
NAMES: tuple[str, ...] = tuple(KINDS)


def get(name: object, what: str = "controller") -> ControllerKind:
    """The kind registered as ``name``; an :class:`~petrel_ctrl.errors.InputError` naming
    ``what``, the value and the registered names otherwise."""
    if not isinstance(name, str) or name not in KINDS:
        raise InputError(f"{what} = {name!r}: expected one of {', '.join(map(repr, NAMES))}")
    return KINDS[name]
