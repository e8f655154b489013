"""Campaign files: which scenarios, controllers, design model and plant uncertainty a
robustness campaign covers, as TOML a user copies and edits.

Layout (bundled: ``robust_cruise``, ``robust_glide``; every value checked on load, naming
the key, its value and the valid range)::

    name, description
    samples      samples per scenario; each sample (a plant and a scenario variation) is
                 flown by every controller, so the controllers are compared on the same cases
    seed         the sampler's and the measurement noise's seed
    sampler      "lhs" (Latin hypercube) | "sobol" (scrambled) | "random" |
                 "saltelli": Saltelli's design for Sobol' sensitivity indices; ``samples``
                 is then the base sample N (a power of 2) and a scenario with d sampled
                 dimensions is flown N (d + 2) times
    controllers  ["pid", "mpc"]: registered controller kinds (default: every one)
    design       the design model: a bundled parameter set's name or a params file
    duration     [s], optional: overrides every scenario's duration

    [[scenario]]            one per scenario
    name                    a bundled scenario or a scenario file
    [scenario.vary]         ranges [lo, hi] sampled uniformly (all optional):
        depth_step          [m] cruise: the final depth minus the initial (the scenario's
                            last depth step, at its time)
        heading_change_deg  cruise: the last heading step; glide: the held heading minus
                            the initial
        current_speed       [m/s] horizontal current, uniform in depth
        current_direction_deg   direction it flows toward, clockwise from north
        current_down        [m/s] vertical current, positive down

    [gains]                 optional: a gains file per controller kind that takes one (the
    pid = "robust.json"     PID: ``petrel-ctrl tune pid --out``), flown instead of its nominal
                            design; or the file's JSON object itself as a string (what
                            ``campaign run --gains`` stores with the results)
    [sil]                   optional: an export folder per controller kind
    pid = {folder = "exp", sources_sha256 = "..."}   (``petrel-ctrl export``), whose generated
                            C is flown instead (software in the loop); the hash, that of its
                            sources, refuses an export changed since (``campaign run --sil``)

    [plant]
    alternatives = ["petrel", "petrel_turn_calibrated"]  discrete plant bases (bundled names
                            or params files), one drawn per sample
    [plant.uncertain]       any numeric parameter by its dotted key:
        "viscous.Z_alpha" = {dist = "uniform_factor", lo = 0.7, hi = 1.3}
        "viscous.K_beta"  = {dist = "uniform_offset", lo = -1.0, hi = 1.0}   (additive: a
                            zero coefficient scaled stays zero)
        "mass.z_w"        = {dist = "normal_factor", sigma = 0.1}           (mean 1)
                            also "normal_offset" (mean 0, sigma)

A sampled plant that is not a valid vehicle (a factor making a mass negative) is recorded
as an error of its runs, never silently clipped.
"""

from __future__ import annotations

import dataclasses
import itertools
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
from scipy.stats import norm

from .. import kinds
from ..errors import CampaignError, InputError, ParameterError, ScenarioError
from ..params import (
    BUNDLED_SETS, Vehicle, bundled, bundled_names, check_keys, check_number, load, named_toml, parse_toml, ranged, validate_fields,
)
from ..scenario import BUNDLED_SCENARIOS, Scenario, load_scenario
from ..validate import folder_name
from .options import parse_gains, parse_sil

__all__ = ["Uncertain", "ScenarioVariation", "Campaign", "load_campaign", "loads_campaign", "BUNDLED_CAMPAIGNS",
           "bundled_campaign_text", "load_vehicle", "parameter_value", "perturbed_plant", "box_parameters", "check_box", "DISTRIBUTIONS",
           "VARIATIONS", "NORMAL_EDGE_Q", "CORNER_CHECK_MAX"]

#: the bundled campaign files' names (``petrel_ctrl/data/campaigns/``)
BUNDLED_CAMPAIGNS = bundled_names("campaigns")
DISTRIBUTIONS = ("uniform_factor", "uniform_offset", "normal_factor", "normal_offset")
SAMPLERS = ("lhs", "sobol", "random", "saltelli")
#: keys the uncertainty's error message gives as examples (each one a parameter it accepts)
EXAMPLE_KEYS = ("viscous.Z_alpha", "mass.z_w", "added_mass.l33")
#: the registered controller kinds (the default: every one)
CONTROLLERS = kinds.NAMES
#: variation -> (unit, valid interval, modes it applies to)
VARIATIONS: dict[str, tuple[str, tuple[float, float], tuple[str, ...]]] = {
    "depth_step": ("m", (-400.0, 400.0), ("cruise",)),
    "heading_change_deg": ("deg", (-180.0, 180.0), ("cruise", "glide")),
    "current_speed": ("m/s", (0.0, 1.0), ("cruise", "glide")),
    "current_direction_deg": ("deg", (-360.0, 360.0), ("cruise", "glide")),
    "current_down": ("m/s", (-0.5, 0.5), ("cruise", "glide")),
}


