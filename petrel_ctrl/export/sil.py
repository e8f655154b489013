"""Software in the loop: the generated C autopilot flown as a workbench controller.

:class:`SILController` loads an export's shared library (:func:`~.library.sil_library`,
built if need be) through ctypes and implements the
:class:`~petrel_ctrl.control.interface.Controller` protocol, so
:func:`petrel_ctrl.closed_loop.run`, ``sim --sil`` and the back-to-back tests fly the C
code on the nonlinear model exactly where they fly the Python.  Each instance owns its
own state struct (the library has no global mutable state), so several can fly at once.

Units: the protocol's (SI, radians; Table 3 units for the commands).
"""

from __future__ import annotations

import ctypes
import math
from pathlib import Path
from typing import Any

import numpy as np

from ..control.interface import Measurement, References
from ..errors import ExportError, InputError
from ..request import DesignRequest
from ..scenario import Scenario
from .library import read_manifest, sil_library

__all__ = ["SILController", "check_request"]

_N = 6
_ERRORS = {1: "a measurement or reference is not finite", 2: "stepped before it was started",
           3: "the design is not one this code flies"}


class _Meas(ctypes.Structure):
    _fields_ = [(n, ctypes.c_double) for n in ("z", "phi", "theta", "psi", "u", "q", "r")] + \
               [("act", ctypes.c_double * _N)]


class _Refs(ctypes.Structure):
    _fields_ = [("depth", ctypes.c_double), ("heading", ctypes.c_double), ("speed", ctypes.c_double)]


def _load(path: Path) -> ctypes.CDLL:
    lib = ctypes.CDLL(str(path))
    vec = ctypes.c_double * _N
    lib.petrel_controller_size.restype = ctypes.c_ulong
    lib.petrel_init.argtypes = [ctypes.c_void_p, ctypes.c_void_p]
    lib.petrel_start.argtypes = [ctypes.c_void_p, ctypes.POINTER(_Meas), ctypes.POINTER(_Refs), vec]
    lib.petrel_step.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.POINTER(_Meas), ctypes.POINTER(_Refs), vec]
    for f in (lib.petrel_init, lib.petrel_start, lib.petrel_step):
        f.restype = ctypes.c_int
    counter = lib.petrel_saturated_steps if hasattr(lib, "petrel_saturated_steps") else lib.petrel_count
    counter.argtypes, counter.restype = [ctypes.c_void_p, ctypes.c_int], ctypes.c_long
    lib.petrel_phase.argtypes, lib.petrel_phase.restype = [ctypes.c_void_p], ctypes.c_int
    return lib


def check_request(manifest: dict[str, Any], sc: Scenario, where: str | None = None) -> None:
    """Refuse to fly an export where its design does not belong: another mode, sample time
    [s] or glide band [m] than the scenario ``sc``'s (the C has them built in), or (cruise)
    another pitch bound [deg] than the one every controller of ``sc`` flies under.
    ``where`` names the scenario in the message (default: 'scenario <name>')."""
    where = where or f"scenario {sc.name}"
    d, mode = manifest["design"], sc.mode
    if manifest["mode"] != mode:
        raise InputError(f"the export is a {manifest['mode']} autopilot, {where} is a {mode} one")
    if manifest["sample_time_s"] != sc.dt:
        raise InputError(f"the export samples every {manifest['sample_time_s']:g} s, {where} every {sc.dt:g} s: "
                         "export it again for this sample time")
    if sc.glide is not None and tuple(d["band_m"]) != (sc.glide.depth_top, sc.glide.depth_bottom):
        raise InputError(f"the export's yo band is {d['band_m'][0]:g}-{d['band_m'][1]:g} m, {where}'s "
                         f"{sc.glide.depth_top:g}-{sc.glide.depth_bottom:g} m: export it again for this band")
    if mode != "cruise":
        return
    bound = DesignRequest.of(sc).pitch_bound_deg
    asked = (manifest.get("provenance") or {}).get("design_request") or {}
    if asked.get("pitch_bound_deg") not in (None, bound):
        raise InputError(f"the export was designed for a pitch bound of {asked['pitch_bound_deg']:g} deg, {where} "
                         f"flies every controller under {bound:g} deg: export it again for this scenario")
    if manifest["kind"] == "pid":
        th = math.degrees(d["loops"]["depth"]["u_max"])
        if not math.isclose(th, bound, rel_tol=1e-12):
            raise InputError(f"the export's pitch command limit is {th:g} deg, {where} flies every controller "
                             f"under {bound:g} deg: export it again for this scenario")


