"""Deploying a controller: the workbench's PID autopilots as a self-contained C99 library
(:mod:`.design`: the design's constants; :mod:`.library`: the files, the CMake build, the
manifest), and that library flown back in the workbench's closed loop (:mod:`.sil`).

The generated code keeps the Python controller's arithmetic step for step, so the
back-to-back test (tests/export) holds the two to 1e-9 of each actuator's range.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..control.autopilot import CruiseAutopilot, GlideAutopilot

from .design import C_LOOPS, CDesign, c_design
from .library import build_library, read_manifest, sil_library, sources_hash, toolchain, write_library
from .sil import SILController, check_request

__all__ = ["CDesign", "c_design", "C_LOOPS", "toolchain", "write_library", "build_library", "read_manifest",
           "sil_library", "sources_hash", "SILController", "check_request", "export_controller"]


def export_controller(ctrl: CruiseAutopilot | GlideAutopilot, folder: Path,
                      provenance: dict[str, Any] | None = None) -> dict[str, Any]:
    """Write and build the C library of a PID autopilot into ``folder``; the manifest's
    build measurements (:func:`build_library`) are returned."""
    write_library(c_design(ctrl), folder, provenance or {})
    return build_library(folder)
