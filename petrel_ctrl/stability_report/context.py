"""What the report's sections share: the build's bookkeeping (:class:`_Run`), the
context passed from section to section (:class:`_Context`), and the row formatters."""

from __future__ import annotations

import contextlib
import math
import sys
import time
import traceback
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from .. import analysis, envelope, plotting, trim
from ..params import Vehicle
from ..signals import CONTROL_NAMES, CONTROL_UNITS, STATE_NAMES, STATE_UNITS

__all__ = ["SENSORS", "format_number"]


#: Outputs assumed measured for the observability section: depth and the attitude (AHRS).
SENSORS = ("z", "phi", "theta", "psi")
_MODE_INPUTS = {"cruise": ("n", "delta_h", "delta_v"), "glide": ("m0", "lp", "gamma_r")}
_FAMILY_MODE = {spec.name: spec.mode for spec in envelope.ENVELOPE}
_SWEEP_LABEL = {"speed": "speed [m/s]", "path_angle": "glide path angle [deg]",
                "radius": "turning radius [m]"}
_EIG_GROUPS = {
    "thrust": ("Straight cruise (colour: speed)", ["cruise", "cruise heavy"]),
    "turn": ("Level turns at n = 13.3 rev/s (colour: radius)", ["turn"]),
    "glide": ("Straight glides, |m0| = 0.5 kg (colour: path angle)", ["glide down", "glide up"]),
    "spiral": ("Glide spirals, m0 = 0.5 kg, lp = 0.01 m (colour: radius)", ["spiral"]),
}
_VALIDITY_FAMILIES = ("cruise", "glide down")
_VALIDITY_OUTPUTS = {"n": ("u", "theta"), "delta_h": ("theta", "z"), "delta_v": ("r", "psi"),
                     "m0": ("path_angle", "u"), "lp": ("theta", "path_angle"), "gamma_r": ("phi", "r")}
_DEG = 180.0 / math.pi
#: units of the signals of the design channels (SI, radians; n in rev/s)
_SIGNAL_UNITS = {**dict(zip(STATE_NAMES, STATE_UNITS)), **dict(zip(CONTROL_NAMES, CONTROL_UNITS)),
                 "path_angle": "rad", "depth_rate": "m/s", "speed": "m/s"}
#: Relative error of the linear prediction that bounds the linearisation's validity.
VALIDITY_THRESHOLD = 0.10


def format_number(x: Any) -> str:
    """How the report prints a number (4 significant digits; None as a dash)."""
    if x is None:
        return "—"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int):
        return str(x)
    if isinstance(x, float):
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
        if math.isnan(x):
            return "n/a"
        return f"{x:.4g}" if x != 0 else "0"  # no "-0" for a negated zero
    return str(x)


def _short_reason(reason: str | None) -> str:
    """First clause of a family's stop reason, with the active limits (the rest is in details)."""
    if not reason:
        return "complete"
    head = reason.split(": no equilibrium found")[0].split(": control limit")[0]
    lim = _best_point_limits(reason)
    if lim is not None:
        return f"{head}: no equilibrium (at the best point: {lim})" if lim != "none" else \
            f"{head}: no equilibrium (no limit active: the motion does not exist)"
    if "control limit reached" in reason:
        return f"{head}: control limit reached ({reason.split('(')[-1]}"
    return head


def _best_point_limits(reason: str) -> str | None:
    """The limits a TrimError reports active at the solver's best point, or None."""
    key = "limits active at the best point:"
    return reason.split(key)[1].split(";")[0].strip() if key in reason else None


def _no_trim_words(reason: str) -> str:
    """Why a family has no trim point, in short words (the solver's report is kept apart)."""
    lim = _best_point_limits(reason)
    return "no trim point for any value of its sweep" + (f" (at the solver's best point: {lim})" if lim else "")


def _sweep_display(sweep: str, value: float) -> float:
    return value * _DEG if sweep == "path_angle" else value


