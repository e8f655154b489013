"""What a controller is designed from: a :class:`DesignRequest`.

A design needs the mode, the trim it is designed at (a cruise speed and depth, or a glide's
path angle, net buoyancy and depth band), the sample time, the sensor noise its estimator
and noise checks assume, the pitch bound every controller flies under and the MPC's
``[mpc]`` options.  A scenario makes one (:meth:`DesignRequest.of`), and so does each
mission leg (:func:`petrel_ctrl.mission.design.leg_request`); the controller kinds
(:mod:`petrel_ctrl.kinds`) are built from it and know neither.  What a scenario adds to its
request (its references, current, seed, duration and spec) is how a design is *flown and
judged*, not what it is designed from, so two scenarios with the same request share one
design (the caches are keyed by the request).

Units: SI; angles in degrees where a name says so (``pitch_bound_deg``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .errors import InputError
from .scenario import DEFAULT_PITCH_MAX_DEG, Glide, Limits, MPCOptions, Noise, Scenario
from .validate import positive

__all__ = ["DesignRequest"]


@dataclass(frozen=True, kw_only=True)
class DesignRequest:
    """A controller's design request.

    Attributes
    ----------
    origin : str
        What made it, for messages: ``"scenario 'cruise_depth_step'"``,
        ``"mission 'survey' leg 3 (cruise)"``.  Not part of the design (not compared).
    mode : {'cruise', 'glide'}
    dt : float
        The controller's sample time [s].
    speed : float or None
        Cruise: the design trim's speed through the water [m/s]; None in glide (a glide's
        speed follows from its trim).
    depth : float
        The design trim's depth [m] (cruise; in glide the top of the band).
    glide : Glide or None
        Glide: the path angle [deg], net buoyancy m0 [kg] and depth band [m] the autopilot
        yos in; None in cruise.
    noise : Noise
        The 1-sigma sensor noise the design assumes (estimator, noise-to-actuator checks).
    limits : Limits
        The limits every kind flies under (the pitch bound; unset, the mode's default,
        which the request then holds).
    mpc : MPCOptions
        The MPC's output bounds, scheduling and leashes (other kinds ignore them).
    """

    origin: str = field(default="a design request", compare=False)
    mode: str
    dt: float
    speed: float | None
    depth: float
    glide: Glide | None
    noise: Noise
    limits: Limits = Limits()
    mpc: MPCOptions = MPCOptions()

    def __post_init__(self) -> None:
        if self.mode not in ("cruise", "glide"):
            raise InputError(f"mode = {self.mode!r}: expected 'cruise' or 'glide'")
        positive("dt", self.dt, unit="s")
        if self.mode == "cruise":
            if self.speed is None or self.glide is not None:
                raise InputError(f"{self.origin}: a cruise design needs a speed and no glide "
                                 f"(speed = {self.speed!r}, glide = {self.glide!r})")
            positive("speed", self.speed, unit="m/s")
        elif self.glide is None:
            raise InputError(f"{self.origin}: a glide design needs its [glide] (path angle, m0, band)")
        if self.limits.pitch_max_deg is None:
            # the mode's default made explicit: a bound left unset and the same bound stated
            # are one design (and one cache key)
            object.__setattr__(self, "limits", Limits(pitch_max_deg=DEFAULT_PITCH_MAX_DEG[self.mode]))

    @classmethod
    def of(cls, sc: Scenario | DesignRequest) -> DesignRequest:
        """The request a scenario makes (its mode, initial speed and depth, glide, dt,
        noise, limits and ``[mpc]`` options); a request is returned as it is."""
        if isinstance(sc, DesignRequest):
            return sc
        if not isinstance(sc, Scenario):
            raise InputError(f"expected a Scenario or a DesignRequest, got {type(sc).__name__}")
        return cls(origin=f"scenario {sc.name!r}", mode=sc.mode, dt=sc.dt, speed=sc.initial_speed,
                   depth=sc.initial_depth, glide=sc.glide, noise=sc.noise, limits=sc.limits, mpc=sc.mpc)

    @property
    def pitch_bound_deg(self) -> float:
        """The pitch bound |theta| every controller flies under [deg]: ``limits.pitch_max_deg``
        (the mode's default, :data:`petrel_ctrl.scenario.DEFAULT_PITCH_MAX_DEG`, if unset)."""
        assert self.limits.pitch_max_deg is not None  # made explicit in __post_init__
        return self.limits.pitch_max_deg
