"""The ``petrel-ctrl`` command line (the only code that touches argv, paths and cwd).

Submodules: :mod:`.app` (the group, error handling, ``paper`` and ``report``),
:mod:`.sim_commands` (``sim`` and ``tune``), :mod:`.trim_commands` (``trim`` and
``linearize``, one command per trim kind), :mod:`.campaign_commands` (``campaign``),
:mod:`.review_commands` (``review``), :mod:`.identify_commands` (``identify``),
:mod:`.mission_commands` (``mission`` and ``plan``), :mod:`.export_commands` (``export``).  Importing this package registers them all.
"""

from __future__ import annotations

from . import campaign_commands, export_commands, identify_commands, mission_commands, review_commands, sim_commands, trim_commands  # noqa: F401  (registers their commands on main)
from .app import main

__all__ = ["main"]