def _representative(points: tuple, k: int = 3) -> list[int]:
    n = len(points)
    return sorted({0, n // 2, n - 1})[:k] if n else []


def _trim_row(tp: trim.TrimPoint) -> dict[str, Any]:
    o = tp.outputs
    row = {
        "speed_mps": o["speed"], "path_angle_deg": o["path_angle"] * _DEG,
        "theta_deg": tp.x_named["theta"] * _DEG, "alpha_deg": o["alpha"] * _DEG, "phi_deg": tp.x_named["phi"] * _DEG,
        "beta_deg": o["beta"] * _DEG, "radius_m": None if math.isinf(o["radius"]) else o["radius"],
    }
    for name, unit, val in zip(CONTROL_NAMES, CONTROL_UNITS, tp.u):
        row[f"{name}_deg" if unit == "rad" else f"{name}_{unit.replace('/', 'p')}"] = (
            val * _DEG if unit == "rad" else float(val))
    row["residual"] = tp.residual
    return row


def _mode_row(m: analysis.Mode) -> dict[str, Any]:
    return {"re": m.eigenvalue.real, "im": m.eigenvalue.imag, "wn_radps": m.wn, "zeta": m.zeta,
            "time_constant_s": None if math.isinf(m.time_constant) else m.time_constant,
            "period_s": m.period, "label": m.label, "stable": m.stable}


def _spec_text(fam_name: str, tp: trim.TrimPoint) -> str:
    o = tp.outputs
    if fam_name.startswith("cruise"):
        return f"{fam_name}, V = {o['speed']:.4g} m/s"
    if fam_name.startswith("glide"):
        return f"{fam_name}, path {o['path_angle'] * _DEG:.4g} deg"
    return f"{fam_name}, R = {o['radius']:.4g} m"


def _raised_at(exc: BaseException) -> str:
    """Where an exception was raised: 'module.py:line in function'."""
    tb = traceback.extract_tb(exc.__traceback__)
    if not tb:
        return "?"
    f = tb[-1]
    return f"{Path(f.filename).name}:{f.lineno} in {f.name}"


class _Run:
    """Bookkeeping of one build: guarded sections, progress, written files."""

    def __init__(self, out_dir: Path, progress: bool, total: int) -> None:
        self.out_dir = out_dir
        self.failures: list[dict[str, str]] = []
        self.written: list[Path] = []
        #: each section's wall time [s], in the order built (what the report costs, and where)
        self.times: dict[str, float] = {}
        self.bar = tqdm(total=total, desc="stability report", unit="step", file=sys.stderr,
                        disable=not progress, leave=False)

    @contextlib.contextmanager
    def section(self, name: str) -> Iterator[None]:
        self.bar.set_postfix_str(name)
        t0 = time.perf_counter()
        try:
            yield
        except Exception as exc:  # noqa: BLE001  a failed section is reported, the rest go on
            self.failures.append({"section": name, "error": f"{type(exc).__name__}: {exc}",
                                  "where": _raised_at(exc)})
        finally:
            self.times[name] = time.perf_counter() - t0
            self.bar.update(1)

    def save(self, fig: Any, name: str) -> str:
        path = self.out_dir / name
        fig.savefig(path, dpi=100)
        plotting.close(fig)
        self.written.append(path)
        return name


@dataclass
class _Context:
    """What the sections of one build share: the inputs, the summary being written, the
    run's bookkeeping and the analysis results later sections use."""

    vehicle: Vehicle
    quick: bool
    out_dir: Path
    run: _Run
    S: dict[str, Any]
    families: dict[str, trim.Family] = field(default_factory=dict)
    points_modes: dict[str, list[list[analysis.Mode]]] = field(default_factory=dict)
    unanalysed: dict[str, str] = field(default_factory=dict)  # family -> why it has no modes
    #: designs shown beside the nominal ones: label -> a PID gains file (AutopilotGains)
    gains: dict[str, Any] = field(default_factory=dict)


def _channel_row(c: analysis.Channel) -> dict[str, Any]:
    def cx(z: np.ndarray) -> list[dict[str, float]]:
        return [{"re": float(x.real), "im": float(x.imag)} for x in sorted(z, key=lambda v: (v.real, v.imag))
                if x.imag >= -1e-12]

    return {"name": c.name, "input": c.input, "output": c.output, "dc_gain": c.dc_gain,
            "integrating": c.dc_gain is None, "poles": cx(c.poles), "zeros": cx(c.zeros),
            "rhp_zeros": int(np.sum(c.zeros.real > 1e-9))}
