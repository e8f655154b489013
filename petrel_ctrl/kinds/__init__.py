"""The registry of controller kinds: every kind the workbench designs, flies, screens and
reviews, by name (:class:`~petrel_ctrl.kinds.base.ControllerKind` says what a kind gives).

A new kind is one module beside :mod:`.pid` and :mod:`.mpc` that defines ``KIND``, and its
name in :data:`NAMES`; ``sim``, ``campaign``, ``mission``, ``review`` and their name checks
read this table (``KINDS``, every kind by name, imports them all).
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

from ..errors import InputError

if TYPE_CHECKING:  # pragma: no cover
    from .base import ControllerKind

__all__ = ["ControllerKind", "KINDS", "NAMES", "get"]

#: the registered kinds' names (each is the module here that defines its ``KIND``), in the
#: order help texts and reports list them; a name costs nothing to list, a kind is imported
#: when first used (the command line's choices do not import the controllers)
NAMES: tuple[str, ...] = ("pid", "mpc", "lqi")


def get(name: object, what: str = "controller") -> ControllerKind:
    """The kind registered as ``name``; an :class:`~petrel_ctrl.errors.InputError` naming
    ``what``, the value and the registered names otherwise."""
    if not isinstance(name, str) or name not in NAMES:
        raise InputError(f"{what} = {name!r}: expected one of {', '.join(map(repr, NAMES))}")
    return import_module(f".{name}", __name__).KIND


def __getattr__(name: str) -> Any:
    # PEP 562: KINDS (every registered kind by name) and ControllerKind import the kinds' modules
    if name == "KINDS":
        return {n: get(n) for n in NAMES}
    if name == "ControllerKind":
        return import_module(".base", __name__).ControllerKind
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
