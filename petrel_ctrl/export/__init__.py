"""Deploying a controller: the workbench's PID and LQI autopilots as a self-contained C99
library (:mod:`.design` and :mod:`.lqi`: the design's constants; :mod:`.library`: the
files, the CMake build, the manifest), and that library flown back in the workbench's
closed loop (:mod:`.sil`).

The generated code keeps the Python controller's arithmetic step for step (the PID's bit
for bit), so the back-to-back tests (tests/export) hold the two to 1e-9 of each
actuator's range.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..control.autopilot import CruiseAutopilot, GlideAutopilot
from ..errors import InputError
from ..kinds.lqi import LQIAutopilot

from .design import C_LOOPS, CDesign, c_design
from .lqi import LQI_COUNTERS, c_lqi_design
from .library import build_library, read_manifest, sil_library, sources_hash, toolchain, write_library
from .sil import SILController, check_request

__all__ = ["CDesign", "c_design", "c_lqi_design", "LQI_COUNTERS", "C_LOOPS", "EXPORTABLE", "toolchain", "write_library", "build_library", "read_manifest",
           "sil_library", "sources_hash", "SILController", "check_request", "export_controller"]


#: the controller kinds the C export covers
EXPORTABLE = ("pid", "lqi")


def export_controller(ctrl: CruiseAutopilot | GlideAutopilot | LQIAutopilot, folder: Path,
                      provenance: dict[str, Any] | None = None) -> dict[str, Any]:
    """Write and build the C library of a PID or LQI autopilot (as its kind's ``build``
    returns it) into ``folder``; the manifest's build measurements (:func:`build_library`)
    are returned."""
    if isinstance(ctrl, LQIAutopilot):
        design = c_lqi_design(ctrl)
    elif isinstance(ctrl, (CruiseAutopilot, GlideAutopilot)):
        design = c_design(ctrl)
    else:
        raise InputError(f"controller {type(ctrl).__name__}: the C export covers {', '.join(EXPORTABLE)} so far")
    write_library(design, folder, provenance or {})
    return build_library(folder)