@dataclass(frozen=True, kw_only=True)
class Uncertain:
    """One uncertain plant parameter: ``key`` (dotted, e.g. ``viscous.Z_alpha``) and its
    distribution (a factor on the nominal value, or an offset added to it, in the
    parameter's unit)."""

    key: str
    dist: str
    lo: float | None = None
    hi: float | None = None
    sigma: float | None = None

    def __post_init__(self) -> None:
        where = f"plant.uncertain.{self.key!r}"
        if self.dist not in DISTRIBUTIONS:
            raise CampaignError(f"{where}: dist = {self.dist!r}: expected one of {list(DISTRIBUTIONS)}")
        if self.dist.startswith("uniform"):
            if self.lo is None or self.hi is None or self.sigma is not None:
                raise CampaignError(f"{where}: a {self.dist} needs lo and hi (and no sigma)")
            for k in ("lo", "hi"):
                check_number(f"{where}.{k}", getattr(self, k), "", (-1e6, 1e6, False, False), CampaignError)
            if not self.lo < self.hi:
                raise CampaignError(f"{where}: lo = {self.lo} must be < hi = {self.hi}")
        else:
            if self.sigma is None or self.lo is not None or self.hi is not None:
                raise CampaignError(f"{where}: a {self.dist} needs sigma (and no lo, hi)")
            check_number(f"{where}.sigma", self.sigma, "", (0.0, 1e6, True, False), CampaignError)

    def value(self, nominal: float, q: float) -> float:
        """The parameter at quantile ``q`` in [0, 1) of the distribution, from its nominal value."""
        if self.dist == "uniform_factor":
            return nominal * (self.lo + q * (self.hi - self.lo))
        if self.dist == "uniform_offset":
            return nominal + self.lo + q * (self.hi - self.lo)
        z = float(norm.ppf(min(max(q, 1e-12), 1 - 1e-12)))  # qmc never gives exactly 0, guard anyway
        return nominal * (1.0 + self.sigma * z) if self.dist == "normal_factor" else nominal + self.sigma * z


@dataclass(frozen=True, kw_only=True)
class ScenarioVariation:
    """A scenario of the campaign and the ranges its variations are sampled from."""

    scenario: Scenario
    source: str  #: the bundled name or file it was loaded from
    vary: tuple[tuple[str, float, float], ...] = ()


