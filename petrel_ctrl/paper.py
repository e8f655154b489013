"""The paper's section-4 motion simulations, their metrics and the validation table.

Schedules follow the paper (sec. 4.1-4.4) in this model's control signs (docs/model.md sec. 1,
12: the paper's "dive with delta_h = 0.139" is delta_h = -0.139 here).  Metrics are taken
from the simulated trajectory as the paper reports them: steady turning diameters from a
least-squares circle through the horizontal track of the steady part, speeds and angles
as means over the steady part, depths at the stated time.  Published values are
magnitudes, so the model's are compared as magnitudes.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict, dataclass

import numpy as np

from .params import Vehicle
from .simulate import Segment, SimResult, simulate

__all__ = [
    "CASES",
    "PUBLISHED",
    "ValidationRow",
    "circle_fit",
    "Case",
    "CaseResult",
    "run_case",
    "run_all",
    "validation_table",
    "validation_markdown", "case_metrics"]

_N = 13.3  # propeller speed of the thrust-mode cases [rev/s] (A12)


def _schedule_41(circles: int = 1, dive_s: float = 30.0) -> list[Segment]:
    return [
        Segment(duration=30.0, controls={"n": _N}, label="surge"),
        Segment(duration=200.0 * circles, controls={"n": _N, "delta_v": 0.78},
                until_heading_change_rad=2 * math.pi * circles, label="swerve"),
        Segment(duration=dive_s, controls={"n": _N, "delta_h": -0.139}, label="dive"),
    ]


def _schedule_41_held() -> list[Segment]:
    # Reconstruction choice: in R1 the paper's single circle takes 19 s, too short for the
    # sway-yaw transient (time constant 2.7 s) to settle on its second half (D 9.68 m vs
    # 9.39 m steady), and the 30 s dive ends 0.5 deg short of its steady pitch.  The
    # paper reports steady values, so the 4.1 metrics are measured with the same controls
    # held: three circles (fit on the last) and a 120 s dive (mean of the last 10 s).
    return _schedule_41(circles=3, dive_s=120.0)


def _schedule_42() -> list[Segment]:
    return [
        Segment(duration=250.0, controls={"n": _N, "delta_h": -0.09, "delta_v": 0.35}, label="down"),
        Segment(duration=60.0, controls={"n": _N}, label="level"),
        Segment(duration=250.0, controls={"n": _N, "delta_h": 0.09, "delta_v": 0.35}, label="up"),
    ]


def _schedule_43() -> list[Segment]:
    dive = {"m0": 0.5, "lp": 0.05}
    climb = {"m0": -0.5, "lp": -0.05}
    return [
        Segment(duration=200.0, controls=dive, label="dive 1"),
        Segment(duration=200.0, controls=climb, label="climb 1"),
        Segment(duration=200.0, controls=dive, label="dive 2"),
        Segment(duration=200.0, controls=climb, label="climb 2"),
    ]


def _schedule_44() -> list[Segment]:
    return [Segment(duration=4000.0, controls={"m0": 0.5, "lp": 0.01, "gamma_r": 0.35}, label="spiral")]


@dataclass(frozen=True)
class Case:
    """A paper case: the schedule as published and, where that is too short to reach the
    steady motion the paper reports, the same controls held longer for the metrics."""

    title: str
    schedule: Callable[[], list[Segment]]
    dt: float  # output sample spacing [s]
    held: Callable[[], list[Segment]] | None = None


CASES: dict[str, Case] = {
    "4.1": Case("Basic motion in thrust operation: surge, swerve, dive", _schedule_41, 0.05,
                _schedule_41_held),
    "4.2": Case("Helix motion in thrust operation", _schedule_42, 0.1),
    "4.3": Case("Zigzag motion in glide operation", _schedule_43, 0.1),
    "4.4": Case("Spiral motion in glide operation", _schedule_44, 0.5),
}

#: Published results (paper sec. 4; docs/model.md sec. 14): (case, quantity, unit, value).
PUBLISHED: tuple[tuple[str, str, str, float], ...] = (
    ("4.1 surge", "max forward speed", "m/s", 1.92),
    ("4.1 swerve", "turning diameter", "m", 18.65),
    ("4.1 swerve", "speed", "m/s", 1.57),
    ("4.1 dive", "pitch", "deg", 17.90),
    ("4.2 helix", "helix diameter", "m", 40.64),
    ("4.2 helix", "resultant speed", "m/s", 1.85),
    ("4.2 helix", "depth at 250 s", "m", 75.77),
    ("4.3 zigzag", "pitch", "deg", 27.02),
    ("4.3 zigzag", "attack angle", "deg", 4.59),
    ("4.3 zigzag", "glide path angle", "deg", 31.61),
    ("4.3 zigzag", "speed", "m/s", 0.48),
    ("4.3 zigzag", "depth at 200 s", "m", 45.75),
    ("4.4 spiral", "turning diameter", "m", 224.51),
    ("4.4 spiral", "speed", "m/s", 0.39),
    ("4.4 spiral", "vertical speed", "m/s", 0.18),
    ("4.4 spiral", "attack angle", "deg", 7.33),
    ("4.4 spiral", "pitch", "deg", 20.35),
)

# Why a result may differ by more than 10 % (docs/model.md sec. 11, 14): the paper's own
# inconsistencies, not tuning gaps.  Keyed "<case>/<quantity>".
_RIGHTING = (
    "pitch needs a righting arm sum(m z) of 2.84 kg m in thrust mode (z_w = 0.150) but 2.35 kg m "
    "in glide (z_w = 0.123): one z_w cannot meet both (docs/model.md sec. 11)"
)
_ALPHA = (
    "the published attack angles need Z_alpha ~ 8 (glide 8.3/7.8, spiral 7.2/8.0); Table 2's "
    "Z_alpha = 10 gives smaller angles under every reading (docs/model.md sec. 11)"
)
_TURN = (
    "eq. 20 literal (no Kirchhoff added-mass terms, A5) with the printed N_dv = 0.21 (A17: rudder "
    "centre of pressure 3.19 m aft) turns tighter; closed form 9.66 m; reading B's (m + l22) v r "
    "surge term and N_dv = 0.126 reproduce the turn (docs/model.md sec. 11)"
)
REASONS: dict[str, str] = {
    "4.1 swerve/turning diameter": _TURN,
    "4.2 helix/helix diameter": _TURN,
    "4.1 dive/pitch": "thrust-mode " + _RIGHTING,
    "4.2 helix/depth at 250 s": "the helix descends at the thrust-mode pitch: " + _RIGHTING,
    "4.3 zigzag/pitch": "glide " + _RIGHTING + "; a compromise z_w lowers glide pitch",
    "4.3 zigzag/glide path angle": "follows the glide pitch: " + _RIGHTING,
    "4.3 zigzag/speed": "follows the glide pitch (a flatter glide is slower): " + _RIGHTING,
    "4.3 zigzag/depth at 200 s": "follows the glide path and speed: " + _RIGHTING,
    "4.3 zigzag/attack angle": _ALPHA,
    "4.4 spiral/attack angle": _ALPHA,
    "4.4 spiral/turning diameter": (
        "with only the 3-kg roll mass on l_rr (A14 'r') the spiral banks ~1.1 deg, D ~ 950 m; with "
        "the pitch battery swinging too ('p+r', 12 kg) ~4.5 deg, D ~ 237 m (docs/model.md sec. 11)"
    ),
    "4.4 spiral/vertical speed": "follows the glide pitch and path: " + _RIGHTING,
    "4.4 spiral/pitch": "glide " + _RIGHTING,
    "4.4 spiral/speed": "follows the glide pitch and path: " + _RIGHTING,
}


@dataclass(frozen=True)
class ValidationRow:
    """One line of the validation table; ``kind`` is 'prediction' or 'calibration target'."""

    case: str
    quantity: str
    unit: str
    paper: float
    model: float
    rel_error: float
    kind: str
    reason: str

    def to_dict(self) -> dict[str, object]:
        return asdict(self)


def circle_fit(x: np.ndarray, y: np.ndarray) -> tuple[float, float, float, float]:
    """Least-squares circle through points (Kasa fit): (x_c, y_c, radius, rms residual) [m]."""
    A = np.column_stack([x, y, np.ones_like(x)])
    b = -(x**2 + y**2)
    (D, E, F), *_ = np.linalg.lstsq(A, b, rcond=None)
    xc, yc = -D / 2, -E / 2
    R = math.sqrt(max(xc**2 + yc**2 - F, 0.0))
    rms = float(np.sqrt(np.mean((np.hypot(x - xc, y - yc) - R) ** 2)))
    return float(xc), float(yc), R, rms


def _steady(seg: SimResult, fraction: float) -> SimResult:
    """The last ``fraction`` of a segment: its steady part."""
    t0, t1 = seg.t[0], seg.t[-1]
    return seg.between(t1 - fraction * (t1 - t0), t1)


def _mean_deg(a: np.ndarray) -> float:
    return float(np.degrees(np.mean(a)))


def case_metrics(case: str, res: SimResult) -> dict[tuple[str, str], float]:
    """Metrics of one case from its simulation: {(case label, quantity): value}."""
    m: dict[tuple[str, str], float] = {}
    if case == "4.1":  # from the held schedule (see _schedule_41_held)
        m[("4.1 surge", "max forward speed")] = float(res.segment("surge")["speed"].max())
        sw = _steady(res.segment("swerve"), 1 / 3)  # the last of three circles
        m[("4.1 swerve", "turning diameter")] = 2 * circle_fit(sw["x"], sw["y"])[2]
        m[("4.1 swerve", "speed")] = float(sw["speed"].mean())
        dive = res.segment("dive")
        m[("4.1 dive", "pitch")] = abs(_mean_deg(dive.between(dive.t[-1] - 10, dive.t[-1])["theta"]))
    elif case == "4.2":
        down = res.segment("down")
        st = _steady(down, 0.5)
        m[("4.2 helix", "helix diameter")] = 2 * circle_fit(st["x"], st["y"])[2]
        m[("4.2 helix", "resultant speed")] = float(st["speed"].mean())
        m[("4.2 helix", "depth at 250 s")] = float(down["z"][-1])
    elif case == "4.3":
        # 150-200 s of the first dive: 2.5 periods of the 20 s pitch-surge oscillation,
        # whose amplitude has decayed to a few per cent (docs/model.md sec. 13).
        d1 = res.segment("dive 1")
        st = _steady(d1, 0.25)
        m[("4.3 zigzag", "pitch")] = abs(_mean_deg(st["theta"]))
        m[("4.3 zigzag", "attack angle")] = abs(_mean_deg(st["alpha"]))
        m[("4.3 zigzag", "glide path angle")] = abs(_mean_deg(st["path_angle"]))
        m[("4.3 zigzag", "speed")] = float(st["speed"].mean())
        m[("4.3 zigzag", "depth at 200 s")] = float(d1["z"][-1])
    elif case == "4.4":
        st = _steady(res.segment("spiral"), 0.25)
        m[("4.4 spiral", "turning diameter")] = 2 * circle_fit(st["x"], st["y"])[2]
        m[("4.4 spiral", "speed")] = float(st["speed"].mean())
        # v_down = -V sin(path angle), exactly (the path angle is that of the NED velocity).
        m[("4.4 spiral", "vertical speed")] = float(np.mean(st["speed"] * np.sin(-st["path_angle"])))
        m[("4.4 spiral", "attack angle")] = abs(_mean_deg(st["alpha"]))
        m[("4.4 spiral", "pitch")] = abs(_mean_deg(st["theta"]))
    else:
        raise KeyError(f"unknown case {case!r}; expected one of {sorted(CASES)}")
    return m


@dataclass(frozen=True)
class CaseResult:
    """Simulations of one case: as published (``sim``) and the run its metrics come from."""

    sim: SimResult
    metrics_run: SimResult


def run_case(vehicle: Vehicle, case: str) -> CaseResult:
    """Simulate one paper case ('4.1' ... '4.4') from the paper's initial state."""
    if case not in CASES:
        raise KeyError(f"unknown case {case!r}; expected one of {sorted(CASES)}")
    c = CASES[case]
    sim = simulate(vehicle, c.schedule(), dt=c.dt)
    held = simulate(vehicle, c.held(), dt=c.dt) if c.held is not None else sim
    return CaseResult(sim, held)


