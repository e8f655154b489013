"""The exported C library on disk: its files, its build by CMake, and its manifest.

A folder written by :func:`write_library` holds::

    include/petrel_autopilot.h   the kind's design and state structs (the caller owns the state)
    include/petrel_io.h          the measurement and reference records, codes, modes
    include/petrel_api.h         init/start/step and the accessors (every kind the same)
    include/petrel_sizes.h       this design's dimensions (generated)
    src/petrel_autopilot.c       the kind's code (the same for every design of the kind)
    src/petrel_common.h          what the kinds' code shares (the heading wrap)
    src/petrel_design.c          this design's constants (generated)
    src/petrel_footprint.c       prints the static memory; the smallest use of the API
    CMakeLists.txt               C99, -Wall -Wextra -Werror -pedantic, no FP contraction
    manifest.json                the design it came from and what the build measured
    build/                       the CMake build (static, shared for SIL, footprint)

:func:`build_library` compiles it with the machine's CMake and C compiler and measures
the code size (``size``), the static memory (``petrel_footprint``) and that no dynamic
allocation is linked (``nm``).  No compiler: an :class:`~petrel_ctrl.errors.ExportError`
that says what is missing.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
from importlib import resources
from pathlib import Path
from typing import Any

from ..codegen import library_folder
from ..errors import ExportError
from .design import CDesign

__all__ = ["MANIFEST", "toolchain", "write_library", "build_library", "read_manifest", "sil_library", "sources_hash"]

MANIFEST = "manifest.json"
#: what marks a folder as an export (a manifest without it is a user's file, never replaced)
_FORMAT = "petrel-ctrl C export 1"
#: the library's fixed files by kind: path in the library -> the package's source
_SHARED = {"include/petrel_io.h": "petrel_io.h", "include/petrel_api.h": "petrel_api.h",
           "src/petrel_common.h": "petrel_common.h", "src/petrel_footprint.c": "petrel_footprint.c",
           "CMakeLists.txt": "CMakeLists.txt"}
_STATIC = {
    "pid": {"include/petrel_autopilot.h": "petrel_autopilot.h", "src/petrel_autopilot.c": "petrel_autopilot.c",
            **_SHARED},
    "lqi": {"include/petrel_autopilot.h": "petrel_lqi.h", "src/petrel_autopilot.c": "petrel_lqi.c", **_SHARED},
}
_ALLOCATORS = ("malloc", "calloc", "realloc", "free", "aligned_alloc", "posix_memalign")


def toolchain() -> dict[str, str]:
    """The tools the export needs, by name -> path: cmake, a C compiler (``$CC``, cc, gcc
    or clang), size and nm.  A missing one is an :class:`ExportError` naming it."""
    found: dict[str, str] = {}
    cc = os.environ.get("CC")
    candidates = {"cmake": ["cmake"], "C compiler": ([cc] if cc else []) + ["cc", "gcc", "clang"],
                  "size": ["size"], "nm": ["nm"]}
    for what, names in candidates.items():
        path = next((p for p in map(shutil.which, names) if p), None)
        if path is None:
            raise ExportError(f"exporting C needs {what} ({' or '.join(names)}) on the PATH, and this machine has "
                              "none: install it (Debian: apt-get install cmake gcc binutils)")
        found[what] = path
    return found


def _manifest_or_none(folder: Path) -> dict[str, Any] | None:
    """The folder's manifest if it is an export's (read once), else None."""
    try:
        m = json.loads((folder / MANIFEST).read_text("utf-8"))
    except (OSError, ValueError):
        return None
    return m if isinstance(m, dict) and m.get("format") == _FORMAT else None


def write_library(design: CDesign, folder: Path, provenance: dict[str, Any]) -> None:
    """Write the library's sources and a first manifest into ``folder``.

    ``folder`` must be new, empty, or an earlier export (its manifest says so), which is
    replaced; any other folder is refused (an :class:`ExportError`): the user's files are
    never written over.
    """
    folder = Path(folder)
    if folder.exists() and (not folder.is_dir() or (any(folder.iterdir()) and _manifest_or_none(folder) is None)):
        raise ExportError(f"--out {folder}: exists and is not an earlier export (no petrel-ctrl manifest.json "
                          "in it): give a new or empty folder")
    try:
        (folder / "include").mkdir(parents=True, exist_ok=True)
        (folder / "src").mkdir(exist_ok=True)
        src = resources.files("petrel_ctrl.export") / "c"
        for dest, name in _STATIC[design.kind].items():
            (folder / dest).write_text((src / name).read_text("utf-8"), "utf-8")
        (folder / "src" / "petrel_design.c").write_text(design.source, "utf-8")
        for dest, text in design.extra_files.items():
            (folder / dest).write_text(text, "utf-8")
    except OSError as exc:
        raise ExportError(f"--out {folder}: cannot write the library there ({exc.strerror or exc})") from None
    files = sorted([*_STATIC[design.kind], "src/petrel_design.c", *design.extra_files])
    _write_manifest(folder, {"format": _FORMAT, "kind": design.kind, "mode": design.mode, "sample_time_s": design.h,
                             "loops": list(design.loops), "design": design.summary, "provenance": provenance,
                             "files": files,
                             "api": {"header": "include/petrel_autopilot.h", "init": "petrel_init",
                                     "start": "petrel_start", "step": "petrel_step",
                                     "commands": ["m0", "lp", "gamma_r", "n", "delta_h", "delta_v"]},
                             "sources_sha256": sources_hash(folder, files)})


def sources_hash(folder: Path, files: list[str] | None = None) -> str:
    """The SHA-256 of an export's sources as they are now (what its manifest records
    after a build; a campaign's ``[sil]`` names it, so a changed export is refused):
    ``files``, or the manifest's list of them."""
    folder = Path(folder)
    if files is None:
        files = read_manifest(folder).get("files")
        if not isinstance(files, list) or not all(isinstance(f, str) for f in files):
            raise ExportError(f"{folder}: its {MANIFEST} lists no source files (an export of an earlier "
                              "petrel-ctrl, or an edited manifest): export it again")
    h = hashlib.sha256()
    for rel in files:
        h.update(rel.encode() + b"\0" + (folder / rel).read_bytes())
    return h.hexdigest()