class SILController:
    """The C autopilot of an export folder, as a workbench controller (module docstring).

    Parameters
    ----------
    folder : path
        A folder written by ``petrel-ctrl export`` (built now if need be).

    ``events`` are the Python controller's: the PID's ``saturated_s`` per loop [s], the
    LQI's counts (steps, clipped, governed), and in glide the ``switches`` (time [s],
    depth [m], the phase switched to).
    """

    def __init__(self, folder: Path) -> None:
        self.folder = Path(folder)
        self.manifest = read_manifest(self.folder)
        if self.manifest.get("kind") not in ("pid", "lqi"):
            raise ExportError(f"{folder}: a {self.manifest.get('kind')!r} export; software in the loop flies "
                              "the PID and LQI exports")
        self.name: str = self.manifest["kind"]
        self.mode: str = self.manifest["mode"]
        self.h: float = float(self.manifest["sample_time_s"])
        self.loops: tuple[str, ...] = tuple(self.manifest["loops"])
        self._lib = _load(sil_library(self.folder))
        words = -(-int(self._lib.petrel_controller_size()) // 8)
        self._state = (ctypes.c_double * words)()  # aligned as a double, as the struct needs
        self._design = ctypes.addressof(ctypes.c_byte.in_dll(self._lib, "PETREL_DESIGN"))
        self._call(self._lib.petrel_init(self._state, self._design), "petrel_init")
        self._meas, self._refs, self._u = _Meas(), _Refs(), (ctypes.c_double * _N)()
        # numpy views on the structs: one vector copy a sample, not thirteen attribute sets
        self._m = np.ctypeslib.as_array(ctypes.cast(ctypes.pointer(self._meas), ctypes.POINTER(ctypes.c_double)),
                                        shape=(7 + _N,))
        self._r = np.ctypeslib.as_array(ctypes.cast(ctypes.pointer(self._refs), ctypes.POINTER(ctypes.c_double)),
                                        shape=(3,))
        self._u_view = np.ctypeslib.as_array(self._u)
        self.switches: list[dict[str, float]] = []

    def _call(self, rc: int, what: str) -> None:
        if rc != 0:
            raise InputError(f"{what} of the exported autopilot ({self.folder}) returned {rc}: "
                             f"{_ERRORS.get(rc, 'an unknown error')}")

    def _set(self, meas: Measurement, refs: References) -> None:
        m = self._m
        m[0], m[1], m[2], m[3], m[4], m[5], m[6] = meas.z, meas.phi, meas.theta, meas.psi, meas.u, meas.q, meas.r
        m[7:] = meas.act
        self._r[0], self._r[1], self._r[2] = refs.depth, refs.heading, refs.speed

    def _counters(self) -> list[int]:
        count = self._lib.petrel_saturated_steps if self.name == "pid" else self._lib.petrel_count
        return [int(count(self._state, k)) for k in range(len(self.loops))]

    def start(self, meas: Measurement, refs: References, u0: np.ndarray) -> None:
        """Engage (``petrel_start``): ``u0`` the actuators' current commands (6,)."""
        self._set(meas, refs)
        self._call(self._lib.petrel_start(self._state, self._meas, self._refs,
                                          (ctypes.c_double * _N)(*map(float, u0))), "petrel_start")

    def step(self, t: float, meas: Measurement, refs: References) -> np.ndarray:
        """The six commands for the sample at ``t`` [s] (``petrel_step``)."""
        self._set(meas, refs)
        glide = self.mode == "glide"
        before = int(self._lib.petrel_phase(self._state)) if glide else 0
        self._call(self._lib.petrel_step(self._state, float(t), self._meas, self._refs, self._u), "petrel_step")
        if glide:
            after = int(self._lib.petrel_phase(self._state))
            if after != before:
                self.switches.append({"t": t, "depth": meas.z, "to": "dive" if after == 0 else "climb"})
        return self._u_view.copy()

    @property
    def events(self) -> dict[str, Any]:
        counts = self._counters()
        if self.name == "lqi":  # the LQI's own counts, and its switches (none in cruise)
            return {**dict(zip(self.loops, counts)), "switches": list(self.switches)}
        ev: dict[str, Any] = {"saturated_s": {name: n * self.h for name, n in zip(self.loops, counts)}}
        if self.mode == "glide":
            ev["switches"] = list(self.switches)
        return ev