@dataclass(frozen=True, kw_only=True)
class Campaign:
    """A robustness campaign (see the module docstring for the file layout)."""

    name: str
    description: str
    samples: int = ranged("", 1, 1_000_000, integer=True)
    seed: int = ranged("", 0, 2**32 - 1, integer=True)
    sampler: str = "lhs"
    controllers: tuple[str, ...] = CONTROLLERS
    design: str = "petrel"
    duration: float | None = ranged("s", 1.0, 86400.0, default=None)
    scenarios: tuple[ScenarioVariation, ...] = ()
    alternatives: tuple[str, ...] = ("petrel",)
    uncertain: tuple[Uncertain, ...] = ()
    #: (controller, gains) flown instead of the controller's nominal design
    gains: tuple[tuple[str, Any], ...] = ()
    #: (controller, export folder) flown as generated C instead (software in the loop)
    sil: tuple[tuple[str, str], ...] = ()
    origin: str = "<string>"
    #: the file's text (kept with the results, so they can be reported and re-run alone)
    text: str = ""

    def __post_init__(self) -> None:
        validate_fields(self, "", CampaignError)
        folder_name("name", self.name, error=CampaignError)  # reports/campaigns/<name>/
        if self.sampler not in SAMPLERS:
            raise CampaignError(f"sampler = {self.sampler!r}: expected one of {list(SAMPLERS)}")
        bad = [c for c in self.controllers if c not in CONTROLLERS]
        if bad or not self.controllers or len(set(self.controllers)) != len(self.controllers):
            raise CampaignError(f"controllers = {list(self.controllers)}: expected distinct names among "
                                f"{list(CONTROLLERS)}")
        if not self.scenarios:
            raise CampaignError("a campaign needs at least one [[scenario]]")
        if not self.alternatives:
            raise CampaignError("plant.alternatives: expected at least one parameter set")
        if self.sampler == "saltelli" and self.samples & (self.samples - 1):
            # the balance of the Sobol' points the design is built on needs a power of 2
            raise CampaignError(f"samples = {self.samples}: the saltelli sampler needs a power of 2 "
                                f"(e.g. {1 << self.samples.bit_length() - 1} or {1 << self.samples.bit_length()})")
        if isinstance(self.duration, int):
            object.__setattr__(self, "duration", float(self.duration))

    def dimensions(self, scenario: int) -> tuple[str, ...]:
        """The sampled dimensions of scenario ``scenario`` (an index), in the sampler's order:
        its variations (``v.<name>``), the uncertain parameters (``p.<key>``) and, with more
        than one plant alternative, the alternative drawn (``a.plant``)."""
        sv = self.scenarios[scenario]
        return (tuple(f"v.{k}" for k, _, _ in sv.vary) + tuple(f"p.{u.key}" for u in self.uncertain)
                + (("a.plant",) if len(self.alternatives) > 1 else ()))

    def scenario_samples(self, scenario: int) -> int:
        """Samples flown in scenario ``scenario`` by each controller: ``samples``, or for the
        saltelli design N (d + 2) (the matrices A, B and the d matrices A with one column of B)."""
        if self.sampler == "saltelli":
            return self.samples * (len(self.dimensions(scenario)) + 2)
        return self.samples

    def build_options(self, controller: str) -> dict[str, Any]:
        """What the controller kind is built with in this campaign: its ``gains`` if the
        campaign gives some, its export folder (``sil``) if it flies generated C (else
        nothing: its nominal design)."""
        return {"gains": g for c, g in self.gains if c == controller} | {"sil": f for c, f in self.sil if c == controller}

    @property
    def n_runs(self) -> int:
        """Runs in the campaign: samples flown per scenario x controllers, summed over the scenarios."""
        return sum(self.scenario_samples(j) for j in range(len(self.scenarios))) * len(self.controllers)


def load_vehicle(name_or_path: str) -> Vehicle:
    """A bundled parameter set by name, or a parameter file."""
    return bundled(name_or_path) if name_or_path in BUNDLED_SETS else load(name_or_path)


def perturbed_plant(nominal: Vehicle, parameters: tuple[tuple[str, float], ...]) -> Vehicle:
    """The nominal set with the sampled parameter values (validated as any parameter set:
    a value outside a parameter's valid range raises :class:`ParameterError`)."""
    by_section: dict[str, dict[str, float]] = {}
    for key, v in parameters:
        section, _, name = key.partition(".")
        by_section.setdefault(section, {})[name] = v
    changes = {s: dataclasses.replace(getattr(nominal, s), **kv) for s, kv in by_section.items()}
    return dataclasses.replace(nominal, **changes) if changes else nominal


def box_parameters(uncertain: tuple[Uncertain, ...], nominal: Vehicle, q: np.ndarray) -> tuple[tuple[str, float], ...]:
    """The uncertain parameters' values at unit coordinates ``q`` (any real for a uniform
    distribution: the box extended linearly; in [0, 1) for a normal one, its quantile)."""
    q = np.asarray(q, dtype=float)
    if q.shape != (len(uncertain),) or not np.all(np.isfinite(q)):
        raise InputError(f"q = {q.tolist()}: expected {len(uncertain)} finite unit coordinates")
    out = []
    for u, qk in zip(uncertain, q):
        if not u.dist.startswith("uniform") and not 0.0 <= qk < 1.0:
            raise InputError(f"q[{u.key}] = {qk:g}: a {u.dist} has no point outside [0, 1)")
        out.append((u.key, u.value(parameter_value(nominal, u.key), float(qk))))
    return tuple(out)


#: a normal's edges as the box check takes them: +-4 sigma (q = 3.2e-5 and 1 - 3.2e-5)
NORMAL_EDGE_Q = float(norm.cdf(-4.0))
#: up to this many uncertain parameters every corner of the box is checked; beyond, each edge alone
CORNER_CHECK_MAX = 8