def run_all(vehicle: Vehicle) -> dict[str, CaseResult]:
    """Simulate every paper case: {case id: CaseResult}."""
    return {case: run_case(vehicle, case) for case in CASES}


def validation_table(vehicle: Vehicle, results: dict[str, CaseResult]) -> list[ValidationRow]:
    """Compare every published number with the model's, in the order of :data:`PUBLISHED`.

    A quantity the parameter set was fitted or chosen to match (its
    :meth:`Vehicle.calibration_targets`) is a 'calibration target', the rest predictions.
    Errors above 10 % carry the reason (docs/model.md sec. 11).
    """
    metrics: dict[tuple[str, str], float] = {}
    for case, res in results.items():
        metrics.update(case_metrics(case, res.metrics_run))
    targets = vehicle.calibration_targets()
    rows = []
    for case, quantity, unit, paper in PUBLISHED:
        if (case, quantity) not in metrics:
            continue
        model = metrics[(case, quantity)]
        rel = (model - paper) / paper
        key = f"{case}/{quantity}"
        reason = REASONS.get(key, "no explanation recorded") if abs(rel) > 0.10 else ""
        kind = "calibration target" if key in targets else "prediction"
        rows.append(ValidationRow(case, quantity, unit, paper, model, rel, kind, reason))
    return rows


def validation_markdown(vehicle: Vehicle, rows: list[ValidationRow]) -> str:
    """The validation table as Markdown, with the reason beside every error above 10 %."""
    lines = [
        f"# Validation against the paper: {vehicle.name}, reading {vehicle.reading}",
        "",
        vehicle.description,
        "",
        "| case | quantity | unit | paper | model | error | kind | reason (errors > 10 %) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r.case} | {r.quantity} | {r.unit} | {r.paper:.4g} | {r.model:.4g} | "
            f"{100 * r.rel_error:+.1f} % | {r.kind} | {r.reason} |"
        )
    lines += [
        "",
        "Published values are magnitudes. No reading of the paper's tables meets every "
        "published number (docs/model.md sec. 11); the reasons above are those inconsistencies.",
        "",
    ]
    return "\n".join(lines)
