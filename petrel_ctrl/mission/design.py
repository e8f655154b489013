"""What a mission leg's controller is designed from: the design request of a glide or
cruise leg (its trim, sample time, noise model and limits: the controllers know design
requests, not missions), the leg's controller of a registered kind, and the turn rate a
glide can make at all (which the guidance's heading reference is held under).

Units: SI, angles in degrees where a name says so (``path_angle_deg``), rates in rad/s.
"""

from __future__ import annotations

import functools
import math

from .. import kinds
from ..control.autopilot import GlideTargets
from ..control.interface import Controller
from ..errors import TrimError
from ..params import Vehicle
from ..request import DesignRequest
from ..scenario import Glide
from ..trim import trim_glide, trim_spiral
from .spec import CruiseLeg, GlideLeg, Mission

__all__ = ["leg_request", "leg_controller", "glide_turn_rate", "GLIDE_TURN_FRACTION"]


def leg_request(mission: Mission, leg: GlideLeg | CruiseLeg, h: float, *,
                band: tuple[float, float] | None = None) -> DesignRequest:
    """The design request of a glide or cruise leg: its trim (the cruise leg's speed [m/s]
    and depth [m]; the glide leg's path angle [deg], m0 [kg] and band [m], or ``band``),
    the autopilots' sample time ``h`` [s], the mission's sensor noise, and the default
    limits and ``[mpc]`` options (a mission has no table of its own for them)."""
    where = f"mission {mission.name!r}" + (f", leg {leg.label!r}" if leg.label else "")
    if isinstance(leg, CruiseLeg):
        return DesignRequest(origin=where, mode="cruise", dt=h, speed=leg.speed, depth=leg.depth, glide=None,
                             noise=mission.noise)
    top, bottom = band or (leg.depth_top, leg.depth_bottom)
    glide = Glide(path_angle_deg=leg.path_angle_deg, m0=leg.m0, depth_top=top, depth_bottom=bottom,
                  heading_deg=0.0, yos=1)
    return DesignRequest(origin=where, mode="glide", dt=h, speed=None, depth=top, glide=glide, noise=mission.noise)


#: the glide heading reference turns at most this fraction of the steady spiral's rate at
#: the largest roll-mass angle (the rest is the loop's margin against disturbances)
GLIDE_TURN_FRACTION = 0.5
#: the roll-mass angle the glide autopilot uses at most [deg]: its own setting, read, not copied
_GAMMA_R_MAX_DEG = GlideTargets.gamma_r_max_deg


@functools.lru_cache(maxsize=32)
def glide_turn_rate(vehicle: Vehicle, path_angle_deg: float, m0: float) -> float:
    """The slowest of the dive's and climb's steady spiral turn rates [rad/s] at the largest
    roll-mass angle, at the glide's pitch-battery trim: what the glide can turn at all (R1:
    0.0016 rad/s at 30 deg and 0.5 kg, a 500 m turning radius; reading B 0.0054)."""
    rates = []
    for sign in (-1.0, 1.0):
        tp = trim_glide(vehicle, sign * math.radians(path_angle_deg), m0=m0)
        try:
            sp = trim_spiral(vehicle, m0=tp.u_named["m0"], lp=tp.u_named["lp"],
                             gamma_r=math.radians(_GAMMA_R_MAX_DEG), guess=None)
        except TrimError:
            continue
        rates.append(abs(sp.psi_dot))
    return min(rates) if rates else math.nan


def leg_controller(vehicle: Vehicle, req: DesignRequest, kind: str) -> Controller:
    """A leg's controller of the registered kind ``kind``, designed on ``vehicle`` for its
    design request (:func:`leg_request`)."""
    return kinds.get(kind).build(vehicle, req)
