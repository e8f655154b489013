"""PID tuning from the linear models, the way a designer uses MATLAB's pidtune.

For a SISO plant G(s) and a target (crossover frequency or automatic, phase margin,
default 60 deg, gain margin >= 6 dB), the controller

    C(s) = kp + ki / s + kd s / (t_f s + 1),   ki = kp wc / a,   t_f = (kd / kp) / N

is solved exactly at the crossover wc so that C(j wc) G(j wc) = 1 at the phase
-180 deg + PM, with the zero-order hold's half-sample delay e^(-s h/2) included in G.
Without a given wc the highest crossover on a grid whose design meets the phase margin,
the gain margin and closed-loop stability is taken (the fastest loop the margins allow).
Every design is checked afterwards by independent margins of the loop with the delay as a
Pade approximant, and reported with the achieved margins, closed-loop bandwidth and step
metrics.

Cascades: inner loops are tuned first; the outer plant is the inner loop closed on the
multivariable linear model, and the outer crossover is kept a factor ``separation`` below
the inner one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import control
import numpy as np
import scipy.optimize

from ..analysis import Margins, frequency_response, margins
from ..errors import InputError, TuningError
from .pid import PIDGains

__all__ = ["LoopTarget", "TunedLoop", "pid_tf", "tune_pid", "close_loop_on", "TuningError"]


@dataclass(frozen=True, kw_only=True)
class LoopTarget:
    """What a tuned loop must meet.

    Attributes
    ----------
    crossover : float, optional
        Gain-crossover frequency [rad/s]; None: the fastest the margins allow.
    phase_margin_deg : float
        Phase margin at the crossover [deg] (default 60).
    gain_margin_db : float
        Smallest gain margin accepted [dB] (default 6).
    structure : {'PID', 'PI', 'PD', 'P'}
    integral_ratio : float
        a in ki = kp wc / a: the integral zero a factor a below the crossover.
    derivative_filter : float
        N in t_f = Td / N.
    max_crossover : float
        Upper end of the automatic crossover search [rad/s].
    """

    crossover: float | None = None
    phase_margin_deg: float = 60.0
    gain_margin_db: float = 6.0
    structure: str = "PID"
    integral_ratio: float = 5.0
    derivative_filter: float = 10.0
    max_crossover: float = 5.0

    def __post_init__(self) -> None:
        if self.structure not in ("PID", "PI", "PD", "P"):
            raise InputError(f"structure = {self.structure!r}: expected PID, PI, PD or P")
        if not 10.0 <= self.phase_margin_deg <= 89.0:
            raise InputError(f"phase_margin_deg = {self.phase_margin_deg}: expected in [10, 89]")
        if self.crossover is not None and not self.crossover > 0:
            raise InputError(f"crossover = {self.crossover}: expected > 0 rad/s")
        if not self.gain_margin_db >= 0:
            raise InputError(f"gain_margin_db = {self.gain_margin_db}: expected >= 0")


@dataclass(frozen=True)
class TunedLoop:
    """A tuned loop and what it achieves on the linear plant.

    Attributes
    ----------
    name : str
    gains : PIDGains
        In the loop's SI units (e.g. rad of rudder per rad of pitch).
    sign : float
        Sign of the plant gain (the gains carry it, so the loop gain is positive).
    crossover : float
        Design crossover [rad/s].
    margins : Margins
        Achieved margins (independent check, delay by Pade).
    bandwidth : float
        Closed-loop -3 dB bandwidth [rad/s] (nan if none).
    step : dict
        Closed-loop step metrics of the linear loop: rise_time_s, overshoot_pct,
        settling_time_s.
    closed_loop_poles : ndarray
    explanation : str
    plant, controller, loop : control.TransferFunction
    """

    name: str
    gains: PIDGains
    sign: float
    crossover: float
    margins: Margins
    bandwidth: float
    step: dict[str, float]
    closed_loop_poles: np.ndarray
    explanation: str
    plant: control.TransferFunction = field(repr=False)
    controller: control.TransferFunction = field(repr=False)
    loop: control.TransferFunction = field(repr=False)

    def summary(self) -> dict[str, object]:
        """Gains, achieved margins, bandwidth, step metrics, closed-loop poles (SI, deg, dB)."""
        m = self.margins
        poles = sorted(self.closed_loop_poles, key=lambda z: (z.real, z.imag))
        osc = [p for p in poles if p.imag > 1e-9 and abs(p) > 0]
        return {
            "loop": self.name, "kp": self.gains.kp, "ki": self.gains.ki, "kd": self.gains.kd,
            "t_f_s": self.gains.t_f, "crossover_radps": self.crossover,
            "phase_margin_deg": m.phase_margin, "gain_margin_db": m.gain_margin_db,
            "delay_margin_s": m.delay_margin, "disk_margin": m.disk_margin,
            "bandwidth_radps": self.bandwidth, **self.step,
            "slowest_pole": max((p.real for p in poles), default=None),
            "least_damping": min((-p.real / abs(p) for p in osc), default=None),
            "poles": [{"re": float(p.real), "im": float(p.imag)} for p in poles if p.imag >= -1e-12],
            "explanation": self.explanation,
        }


def pid_tf(g: PIDGains) -> control.TransferFunction:
    """C(s) = kp + ki/s + kd s/(t_f s + 1) of the error-feedback form."""
    s = control.tf("s")
    c = control.tf([g.kp], [1])
    if g.ki:
        c = c + g.ki / s
    if g.kd:
        c = c + g.kd * s / (g.t_f * s + 1)
    return control.tf(c)


def _C(g: PIDGains, w: float) -> complex:
    jw = 1j * w
    return g.kp + (g.ki / jw if g.ki else 0) + (g.kd * jw / (g.t_f * jw + 1) if g.kd else 0)


def _integrators(G: control.TransferFunction) -> int:
    return int(np.sum(np.abs(G.poles()) < 1e-7))


def _plant_sign(G: control.TransferFunction) -> float:
    k = _integrators(G)
    w = 1e-5
    g = complex(frequency_response(G, np.array([w]))[0]) * (1j * w) ** k
    return 1.0 if g.real >= 0 else -1.0


def _design(Gd: complex, wc: float, target: LoopTarget) -> PIDGains | None:
    """Gains meeting |C G| = 1, arg C G = -180 + PM at wc, or None if the structure cannot."""
    phi = math.radians(-180.0 + target.phase_margin_deg) - np.angle(Gd)
    phi = (phi + math.pi) % (2 * math.pi) - math.pi  # controller phase needed, in (-pi, pi]
    mag = 1.0 / abs(Gd)
    a, N, st = target.integral_ratio, target.derivative_filter, target.structure
    if st == "P":
        return PIDGains(kp=mag) if abs(phi) < math.radians(5) else None
    if st in ("PI", "PID") and phi <= -math.pi / 2 + 1e-3:
        # The plant has more phase than the margin needs (below a lightly damped resonance,
        # or a slow actuator's corner): no PI meets PM exactly, but integral action alone
        # (phase -90 deg) gives PM = 90 deg + arg G >= the target; _check verifies it.
        return PIDGains(kp=0.0, ki=mag * wc)
    if st == "PI" or (st == "PID" and phi < -math.atan(1 / a)):
        # PI: phase -atan(ki / (kp wc)) = phi, needs phi in (-90, 0]
        if not phi <= 0:
            return None
        kp = mag * math.cos(phi)
        return PIDGains(kp=kp, ki=-kp * wc * math.tan(phi))
    if not -math.pi / 2 + 0.05 < phi < math.radians(80):
        return None
    ki_ratio = 0.0 if st == "PD" else 1.0 / a

    def gains(z: np.ndarray) -> PIDGains:
        kp, kd = z
        return PIDGains(kp=kp, ki=kp * wc * ki_ratio, kd=kd, t_f=abs(kd / kp) / N if kp else 0.0)

    # no-filter start: C = kp (1 + j (Td wc - 1/(a)) ) ...
    kp0 = mag * math.cos(phi)
    kd0 = kp0 * (math.tan(phi) + ki_ratio) / wc
    target_c = mag * np.exp(1j * phi)

    def res(z: np.ndarray) -> list[float]:
        d = _C(gains(z), wc) - target_c
        return [d.real / mag, d.imag / mag]

    sol, info, ok, _ = scipy.optimize.fsolve(res, [kp0, max(kd0, 0.0)], full_output=True, xtol=1e-12)
    g = gains(sol)
    if ok != 1 or g.kp <= 0 or g.kd < 0 or abs(_C(g, wc) - target_c) > 1e-6 * mag:
        return None
    return g


def _check(G: control.TransferFunction, g: PIDGains, h: float, target: LoopTarget) -> tuple[bool, control.TransferFunction]:
    """Independent check of a design: closed-loop poles and classical margins of the loop
    with the ZOH delay as a 3rd-order Pade approximant (cheap checks; the disk margin is
    computed once, for the design kept)."""
    C = pid_tf(g)
    delay = control.tf(*control.pade(h / 2, 3)) if h > 0 else control.tf(1, 1)
    L = control.tf(C * G * delay)
    if not bool(np.all(control.feedback(L, 1).poles().real < -1e-9)):
        return False, L
    gm, pm, *_ = control.stability_margins(L)
    gm_ok = (not np.isfinite(gm)) or 20 * math.log10(gm) >= target.gain_margin_db - 1e-6
    return gm_ok and pm >= target.phase_margin_deg - 1.0, L


def tune_pid(
    G: control.TransferFunction,
    target: LoopTarget = LoopTarget(),
    *,
    h: float = 0.0,
    name: str = "loop",
    max_crossover: float | None = None,
) -> TunedLoop:
    """Tune a PID on the SISO plant G (continuous, SI units) for ``target``.

    Parameters
    ----------
    G : control.TransferFunction
    target : LoopTarget
    h : float
        Controller sample time [s]; its half-sample ZOH delay is designed for.
    name : str
    max_crossover : float, optional
        A further cap on the crossover [rad/s] (a cascade's outer loop: the inner
        crossover over the separation factor).

    Raises
    ------
    TuningError
        No crossover on the grid gives a design meeting the target (says what was tried).
    """
    sign = _plant_sign(G)
    Gs = control.tf(sign * G)
    cap = min(target.max_crossover, max_crossover or math.inf, math.pi / (4 * h) if h > 0 else math.inf)
    grid = [target.crossover] if target.crossover is not None else list(np.geomspace(cap, 1e-4, 80))
    tried = 0
    for wc in grid:
        Gd = complex(frequency_response(Gs, np.array([wc]))[0]) * np.exp(-1j * wc * h / 2)
        g = _design(Gd, wc, target)
        if g is None:
            continue
        tried += 1
        ok, L = _check(Gs, g, h, target)
        if not ok:
            continue
        m = margins(L)
        T = control.feedback(L, 1)
        try:
            bw = float(control.bandwidth(T))
        except Exception:  # noqa: BLE001  python-control raises when |T| never drops 3 dB
            bw = math.nan
        info = control.step_info(T, SettlingTimeThreshold=0.02)
        step = {"rise_time_s": float(info["RiseTime"]), "overshoot_pct": float(info["Overshoot"]),
                "settling_time_s": float(info["SettlingTime"])}
        lead = math.degrees(np.angle(_C(g, wc)))
        kind = "I (integral only: the plant has more phase than the margin needs)" if g.kp == 0 else (
            "PI" if g.kd == 0 and g.ki else ("PD" if g.ki == 0 and g.kd else target.structure))
        why = (f"{kind} at crossover {wc:.3g} rad/s"
               + (" (given)" if target.crossover is not None else
                  f" (the highest of the search below {cap:.3g} rad/s meeting PM >= "
                  f"{target.phase_margin_deg:g} deg, GM >= {target.gain_margin_db:g} dB and a "
                  "stable closed loop)")
               + f"; plant phase there {math.degrees(np.angle(Gd)):.1f} deg incl. the ZOH delay h/2 = "
               f"{h / 2:g} s, controller phase {lead:+.1f} deg; integral zero at wc/{target.integral_ratio:g}, "
               f"derivative filter Td/{target.derivative_filter:g}; plant sign {sign:+.0f}")
        g_signed = g.scaled(sign)
        return TunedLoop(name, g_signed, sign, float(wc), m, bw, step,
                         np.asarray(T.poles()), why, control.tf(G), pid_tf(g_signed), L)
    what = (f"crossover {target.crossover:g} rad/s" if target.crossover is not None
            else f"crossovers from {cap:.3g} down to 1e-4 rad/s ({tried} feasible designs checked)")
    raise TuningError(
        f"{name}: no {target.structure} controller meets PM >= {target.phase_margin_deg:g} deg and "
        f"GM >= {target.gain_margin_db:g} dB with a stable loop; tried {what}"
    )


def close_loop_on(sys: control.StateSpace, inp: str, meas: str, C: control.TransferFunction,
                  ref_name: str) -> control.StateSpace:
    """Close ``inp = C (r - meas)`` around the multivariable linear model ``sys``.

    Returns a state-space model whose input ``ref_name`` is the loop's set point, replacing
    ``inp`` (the other inputs kept), with all of ``sys``'s outputs: the plant an outer loop
    sees.
    """
    i = list(sys.input_labels).index(inp)
    o = list(sys.output_labels).index(meas)
    Cs = control.ss(C)
    A, B, Cm, D = (np.asarray(m) for m in (sys.A, sys.B, sys.C, sys.D))
    if np.any(np.abs(D[o]) > 0):
        raise InputError(f"close_loop_on: output {meas!r} has direct feedthrough; not supported")
    Ac, Bc, Cc, Dc = (np.asarray(m) for m in (Cs.A, Cs.B, Cs.C, Cs.D))
    bi = B[:, [i]]
    nc = Ac.shape[0]
    Acl = np.block([[A - bi @ Dc @ Cm[[o]], bi @ Cc], [-Bc @ Cm[[o]], Ac]])
    others = [k for k in range(B.shape[1]) if k != i]
    Bcl = np.block([[bi @ Dc, B[:, others]], [Bc, np.zeros((nc, len(others)))]])
    Ccl = np.hstack([Cm - D[:, [i]] @ Dc @ Cm[[o]], D[:, [i]] @ Cc])
    Dcl = np.hstack([D[:, [i]] @ Dc, D[:, others]])
    names_in = [ref_name] + [sys.input_labels[k] for k in others]
    states = list(sys.state_labels) + [f"{inp}_pid{k}" for k in range(nc)]
    return control.ss(Acl, Bcl, Ccl, Dcl, inputs=names_in, outputs=list(sys.output_labels),
                      states=states)
