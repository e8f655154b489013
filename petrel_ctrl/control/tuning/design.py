"""The PID design search: a controller exact at each candidate crossover, checked by
independent margins; the derivative chosen first for damping where that alone fails."""

from __future__ import annotations

import dataclasses
import math

import control
import numpy as np
import scipy.optimize

from ...analysis import frequency_response, margins
from ...errors import TuningError
from ..pid import PIDGains
from .loop import _C, LoopTarget, TunedLoop, _delayed_response, _plant_sign, dominant_damping, noise_gain, pid_tf

__all__ = ["tune_pid", "PM_TOLERANCE_DEG"]

#: how far below its phase-margin target [deg] a design is still accepted: the design places
#: the margin at its chosen crossover with the exact half-sample delay, the check reads it
#: on the loop with a 3rd-order Pade delay at that loop's own crossover, which can be a
#: fraction of a degree lower (the glide heading loop: 59.3 deg for a 60 deg target).  The
#: explanation states the bound as checked, not the target.
PM_TOLERANCE_DEG = 1.0


def _design(Gd: complex, wc: float, target: LoopTarget) -> PIDGains | None:
    """Gains meeting |C G| = 1, arg C G = -180 + PM at wc, or None if the structure cannot."""
    phi = math.radians(-180.0 + target.phase_margin_deg) - np.angle(Gd)
    phi = (phi + math.pi) % (2 * math.pi) - math.pi  # controller phase needed, in [-pi, pi)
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

    sol = scipy.optimize.fsolve(res, [kp0, max(kd0, 0.0)], full_output=True, xtol=1e-12)[0]
    g = gains(sol)
    # judged by the residual, not by fsolve's flag: started next to the root it reports "not
    # making good progress" (ier 5) once the residual is round-off, and that spuriously
    # refused PIDs at some crossovers (at PM 60 deg, N 10: needed phases near -4.3 deg)
    if g.kp <= 0 or g.kd < 0 or abs(_C(g, wc) - target_c) > 1e-6 * mag:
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
    ok = gm_ok and pm >= target.phase_margin_deg - PM_TOLERANCE_DEG and dominant_damping(poles, h) >= target.min_damping
    if ok and target.max_noise_gain is not None:
        ok = noise_gain(g, wc, h) <= target.max_noise_gain
    return ok, L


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

    Notes
    -----
    A plant with exactly cancelling pole-zero pairs (``control.ss2tf`` of a linearised
    channel keeps one for every state the channel does not see, such as the x and y
    integrators) is reduced to its minimal form first (``control.minreal`` with a tolerance
    of 1e-9 relative to the roots' size), and the explanation says so: the cancelled
    integrators put a spurious -90 deg phase at the low end of the search.
    """
    G, reduced = _minimal(G)
    sign = _plant_sign(G)
    Gs = control.tf(sign * G)
    cap = min(target.max_crossover, max_crossover or math.inf, math.pi / (4 * h) if h > 0 else math.inf)
    grid = [target.crossover] if target.crossover is not None else list(np.geomspace(cap, 1e-4, 80))
    search = (" (given)" if target.crossover is not None else
              f" (the highest of the search below {cap:.3g} rad/s meeting PM >= "
              f"{target.phase_margin_deg - PM_TOLERANCE_DEG:g} deg (the {target.phase_margin_deg:g} deg target less "
              f"{PM_TOLERANCE_DEG:g} deg), "
              f"GM >= {target.gain_margin_db:g} dB, closed-loop damping >= {target.min_damping:g} and a "
              "stable closed loop)")
    search += reduced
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


def _minimal(G: control.TransferFunction) -> tuple[control.TransferFunction, str]:
    """G without its exactly cancelling pole-zero pairs, and a note of what was cancelled
    ('' when G is minimal already, and then G itself, untouched)."""
    G = control.tf(G)
    poles, zeros = np.asarray(G.poles()), np.asarray(G.zeros())
    scale = 1.0 + max(np.max(np.abs(poles), initial=0.0), np.max(np.abs(zeros), initial=0.0))
    pairs = sum(1 for z in zeros if np.min(np.abs(poles - z), initial=np.inf) <= 1e-9 * scale)
    if not pairs:
        return G, ""
    Gm = control.tf(control.minreal(G, tol=1e-9 * scale, verbose=False))
    return Gm, (f"; the plant given, of order {len(poles)}, reduced to order {len(np.asarray(Gm.poles()))} "
                f"({pairs} cancelling pole-zero pair(s))")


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
    # A plant integrator stays at the origin under rate feedback (the derivative's s cancels
    # its 1/s, and the product keeps both: an exact zero root of the inner loop's
    # polynomial); the outer PID moves it, so the inner loop is judged on its other poles.
    # One s cancels one integrator: a second stays in the sum and must move.
    n_int = min(1, int(sum(abs(p) < 1e-9 for p in Gs.poles())))

    def stable(poles: np.ndarray) -> bool:
        rest = sorted(poles, key=abs)[n_int:]
        return bool(np.all(np.real(rest) < 0))

    best = None
    for kd in k0 * np.geomspace(1e-3, 1e2, 151):
        if not stable(control.feedback(kd * k_gm * base, 1).poles()):
            break  # more gain only gets closer to instability
        z = dominant_damping(control.feedback(kd * base, 1).poles(), h)
        if best is None or z > best[1]:
            best = (float(kd), z)
    if best is None or best[1] <= zeta_r:
        return None
    return best[0], t_f, zeta_r, w_r, best[1]
