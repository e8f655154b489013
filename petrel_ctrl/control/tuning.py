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

import dataclasses
import math
from dataclasses import dataclass, field

import control
import numpy as np
import scipy.optimize

from ..analysis import Margins, frequency_response, margins
from ..errors import InputError, TuningError
from .pid import PID, PIDGains, PIDLimits

__all__ = ["LoopTarget", "TunedLoop", "pid_tf", "tune_pid", "close_loop_on", "TuningError", "noise_gain",
           "dominant_damping"]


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
    min_damping : float
        Damping floor of the closed-loop oscillatory poles below the Nyquist frequency
        (default 0.25): margins alone passed an integral-only glide pitch loop whose
        pendulum rang at zeta = 0.05.  0.25 keeps the cruise heading loop's design (its
        least-damped pole has zeta = 0.298; a 0.3 floor dropped its crossover from 0.4 to
        0.008 rad/s); the glide pitch loop asks for 0.3.
    max_noise_gain : float, optional
        Largest RMS gain from white measurement noise to the command (:func:`noise_gain`,
        command unit per measured unit); None: no limit.  The glide heading PID had 36 (rad
        of roll-mass angle per rad of heading) and moved the roll mass 115 rad in 2400 s of
        0.2 deg heading noise.  With a limit, a PID target may settle for its PI, and the
        measurement gets the lightest low-pass t_y (on a grid of the crossover cap's time
        scale) that meets the limit.
    """

    crossover: float | None = None
    phase_margin_deg: float = 60.0
    gain_margin_db: float = 6.0
    structure: str = "PID"
    integral_ratio: float = 5.0
    derivative_filter: float = 10.0
    max_crossover: float = 5.0
    min_damping: float = 0.25
    max_noise_gain: float | None = None

    def __post_init__(self) -> None:
        if self.structure not in ("PID", "PI", "PD", "P"):
            raise InputError(f"structure = {self.structure!r}: expected PID, PI, PD or P")
        if not 10.0 <= self.phase_margin_deg <= 89.0:
            raise InputError(f"phase_margin_deg = {self.phase_margin_deg}: expected in [10, 89]")
        if self.crossover is not None and not self.crossover > 0:
            raise InputError(f"crossover = {self.crossover}: expected > 0 rad/s")
        if not self.gain_margin_db >= 0:
            raise InputError(f"gain_margin_db = {self.gain_margin_db}: expected >= 0")
        if not 0.0 <= self.min_damping < 1.0:
            raise InputError(f"min_damping = {self.min_damping}: expected in [0, 1)")
        if self.max_noise_gain is not None and not self.max_noise_gain > 0:
            raise InputError(f"max_noise_gain = {self.max_noise_gain}: expected > 0 or None")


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
    h : float
        Controller sample time [s] the loop was tuned for.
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
    h: float = 0.0

    @property
    def noise_gain(self) -> float:
        """Gain from measurement noise to the command (see :func:`noise_gain`)."""
        return noise_gain(self.gains.scaled(self.sign), self.crossover, self.h)

    @property
    def sensitivity_peak(self) -> float:
        """Ms = max |1 / (1 + L(j w))| up to the Nyquist frequency (1e3 rad/s for h = 0)."""
        w = np.geomspace(1e-5, math.pi / self.h if self.h > 0 else 1e3, 3000)
        return float(np.max(np.abs(1.0 / (1.0 + frequency_response(self.loop, w)))))

    def summary(self) -> dict[str, object]:
        """Gains, achieved margins, bandwidth, step metrics, closed-loop poles (SI, deg, dB)."""
        m = self.margins
        poles = sorted(self.closed_loop_poles, key=lambda z: (z.real, z.imag))
        osc = [p for p in poles if p.imag > 1e-9 and abs(p) > 0]
        return {
            "loop": self.name, "kp": self.gains.kp, "ki": self.gains.ki, "kd": self.gains.kd,
            "t_f_s": self.gains.t_f, "t_y_s": self.gains.t_y, "crossover_radps": self.crossover,
            "phase_margin_deg": m.phase_margin, "gain_margin_db": m.gain_margin_db,
            "delay_margin_s": m.delay_margin, "disk_margin": m.disk_margin,
            "bandwidth_radps": self.bandwidth, **self.step,
            "noise_gain": self.noise_gain, "sensitivity_peak": self.sensitivity_peak,
            "slowest_pole": max((p.real for p in poles), default=None),
            "least_damping": min((-p.real / abs(p) for p in osc), default=None),
            "poles": [{"re": float(p.real), "im": float(p.imag)} for p in poles if p.imag >= -1e-12],
            "explanation": self.explanation,
        }


def pid_tf(g: PIDGains) -> control.TransferFunction:
    """C(s) = (kp + ki/s + kd s/(t_f s + 1)) / (t_y s + 1), from the measurement to the command."""
    s = control.tf("s")
    c = control.tf([g.kp], [1])
    if g.ki:
        c = c + g.ki / s
    if g.kd:
        c = c + g.kd * s / (g.t_f * s + 1)
    if g.t_y:
        c = c / (g.t_y * s + 1)
    return control.tf(c)


def _C(g: PIDGains, w: float) -> complex:
    jw = 1j * w
    c = g.kp + (g.ki / jw if g.ki else 0) + (g.kd * jw / (g.t_f * jw + 1) if g.kd else 0)
    return c / (1 + jw * g.t_y)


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


def _check(G: control.TransferFunction, g: PIDGains, h: float, target: LoopTarget,
           wc: float) -> tuple[bool, control.TransferFunction]:
    """Independent check of a design: closed-loop poles, their damping floor and classical
    margins of the loop with the ZOH delay as a 3rd-order Pade approximant (cheap checks;
    the disk margin is computed once, for the design kept)."""
    C = pid_tf(g)
    delay = control.tf(*control.pade(h / 2, 3)) if h > 0 else control.tf(1, 1)
    L = control.tf(C * G * delay)
    poles = control.feedback(L, 1).poles()
    if not bool(np.all(poles.real < -1e-9)):
        return False, L
    gm, pm, *_ = control.stability_margins(L)
    gm_ok = (not np.isfinite(gm)) or 20 * math.log10(gm) >= target.gain_margin_db - 1e-6
    ok = gm_ok and pm >= target.phase_margin_deg - 1.0 and dominant_damping(poles, h) >= target.min_damping
    if ok and target.max_noise_gain is not None:
        ok = noise_gain(g, wc, h) <= target.max_noise_gain
    return ok, L


def noise_gain(g: PIDGains, wc: float, h: float) -> float:
    """RMS gain from white measurement noise to the command, sigma_u / sigma_y.

    Exact for the discrete PID as :class:`petrel_ctrl.control.pid.PID` runs it at sample
    time h: the root sum of squares of its impulse response with the integral left out
    (white noise through an integrator is a random walk, which the closed loop removes).
    1 for a unit P controller; the derivative (here on the measured angle itself: one taken
    from a gyro sees the gyro's noise instead) and the low-pass t_y act through it.  For
    h = 0 the continuous counterpart over 1e3 wc.
    """
    if h <= 0:
        w_hi = 1e3 * wc
        w = np.linspace(wc / 10, w_hi, 4000)
        pd = dataclasses.replace(g, ki=0.0)
        return float(math.sqrt(np.trapezoid([abs(_C(pd, x)) ** 2 for x in w], w) / w_hi))
    pid = PID(dataclasses.replace(g, ki=0.0), PIDLimits(anti_windup="none"), h)
    pid.reset(None, y=0.0)
    n = int(20 * (max(g.t_y, g.t_f) + h) / h) + 2
    u = [pid.step(0.0, 1.0 if k == 0 else 0.0) for k in range(n)]
    return float(math.sqrt(sum(x * x for x in u)))


def dominant_damping(poles: np.ndarray, h: float) -> float:
    """Least damping ratio of the closed-loop oscillatory poles below the Nyquist frequency
    pi / h [rad/s] (all of them for h = 0), 1 if none.  Faster poles are the delay's Pade
    approximant, not modes a sampled loop can show."""
    w_max = math.pi / h if h > 0 else math.inf
    osc = [p for p in poles if p.imag > 1e-9 and abs(p) < w_max]
    return float(min((-p.real / abs(p) for p in osc), default=1.0))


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
    search = (" (given)" if target.crossover is not None else
              f" (the highest of the search below {cap:.3g} rad/s meeting PM >= {target.phase_margin_deg:g} deg, "
              f"GM >= {target.gain_margin_db:g} dB, closed-loop damping >= {target.min_damping:g} and a "
              "stable closed loop)")
    tuned, tried = _crossover_exact(Gs, G, sign, grid, cap, h, target, name, search)
    if tuned is not None:
        return tuned
    tuned, tried_d, damped = _damping_first(Gs, G, sign, grid, h, target, name, search)
    if tuned is not None:
        return tuned
    tried += tried_d
    what = (f"crossover {target.crossover:g} rad/s" if target.crossover is not None
            else f"crossovers from {cap:.3g} down to 1e-4 rad/s ({tried} feasible designs checked"
                 + (", with and without a derivative chosen for damping)" if damped else ")"))
    raise TuningError(
        f"{name}: no {target.structure} controller meets PM >= {target.phase_margin_deg:g} deg, "
        f"GM >= {target.gain_margin_db:g} dB and closed-loop damping >= {target.min_damping:g} with a "
        f"stable loop; tried {what}"
    )



def _crossover_exact(Gs, G, sign, grid, cap, h, target, name, search) -> tuple[TunedLoop | None, int]:
    """The highest crossover on ``grid`` at which a PID designed there meets ``target``.

    Returns the design (None if none does) and how many feasible designs were checked.
    """
    tried = 0
    # A PID target with a noise limit may take its PI where the derivative's high-frequency
    # gain is what breaks the limit, and a measurement low-pass t_y [s] (designed for: the
    # filter is part of the loop): the highest crossover at which some filter meets the
    # limit, with the lightest such filter.
    noisy = target.max_noise_gain is not None
    structures = [target] + ([dataclasses.replace(target, structure="PI")]
                             if target.structure == "PID" and noisy else [])
    t_ys = [0.0] + ([k / cap for k in (0.02, 0.05, 0.1, 0.2, 0.5)] if noisy else [])
    for wc, t_y in ((w_, t_) for w_ in grid for t_ in t_ys):
        F = 1.0 / (1.0 + 1j * wc * t_y)
        Gd = _delayed_response(Gs, wc, h) * F
        ok = False
        for tgt in structures:
            g0 = _design(Gd, wc, tgt)
            if g0 is None:
                continue
            g = dataclasses.replace(g0, t_y=t_y)
            tried += 1
            ok, L = _check(Gs, g, h, target, wc)
            if ok:
                break
        if ok:
            kind = "I (integral only: the plant has more phase than the margin needs)" if g.kp == 0 else (
                "PI" if g.kd == 0 and g.ki else ("PD" if g.ki == 0 and g.kd else target.structure))
            why = (f"{kind} at crossover {wc:.3g} rad/s{search}; plant phase there "
                   f"{math.degrees(np.angle(Gd)):.1f} deg incl. the ZOH delay h/2 = {h / 2:g} s, controller "
                   f"phase {math.degrees(np.angle(_C(g, wc))):+.1f} deg; integral zero at wc/{target.integral_ratio:g}, "
                   f"derivative filter Td/{target.derivative_filter:g}; plant sign {sign:+.0f}"
                   + (f"; measurement low-pass t_y = {t_y:.3g} s for a noise gain "
                      f"{noise_gain(g, wc, h):.3g} <= {target.max_noise_gain:g}" if noisy else ""))
            return _tuned(name, G, g, sign, wc, L, why, h), tried
    return None, tried


def _damping_first(Gs, G, sign, grid, h, target, name, search) -> tuple[TunedLoop | None, int, bool]:
    """A PID whose derivative is chosen first, for damping, then kp and ki at the crossover.

    With a derivative allowed, a lightly damped plant mode may be damped this way when no
    crossover-exact design meets the damping floor. The derivative filter starts at the
    target's and is made lighter (2x, 4x the corner) only as far as the damping needs: more
    filtering passes less gyro noise to the actuator. Returns the design (or None), the
    designs checked, and whether a damping derivative was found at all.
    """
    tried = 0
    allowed = target.structure == "PID" and target.crossover is None
    filters = [target.derivative_filter * k for k in (1, 2, 4)] if allowed else []
    damped = None
    for n_f in filters:
        damped = _damping_derivative(Gs, h, dataclasses.replace(target, derivative_filter=n_f))
        if damped is None:
            continue
        kd, t_f, zeta_plant, w_plant, zeta_inner = damped
        for wc in grid:
            Gd = _delayed_response(Gs, wc, h)
            for g in _design_fixed_d(Gd, wc, target, kd, t_f):
                tried += 1
                ok, L = _check(Gs, g, h, target, wc)
                if not ok:
                    continue
                kind = "PID" if g.kp else "I + D (kp = 0)"
                why = (f"{kind} with the derivative chosen first for damping, at crossover {wc:.3g} rad/s"
                       f"{search}: no PID designed at the crossover alone met the damping floor, because "
                       f"the plant's {w_plant:.3g} rad/s mode has zeta = {zeta_plant:.3g}; derivative (rate) "
                       f"feedback kd = {kd:.4g} with filter t_f = {t_f:.3g} s damps it to {zeta_inner:.3g}, "
                       f"then {'kp and ki meet PM' if g.kp else 'ki meets |L| = 1'} at the crossover; "
                       f"plant sign {sign:+.0f}")
                return _tuned(name, G, g, sign, wc, L, why, h), tried, True
    return None, tried, damped is not None

def _delayed_response(Gs: control.TransferFunction, wc: float, h: float) -> complex:
    """G(j wc) with the zero-order hold's half-sample delay."""
    return complex(frequency_response(Gs, np.array([wc]))[0]) * np.exp(-1j * wc * h / 2)


def _tuned(name: str, G: control.TransferFunction, g: PIDGains, sign: float, wc: float,
           L: control.TransferFunction, why: str, h: float) -> TunedLoop:
    """The accepted design with what it achieves (margins, bandwidth, step metrics)."""
    m = margins(L)
    T = control.feedback(L, 1)
    try:
        bw = float(control.bandwidth(T))
    except Exception:  # noqa: BLE001  python-control raises when |T| never drops 3 dB
        bw = math.nan
    # the step long enough for the slowest closed-loop pole to settle (python-control's
    # default horizon can miss a 0.01 rad/s glide heading loop's 10 % crossing)
    slow = min((abs(p.real) for p in T.poles() if abs(p.real) > 1e-9), default=1.0)
    info = control.step_info(T, T=min(1e6, 12.0 / slow), SettlingTimeThreshold=0.02)
    step = {"rise_time_s": float(info["RiseTime"]), "overshoot_pct": float(info["Overshoot"]),
            "settling_time_s": float(info["SettlingTime"])}
    g_signed = g.scaled(sign)
    return TunedLoop(name, g_signed, sign, float(wc), m, bw, step,
                     np.asarray(T.poles()), why, control.tf(G), pid_tf(g_signed), L, h)


def _design_fixed_d(Gd: complex, wc: float, target: LoopTarget, kd: float, t_f: float) -> list[PIDGains]:
    """Designs around a given derivative kd s / (t_f s + 1), crossing over at wc (closed forms).

    First kp and ki meeting |C G| = 1 and arg C G = -180 + PM at wc.  Below a resonance the
    plant has more phase than the margin needs and that asks for kp < 0; then integral plus
    derivative (kp = 0) with |C G| = 1 at wc, whose phase margin :func:`_check` measures
    (the two roots of |ki / (j wc) + D| = 1 / |G|).  Empty when neither exists.
    """
    phi = math.radians(-180.0 + target.phase_margin_deg) - np.angle(Gd)
    D = kd * 1j * wc / (t_f * 1j * wc + 1)
    rest = np.exp(1j * phi) / abs(Gd) - D
    kp, ki = float(rest.real), float(-wc * rest.imag)
    if kp >= 0 and ki > 0:
        return [PIDGains(kp=kp, ki=ki, kd=kd, t_f=t_f)]
    M2 = 1.0 / abs(Gd) ** 2 - D.real**2
    if M2 < 0:
        return []
    roots = (D.imag + math.sqrt(M2), D.imag - math.sqrt(M2))  # ki / wc
    return [PIDGains(kp=0.0, ki=float(r * wc), kd=kd, t_f=t_f) for r in roots if r > 0]


def _damping_derivative(Gs: control.TransferFunction, h: float,
                        target: LoopTarget) -> tuple[float, float, float, float, float] | None:
    """Derivative feedback that damps the plant's least-damped oscillatory mode most.

    The filter corner is ``derivative_filter`` times the mode's natural frequency w_r; kd
    runs over a grid around 1 / (w_r |G(j w_r)|) and the one giving the inner loop
    1 + kd s / (t_f s + 1) G the most damping (below the Nyquist frequency) is kept, if it
    stays stable with ``gain_margin_db`` more gain.  Returns (kd, t_f, plant zeta, w_r,
    damped zeta), or None when the plant has no oscillatory mode or nothing improves it.
    """
    osc = [p for p in Gs.poles() if p.imag > 1e-9]
    if not osc:
        return None
    pr = min(osc, key=lambda p: -p.real / abs(p))
    w_r, zeta_r = float(abs(pr)), float(-pr.real / abs(pr))
    t_f = 1.0 / (target.derivative_filter * w_r)
    s = control.tf("s")
    delay = control.tf(*control.pade(h / 2, 3)) if h > 0 else control.tf(1, 1)
    base = control.tf(s / (t_f * s + 1) * Gs * delay)
    k0 = 1.0 / (w_r * abs(complex(frequency_response(Gs, np.array([w_r]))[0])))
    k_gm = 10 ** (target.gain_margin_db / 20)
    best = None
    for kd in k0 * np.geomspace(1e-3, 1e2, 151):
        if not np.all(control.feedback(kd * k_gm * base, 1).poles().real < 0):
            break  # more gain only gets closer to instability
        z = dominant_damping(control.feedback(kd * base, 1).poles(), h)
        if best is None or z > best[1]:
            best = (float(kd), z)
    if best is None or best[1] <= zeta_r:
        return None
    return best[0], t_f, zeta_r, w_r, best[1]


def close_loop_on(sys: control.StateSpace, inp: str, meas: str, C: control.TransferFunction,
                  ref_name: str) -> control.StateSpace:
    """Close ``inp = C (r - meas)`` around the multivariable linear model ``sys``.

    Returns a state-space model whose input ``ref_name`` is the loop's set point, replacing
    ``inp`` (the other inputs kept), with all of ``sys``'s outputs: the plant an outer loop
    sees.  Built by ``control.interconnect`` (4 ms against 0.35 ms for the hand-written
    block algebra it replaced, once per design; the two agree to 3e-14 in the outer loop's
    frequency response).
    """
    if inp not in sys.input_labels or meas not in sys.output_labels:
        raise InputError(f"close_loop_on: {inp!r} must be an input and {meas!r} an output of the model "
                         f"(inputs {list(sys.input_labels)}, outputs {list(sys.output_labels)})")
    if np.any(np.abs(np.asarray(sys.D)[list(sys.output_labels).index(meas)]) > 0):
        raise InputError(f"close_loop_on: output {meas!r} has direct feedthrough; not supported")
    Cs = control.ss(C)
    ctrl = control.ss(Cs.A, Cs.B, Cs.C, Cs.D, inputs=["e"], outputs=[inp],
                      states=[f"{inp}_pid{k}" for k in range(Cs.nstates)], name="controller")
    error = control.summing_junction(inputs=[ref_name, f"-{meas}"], output="e", name="error")
    plant = control.ss(sys.A, sys.B, sys.C, sys.D, inputs=list(sys.input_labels),
                       outputs=list(sys.output_labels), states=list(sys.state_labels), name="plant")
    others = [n for n in sys.input_labels if n != inp]
    return control.interconnect([plant, ctrl, error], inplist=[ref_name, *others], outlist=list(sys.output_labels),
                                inputs=[ref_name, *others], outputs=list(sys.output_labels))