def check_box(origin: str, nominal: dict[str, Vehicle], uncertain: tuple[Uncertain, ...]) -> None:
    """Refuse a box whose edges are no valid vehicle on some alternative, before any run:
    every corner (one parameter's edge at a time past :data:`CORNER_CHECK_MAX` parameters),
    a uniform's edges at lo and hi, a normal's at +-4 sigma."""
    if not uncertain:
        return
    edges = [(0.0, 1.0) if u.dist.startswith("uniform") else (NORMAL_EDGE_Q, 1.0 - NORMAL_EDGE_Q) for u in uncertain]
    mid = [0.5] * len(uncertain)
    if len(uncertain) <= CORNER_CHECK_MAX:
        points = [list(p) for p in itertools.product(*edges)]
    else:
        points = [mid[:k] + [e] + mid[k + 1:] for k, pair in enumerate(edges) for e in pair]
    for alt, v in nominal.items():
        for q in points:
            pars = box_parameters(uncertain, v, np.asarray(q))
            try:
                perturbed_plant(v, pars)
            except ParameterError as exc:
                at = ", ".join(f"{k} = {x:.6g}" for (k, x), qk in zip(pars, q) if qk != 0.5)
                raise CampaignError(f"{origin}: [plant.uncertain] reaches a plant that is not a valid vehicle on "
                                    f"{alt!r} (at {at}): {exc}; narrow the box") from None


def parameter_value(vehicle: Vehicle, key: str) -> float:
    """The value of a numeric parameter by its dotted key (``viscous.Z_alpha``)."""
    section, _, name = key.partition(".")
    table = getattr(vehicle, section, None)
    if not name or table is None or not dataclasses.is_dataclass(table) or not hasattr(table, name):
        raise CampaignError(f"plant.uncertain: {key!r} is not a parameter; expected 'section.name', e.g. "
                            + ", ".join(map(repr, EXAMPLE_KEYS)))
    v = getattr(table, name)
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise CampaignError(f"plant.uncertain: {key!r} = {v!r} is not a single number")
    return float(v)


def _variation(origin: str, sc: Scenario, data: Any) -> tuple[tuple[str, float, float], ...]:
    if not isinstance(data, dict):
        raise CampaignError(f"{origin}: [scenario.vary] = {data!r}: expected a table")
    out = []
    for k, rng in data.items():
        if k not in VARIATIONS:
            raise CampaignError(f"{origin}: scenario {sc.name!r}: vary.{k} is not a variation; expected among "
                                f"{sorted(VARIATIONS)}")
        unit, (lo_ok, hi_ok), modes = VARIATIONS[k]
        if sc.mode not in modes:
            raise CampaignError(f"{origin}: scenario {sc.name!r}: vary.{k} is for {' or '.join(modes)} scenarios")
        if not (isinstance(rng, list) and len(rng) == 2):
            raise CampaignError(f"{origin}: scenario {sc.name!r}: vary.{k} = {rng!r}: expected [lo, hi]")
        for v in rng:
            check_number(f"{origin}: scenario {sc.name!r}: vary.{k}", v, unit, (lo_ok, hi_ok, False, False),
                         CampaignError)
        lo, hi = float(rng[0]), float(rng[1])
        if not lo <= hi:
            raise CampaignError(f"{origin}: scenario {sc.name!r}: vary.{k} = {rng}: expected lo <= hi")
        if k in ("depth_step", "heading_change_deg") and sc.mode == "cruise":
            table = sc.depth_ref if k == "depth_step" else sc.heading_ref_deg
            if len(table) < 2:
                raise CampaignError(f"{origin}: scenario {sc.name!r}: vary.{k} needs a scenario with a "
                                    f"{'depth' if k == 'depth_step' else 'heading'} step")
        if k == "depth_step":
            o = sc.mpc
            for step in (lo, hi):
                z1 = sc.initial_depth + step
                if not o.depth_min <= z1 <= min(o.depth_max, 500.0):
                    raise CampaignError(
                        f"{origin}: scenario {sc.name!r}: vary.depth_step = {step:g} m takes the depth to "
                        f"{z1:g} m, outside the scenario's [{o.depth_min:g}, {min(o.depth_max, 500.0):g}] m")
        out.append((k, lo, hi))
    return tuple(out)


def _expect(origin: str, where: str, table: dict[str, Any], allowed: set[str], required: set[str]) -> None:
    check_keys(origin, where, table, allowed, required, CampaignError)


