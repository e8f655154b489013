"""A discrete PID controller for zero-order-hold loops.

    u = u_ff + kp (b r - y) + I + D,       I' = ki (r - y) [+ (u_sat - u) / t_t]
    D = -kd y' filtered by 1 / (t_f s + 1) (derivative on the measurement: no set-point kick)

discretised at the sample time h: the integral by forward Euler, the filtered derivative
by backward Euler (stable for any h).  The output is limited to [u_min, u_max] and its
change per sample to rate_max * h; the limits are the controller's own (by design, and
counted by the closed-loop metrics), so the plant never receives an out-of-range command.

Anti-windup: ``back_calculation`` bleeds the integrator by (u_sat - u_unsat) / t_t;
``conditional`` freezes it while the output is saturated in the direction of the error;
``none`` leaves it (for comparison).  :meth:`PID.reset` initialises the integrator so that
the first output equals a given value (bumpless engagement).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..errors import InputError
from ..validate import finite_real, positive

__all__ = ["PIDGains", "PIDLimits", "PID", "ANTI_WINDUP"]

ANTI_WINDUP = ("back_calculation", "conditional", "none")


@dataclass(frozen=True, kw_only=True)
class PIDGains:
    """Gains in the loop's SI units: kp [u/y], ki [u/(y s)], kd [u s/y], t_f, t_y [s].

    ``b`` weights the set point in the proportional term (1: error feedback; < 1 softens
    steps).  ``t_y`` is a first-order low-pass on the measurement (0: none), which keeps
    sensor noise off the actuator.  The loop transfer function from the measurement is
    C(s) = (kp + ki / s + kd s / (t_f s + 1)) / (t_y s + 1).
    """

    kp: float
    ki: float = 0.0
    kd: float = 0.0
    t_f: float = 0.0
    b: float = 1.0
    t_y: float = 0.0

    def __post_init__(self) -> None:
        for name in ("kp", "ki", "kd", "t_f", "b", "t_y"):
            finite_real(f"PID gain {name}", getattr(self, name))
        for name in ("t_f", "t_y"):
            finite_real(f"PID {name}", getattr(self, name), lo=0.0, unit="s")
        finite_real("PID set-point weight b", self.b, lo=0.0, hi=1.0)

    def scaled(self, k: float) -> PIDGains:
        """All gains times k (t_f, b and t_y unchanged)."""
        # + 0.0: a zero gain stays 0, not -0 (printed as "kp -0")
        return PIDGains(kp=k * self.kp + 0.0, ki=k * self.ki + 0.0, kd=k * self.kd + 0.0, t_f=self.t_f, b=self.b,
                        t_y=self.t_y)


@dataclass(frozen=True, kw_only=True)
class PIDLimits:
    """Output range [u_min, u_max], rate limit [u/s] and anti-windup of a PID."""

    u_min: float = -math.inf
    u_max: float = math.inf
    rate_max: float = math.inf
    anti_windup: str = "back_calculation"
    t_t: float | None = None  # back-calculation time constant [s]; default sqrt(Ti Td) or Ti

    def __post_init__(self) -> None:
        if not self.u_min < self.u_max:
            raise InputError(f"PID limits: u_min = {self.u_min} must be < u_max = {self.u_max}")
        if not self.rate_max > 0:
            raise InputError(f"PID rate_max = {self.rate_max!r}: expected > 0")
        if self.anti_windup not in ANTI_WINDUP:
            raise InputError(f"PID anti_windup = {self.anti_windup!r}: expected one of {ANTI_WINDUP}")


@dataclass
class PID:
    """A discrete PID with state; call :meth:`step` once per sample.

    Parameters
    ----------
    gains : PIDGains
    limits : PIDLimits
    h : float
        Sample time [s].
    u_ff : float
        Feed-forward (e.g. the trim value of the actuator) added to the output.
    """

    gains: PIDGains
    limits: PIDLimits
    h: float
    u_ff: float = 0.0
    integral: float = field(default=0.0, init=False)
    d_state: float = field(default=0.0, init=False)
    y_filt: float | None = field(default=None, init=False)
    y_prev: float | None = field(default=None, init=False)
    u_prev: float | None = field(default=None, init=False)
    saturated: bool = field(default=False, init=False)

    def __post_init__(self) -> None:
        positive("PID sample time h", self.h, unit="s")

    @property
    def t_t(self) -> float:
        """Back-calculation time constant [s].

        Astrom and Hagglund put it between Td and Ti: sqrt(Ti Td) for a PID; for a PI,
        0.3 Ti (measured on the cruise depth step: t_t = Ti leaves 12 % overshoot after a
        saturated pitch command, 0.3 Ti 0.1 %, no anti-windup 71 %).
        """
        if self.limits.t_t is not None:
            return self.limits.t_t
        g = self.gains
        if g.ki == 0:
            return math.inf
        # integral-only: the integrator's own time scale 1 / |ki| in loop units
        ti = abs(g.kp / g.ki) if g.kp != 0 else 1.0 / abs(g.ki)
        td = abs(g.kd / g.kp) if g.kp != 0 else 0.0
        return max(math.sqrt(ti * td) if td else 0.3 * ti, 2 * self.h)

    def reset(self, u0: float | None = None, r: float = 0.0, y: float = 0.0,
              u_prev: float | None = None) -> None:
        """Clear the state.

        With ``u0`` the next output for (r, y) will be u0 (bumpless engagement).  Without
        it the integral restarts at 0 and ``u_prev`` (the actuator's current command) keeps
        the rate limit continuous, so a new feed-forward is approached at the rate limit.
        """
        self.d_state = 0.0
        self.y_prev = y
        self.y_filt = y
        self.saturated = False
        if u0 is None:
            self.integral = 0.0
            self.u_prev = u_prev
        else:
            self.integral = u0 - self.u_ff - self.gains.kp * (self.gains.b * r - y)
            self.u_prev = u0

    def step(self, r: float, y: float, y_rate: float | None = None) -> float:
        """One sample: set point r, measurement y (loop units) -> actuator command.

        ``y_rate``: a measured rate of y (a gyro) to take the derivative from, instead of
        differencing y, which amplifies the angle sensors' noise by 1/h.  A set point,
        measurement or rate that is not finite is an :class:`InputError` (a NaN would
        otherwise come out as the command and stay in the integral).
        """
        if not (math.isfinite(r) and math.isfinite(y) and (y_rate is None or math.isfinite(y_rate))):
            raise InputError(f"PID.step: r = {r!r}, y = {y!r}, y_rate = {y_rate!r}: expected finite "
                             "numbers (the loop's units)")
        g, lim, h = self.gains, self.limits, self.h
        if g.t_y > 0:  # measurement low-pass, backward Euler
            self.y_filt = y if self.y_filt is None else (g.t_y * self.y_filt + h * y) / (g.t_y + h)
            y = self.y_filt
        if self.y_prev is None:
            self.y_prev = y
        e = r - y
        # derivative on the measurement, first-order filter, backward Euler
        dy = h * y_rate if y_rate is not None else y - self.y_prev
        self.d_state = (g.t_f * self.d_state - g.kd * dy) / (g.t_f + h)
        self.y_prev = y
        v = self.u_ff + g.kp * (g.b * r - y) + self.integral + self.d_state
        u = min(max(v, lim.u_min), lim.u_max)
        if self.u_prev is not None and math.isfinite(lim.rate_max):
            du = lim.rate_max * h
            u = min(max(u, self.u_prev - du), self.u_prev + du)
        self.saturated = u != v
        if lim.anti_windup == "back_calculation":
            self.integral += h * g.ki * e + (h / self.t_t) * (u - v if math.isfinite(self.t_t) else 0.0)
        elif lim.anti_windup == "conditional":
            # integrate unless saturated and the error would drive further into the limit
            if not (self.saturated and (u - v) * (g.ki * e) < 0):
                self.integral += h * g.ki * e
        else:
            self.integral += h * g.ki * e
        self.u_prev = u
        return u
