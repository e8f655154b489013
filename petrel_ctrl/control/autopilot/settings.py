"""What an autopilot is configured with: :class:`AutopilotSettings`, gain sets and their
files (:func:`save_gains`, :func:`load_gains`), and a loop's output limits from the vehicle."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from ...errors import GainsError, InputError
from ...validate import finite_real
from ...params import Vehicle
from ...signals import CONTROL_NAMES
from ..pid import ANTI_WINDUP, PIDGains, PIDLimits

__all__ = ["AutopilotSettings", "AutopilotGains", "save_gains", "load_gains", "gains_dict", "gains_from_dict"]


@dataclass(frozen=True, kw_only=True)
class AutopilotSettings:
    """How an autopilot limits and protects its loops (defined once, here).

    Attributes
    ----------
    theta_max_deg : float
        Cruise: the depth loop's pitch-command limit [deg], 1-80.
    gamma_r_max_deg : float
        Glide: the heading loop's roll-mass command limit [deg], 1-90.
    anti_windup : {'back_calculation', 'conditional', 'none'}
    """

    theta_max_deg: float = 20.0
    gamma_r_max_deg: float = 60.0
    anti_windup: str = "back_calculation"

    def __post_init__(self) -> None:
        for name, lo, hi in (("theta_max_deg", 1.0, 80.0), ("gamma_r_max_deg", 1.0, 90.0)):
            finite_real(f"autopilot setting {name}", getattr(self, name), lo=lo, hi=hi, unit="deg")
        if self.anti_windup not in ANTI_WINDUP:
            raise InputError(f"autopilot setting anti_windup = {self.anti_windup!r}: expected one of {list(ANTI_WINDUP)}")


@dataclass(frozen=True)
class AutopilotGains:
    """What an autopilot runs on: its mode, trim spec(s), sample time and loop gains.

    ``trims``: {'cruise': {'speed': V}} or {'dive': {...}, 'climb': {...}} as trim-function
    keywords (SI, radians); ``gains``: loop name -> PIDGains; ``settings``: the
    :class:`AutopilotSettings`.  Written and read by :func:`save_gains` / :func:`load_gains`.
    """

    mode: str
    h: float
    trims: dict[str, dict[str, float]]
    gains: dict[str, PIDGains]
    settings: AutopilotSettings = AutopilotSettings()


_GAIN_KEYS = ("kp", "ki", "kd", "t_f", "b", "t_y")
#: keys a gains file may leave out (files written before the measurement low-pass existed)
_GAIN_DEFAULTS = {"t_y": 0.0}
_LOOPS = {"cruise": ("pitch", "depth", "heading", "speed"),
          "glide": ("pitch dive", "pitch climb", "heading dive", "heading climb")}
_TRIMS = {"cruise": ("cruise",), "glide": ("dive", "climb")}
#: the trim-function keywords each trim spec of a gains file gives (SI, radians)
_TRIM_KEYS = {"cruise": ("speed",), "glide": ("path_angle", "m0")}


def gains_dict(g: AutopilotGains) -> dict:
    """The gains as the JSON object a gains file holds (:func:`gains_from_dict` reads it)."""
    return {"mode": g.mode, "h": float(g.h), "trims": {k: {n: float(x) for n, x in t.items()} for k, t in g.trims.items()},
            "settings": dataclasses.asdict(g.settings),
            "gains": {k: {n: float(getattr(v, n)) for n in _GAIN_KEYS} for k, v in g.gains.items()}}


def save_gains(g: AutopilotGains, path: str) -> None:
    """Write gains as JSON (the file ``petrel-ctrl sim --gains`` reads)."""
    import json

    with open(path, "w", encoding="utf-8") as fh:
        json.dump(gains_dict(g), fh, indent=2, default=float)
        fh.write("\n")


def load_gains(path: str) -> AutopilotGains:
    """Read a gains file written by :func:`save_gains`.

    Raises
    ------
    GainsError
        The file cannot be read or is not JSON, or a key is missing, unknown or of the wrong
        type; the message names the file, the key and what is expected.
    """
    import json

    where = f"gains file {path!r}"
    try:
        with open(path, encoding="utf-8-sig") as fh:
            d = json.load(fh)
    except OSError as exc:
        raise GainsError(f"{where} cannot be read: {exc.strerror or exc}") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise GainsError(f"{where} is not JSON: {exc}") from None
    return gains_from_dict(d, where)


def gains_from_dict(d: object, where: str = "gains") -> AutopilotGains:
    """Gains from the JSON object of a gains file (:func:`load_gains`' checks and messages,
    ``where`` naming the source)."""

    def need(obj: object, key: str, kind: type | tuple[type, ...], what: str, at: str) -> object:
        if not isinstance(obj, dict):
            raise GainsError(f"{where}: {at or 'the top level'} must be an object, got {type(obj).__name__}")
        if key not in obj:
            raise GainsError(f"{where}: missing key {(at + '.' if at else '') + key!r} ({what})")
        v = obj[key]
        if isinstance(v, bool) or not isinstance(v, kind):
            raise GainsError(f"{where}: {(at + '.' if at else '') + key} = {v!r}: expected {what}")
        return v

    mode = need(d, "mode", str, "'cruise' or 'glide'", "")
    if mode not in _LOOPS:
        raise GainsError(f"{where}: mode = {mode!r}: expected 'cruise' or 'glide'")
    h = float(need(d, "h", (int, float), "the sample time [s], a number > 0", ""))
    if not (math.isfinite(h) and h > 0):
        raise GainsError(f"{where}: h = {h!r}: expected the sample time [s], a number > 0")
    trims_in = need(d, "trims", dict, "an object of trim specs", "")
    trims = {}
    for k in _TRIMS[mode]:
        spec = need(trims_in, k, dict, "a trim spec object", "trims")
        extra = sorted(set(spec) - set(_TRIM_KEYS[mode]))
        if extra:
            raise GainsError(f"{where}: trims.{k} has unknown key(s) {extra}; expected {list(_TRIM_KEYS[mode])}")
        trims[k] = {n: float(need(spec, n, (int, float), "a number (SI, radians)", f"trims.{k}"))
                    for n in _TRIM_KEYS[mode]}
    raw = need(d, "settings", dict, "an object", "")
    unknown = sorted(set(raw) - {f.name for f in dataclasses.fields(AutopilotSettings)})
    if unknown:
        raise GainsError(f"{where}: settings has unknown key(s) {unknown}; expected "
                         f"{[f.name for f in dataclasses.fields(AutopilotSettings)]}")
    try:
        settings = AutopilotSettings(**raw)
    except InputError as exc:
        raise GainsError(f"{where}: {exc}") from None
    loops = need(d, "gains", dict, "an object of loop gains", "")
    unknown = sorted(set(loops) - set(_LOOPS[mode]))
    if unknown:
        raise GainsError(f"{where}: gains has unknown loop(s) {unknown}; a {mode} file has {list(_LOOPS[mode])}")
    gains = {}
    for loop in _LOOPS[mode]:
        g = need(loops, loop, dict, f"the {loop} loop's gains {list(_GAIN_KEYS)}", "gains")
        extra = sorted(set(g) - set(_GAIN_KEYS))
        if extra:
            raise GainsError(f"{where}: gains.{loop} has unknown key(s) {extra}; expected {list(_GAIN_KEYS)}")
        g = {**_GAIN_DEFAULTS, **g}
        vals = {k: float(need(g, k, (int, float), "a number", f"gains.{loop}")) for k in _GAIN_KEYS}
        try:
            gains[loop] = PIDGains(**vals)
        except InputError as exc:
            raise GainsError(f"{where}: gains.{loop}: {exc}") from None
    return AutopilotGains(mode, h, trims, gains, settings)


def _limits(vehicle: Vehicle, name: str, anti_windup: str, lo: float | None = None, hi: float | None = None) -> PIDLimits:
    i = CONTROL_NAMES.index(name)
    lo_t, hi_t = vehicle.limits.bounds(name)
    return PIDLimits(u_min=lo_t if lo is None else max(lo, lo_t), u_max=hi_t if hi is None else min(hi, hi_t),
                     rate_max=vehicle.actuators.rate[i], anti_windup=anti_windup)