def _write_manifest(folder: Path, manifest: dict[str, Any]) -> None:
    tmp = folder / (MANIFEST + ".tmp")
    tmp.write_text(json.dumps(manifest, indent=2, allow_nan=True) + "\n", "utf-8")
    tmp.replace(folder / MANIFEST)


def read_manifest(folder: Path) -> dict[str, Any]:
    """An export's manifest; a folder that is not one is an :class:`ExportError`."""
    m = _manifest_or_none(Path(folder))
    if m is None:
        raise ExportError(f"{folder}: not a folder written by 'petrel-ctrl export' (no petrel-ctrl {MANIFEST})")
    return m


def _run(cmd: list[str], what: str) -> str:
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    except (OSError, subprocess.TimeoutExpired) as exc:
        raise ExportError(f"{what}: {' '.join(cmd)} failed to run ({exc})") from None
    if p.returncode != 0:
        tail = "\n".join((p.stdout + p.stderr).strip().splitlines()[-15:])
        raise ExportError(f"{what}: {' '.join(cmd)} exited with status {p.returncode}:\n{tail}")
    return p.stdout


def build_library(folder: Path) -> dict[str, Any]:
    """Compile an export with CMake (Release) and measure it; the measurements are added
    to its manifest and returned: ``code_bytes`` (text, data, bss of the static library),
    ``static_memory_bytes`` (the controller state the caller owns and the design's
    constants), ``dynamic_allocation`` (any allocator linked; False is the promise)."""
    folder = Path(folder)
    manifest = read_manifest(folder)
    tools = toolchain()
    build = folder / "build"
    env_cc = [f"-DCMAKE_C_COMPILER={tools['C compiler']}"]
    _run([tools["cmake"], "-S", str(folder), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release", *env_cc],
         "configuring the C library")
    _run([tools["cmake"], "--build", str(build)], "building the C library")
    static = build / "libpetrel_autopilot.a"
    fields = _run([tools["size"], "--totals", str(static)], "measuring the code size").strip().splitlines()[-1].split()
    code = {"text": int(fields[0]), "data": int(fields[1]), "bss": int(fields[2])}
    undefined = _run([tools["nm"], "-u", str(static)], "listing the library's symbols").split()
    allocators = sorted(set(undefined) & set(_ALLOCATORS))
    memory = json.loads(_run([str(build / "petrel_footprint")], "running petrel_footprint"))
    measured = {"code_bytes": code, "static_memory_bytes": {"controller_state": memory["controller_state_bytes"],
                                                            "design_constants": memory["design_bytes"]},
                "dynamic_allocation": allocators or False,
                "compiler": tools["C compiler"], "flags": "-std=c99 -pedantic -Wall -Wextra -Werror -ffp-contract=off -O3"}
    manifest["build"] = measured
    manifest["sources_sha256"] = sources_hash(folder)
    _write_manifest(folder, manifest)
    return measured


def sil_library(folder: Path) -> Path:
    """The shared library of an export, built now if its sources changed since (or were
    never built), copied to a file named by its content: a process that loaded an older
    build of the same folder keeps it, and a new build is loaded as new."""
    folder = Path(folder)
    manifest = read_manifest(folder)
    so = folder / "build" / "libpetrel_autopilot_sil.so"
    if not so.is_file() or manifest.get("build") is None or manifest.get("sources_sha256") != sources_hash(folder):
        build_library(folder)
    data = so.read_bytes()
    digest = hashlib.sha256(data).hexdigest()[:16]
    cache = library_folder("sil")
    target = cache / f"libpetrel_autopilot_{digest}.so"
    if not target.is_file():
        tmp = cache / f".{digest}.{os.getpid()}.tmp"
        tmp.write_bytes(data)
        tmp.replace(target)
    return target