def loads_campaign(text: str, origin: str = "<string>", base: Path | None = None) -> Campaign:
    """Parse and validate campaign text; relative file names are relative to ``base``."""
    data = parse_toml(text, origin, CampaignError)
    _expect(origin, "top level", data, {"name", "description", "samples", "seed", "sampler", "controllers",
                                        "design", "duration", "scenario", "plant", "gains", "sil"},
            {"name", "description", "samples", "seed", "scenario"})

    def path(s: Any, what: str, bundled_names: tuple[str, ...] | dict) -> str:
        if not isinstance(s, str):
            raise CampaignError(f"{origin}: {what} = {s!r}: expected a bundled name or a file name")
        if s in bundled_names or base is None or Path(s).is_absolute():
            return s
        return str(base / s)

    scenarios = []
    if not isinstance(data["scenario"], list):
        raise CampaignError(f"{origin}: scenario must be an array of tables ([[scenario]])")
    for entry in data["scenario"]:
        if not isinstance(entry, dict):
            raise CampaignError(f"{origin}: [[scenario]] = {entry!r}: expected a table")
        _expect(origin, "scenario", entry, {"name", "vary"}, {"name"})
        src = path(entry["name"], "scenario.name", BUNDLED_SCENARIOS)
        try:
            sc = load_scenario(src)
        except ScenarioError as exc:
            raise CampaignError(f"{origin}: scenario {entry['name']!r}: {exc}") from None
        scenarios.append(ScenarioVariation(scenario=sc, source=src, vary=_variation(origin, sc, entry.get("vary", {}))))
    plant = data.get("plant", {})
    if not isinstance(plant, dict):
        raise CampaignError(f"{origin}: [plant] = {plant!r}: expected a table")
    _expect(origin, "plant", plant, {"alternatives", "uncertain"}, set())
    alts = plant.get("alternatives", ["petrel"])
    if not isinstance(alts, list):
        raise CampaignError(f"{origin}: plant.alternatives = {alts!r}: expected a list of parameter sets")
    alts = tuple(path(a, "plant.alternatives", BUNDLED_SETS) for a in alts)
    design = path(data.get("design", "petrel"), "design", BUNDLED_SETS)
    nominal = {}
    for name in (design, *alts):
        try:
            nominal[name] = load_vehicle(name)
        except ParameterError as exc:
            raise CampaignError(f"{origin}: parameter set {name!r}: {exc}") from None
    unc = []
    table = plant.get("uncertain", {})
    if not isinstance(table, dict):
        raise CampaignError(f"{origin}: [plant.uncertain] = {table!r}: expected a table")
    for key, d in table.items():
        if not isinstance(d, dict):
            raise CampaignError(f"{origin}: plant.uncertain.{key!r} = {d!r}: expected {{dist = ..., ...}}")
        _expect(origin, f"plant.uncertain.{key!r}", d, {"dist", "lo", "hi", "sigma"}, {"dist"})
        for v in nominal.values():
            parameter_value(v, key)
        try:
            unc.append(Uncertain(key=key, **d))
        except CampaignError as exc:
            raise CampaignError(f"{origin}: {exc}") from None
    check_box(origin, {a: nominal[a] for a in alts}, tuple(unc))
    controllers = data.get("controllers", list(CONTROLLERS))
    if not isinstance(controllers, list):
        raise CampaignError(f"{origin}: controllers = {controllers!r}: expected a list, e.g. ['pid', 'mpc']")
    gains = parse_gains(origin, data.get("gains", {}), controllers, scenarios, path)
    sil = parse_sil(origin, data.get("sil", {}), controllers, scenarios, path)
    if set(dict(gains)) & set(dict(sil)):
        raise CampaignError(f"{origin}: {sorted(set(dict(gains)) & set(dict(sil)))}: in [gains] and [sil]; an "
                            "exported controller's gains are built in")
    for k in ("name", "description", "sampler"):
        if k in data and not isinstance(data[k], str):
            raise CampaignError(f"{origin}: {k} = {data[k]!r}: expected a string")
    try:
        return Campaign(name=data["name"], description=data["description"], samples=data["samples"],
                        seed=data["seed"], sampler=data.get("sampler", "lhs"), controllers=tuple(controllers),
                        design=design, duration=data.get("duration"), scenarios=tuple(scenarios),
                        alternatives=alts, uncertain=tuple(unc), gains=gains, sil=sil, origin=origin,
                        text=text)
    except CampaignError as exc:
        raise CampaignError(f"{origin}: {exc}") from None


def load_campaign(name_or_path: str | Path) -> Campaign:
    """A bundled campaign by name, or a campaign file.

    Raises
    ------
    CampaignError
        Unknown name, unreadable file, or an invalid key or value (named in the message).
    """
    text, origin, base = named_toml(name_or_path, BUNDLED_CAMPAIGNS, "campaigns", "campaign", CampaignError)
    return loads_campaign(text, origin=origin, base=base)


def bundled_campaign_text(name: str) -> str:
    """Text of a bundled campaign file (to copy and edit)."""
    if name not in BUNDLED_CAMPAIGNS:
        raise CampaignError(f"campaign {name!r}: expected one of {list(BUNDLED_CAMPAIGNS)}")
    return resources.files("petrel_ctrl").joinpath("data", "campaigns", f"{name}.toml").read_text("utf-8")


