"""A campaign's cases: the samples drawn (scipy.stats.qmc) and what a case is.

A case is plain data (a scenario index, a controller name, a plant alternative, factors and
variations as numbers, a seed), so it travels to a Dask worker as a few hundred bytes;
the worker builds the plant, the scenario and the design from it
(:mod:`petrel_ctrl.campaign.runner`).  Sample ``i`` of a scenario is the same plant and
variation for every controller: the controllers are compared on identical cases.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from scipy.stats import qmc

from ..params import Vehicle
from ..scenario import Current, Scenario
from .spec import Campaign, parameter_value, perturbed_plant

__all__ = ["Case", "sample_cases", "perturbed_plant", "varied_scenario", "saltelli_design", "sobol_design_values"]


@dataclass(frozen=True)
class Case:
    """One closed-loop run of a campaign.

    Attributes
    ----------
    case_id : str
        ``<scenario index>-<sample>-<controller>``, unique in the campaign.
    scenario : int
        Index into :attr:`Campaign.scenarios`.
    sample : int
    controller : str
    plant : str
        The plant alternative (a bundled set's name or a params file).
    parameters : tuple of (key, value)
        The uncertain parameters' sampled values (in their units), dotted keys.
    variations : tuple of (name, value)
        The scenario variations' sampled values (units as in :data:`spec.VARIATIONS`).
    seed : int
        The run's measurement-noise seed.
    """

    case_id: str
    scenario: int
    sample: int
    controller: str
    plant: str
    parameters: tuple[tuple[str, float], ...]
    variations: tuple[tuple[str, float], ...]
    seed: int


def _unit_samples(campaign: Campaign, d: int, stream: int) -> np.ndarray:
    """(samples, d) points in [0, 1)^d from the campaign's sampler and seed."""
    n = campaign.samples
    if d == 0:
        return np.zeros((campaign.scenario_samples(stream), 0))
    seed = np.random.SeedSequence([campaign.seed, stream])
    if campaign.sampler == "lhs":
        return qmc.LatinHypercube(d, seed=np.random.default_rng(seed)).random(n)
    if campaign.sampler == "saltelli":
        return saltelli_design(n, d, seed)
    if campaign.sampler == "sobol":
        # scrambled Sobol; balance properties need n a power of 2 (else still a valid design)
        m = math.ceil(math.log2(max(n, 2)))
        return qmc.Sobol(d, scramble=True, seed=np.random.default_rng(seed)).random_base2(m)[:n]
    return np.random.default_rng(seed).random((n, d))


def saltelli_design(n: int, d: int, seed: np.random.SeedSequence | int) -> np.ndarray:
    """Saltelli's design, (n (d + 2), d) points in [0, 1)^d: the rows of A, of B, then for
    each dimension k the rows of A with column k taken from B (A_B^(k)).

    A and B are the two halves of one scrambled Sobol' sample in 2d dimensions, as
    :func:`scipy.stats.sobol_indices` builds them; the runs' values in this order are
    what :func:`sobol_design_values` splits back into f_A, f_B and f_AB.
    """
    AB = qmc.Sobol(2 * d, scramble=True, seed=np.random.default_rng(seed)).random(n)
    A, B = AB[:, :d], AB[:, d:]
    blocks = [A, B]
    for k in range(d):
        ABk = A.copy()
        ABk[:, k] = B[:, k]
        blocks.append(ABk)
    return np.vstack(blocks)


def sobol_design_values(values: np.ndarray, n: int, d: int) -> dict[str, np.ndarray]:
    """Split a metric's values over a Saltelli design (in :func:`saltelli_design`'s order,
    length n (d + 2)) into the f_A (n,), f_B (n,) and f_AB (d, n) that
    :func:`scipy.stats.sobol_indices` takes."""
    values = np.asarray(values, dtype=float)
    if values.shape != (n * (d + 2),):
        raise ValueError(f"values: expected {n * (d + 2)} values (n = {n}, d = {d}), got shape {values.shape}")
    return {"f_A": values[:n], "f_B": values[n:2 * n], "f_AB": values[2 * n:].reshape(d, n)}


def sample_cases(campaign: Campaign, nominal: dict[str, Vehicle]) -> list[Case]:
    """Every case of the campaign, in a fixed order (reproducible from the seed alone).

    ``nominal`` maps each plant alternative to its nominal parameter set (the factors
    apply to it).
    """
    cases = []
    n_alt = len(campaign.alternatives)
    for j, sv in enumerate(campaign.scenarios):
        U = _unit_samples(campaign, len(campaign.dimensions(j)), j)
        for i in range(campaign.scenario_samples(j)):
            u = U[i]
            var = tuple((k, lo + float(u[m]) * (hi - lo)) for m, (k, lo, hi) in enumerate(sv.vary))
            off = len(sv.vary)
            alt = campaign.alternatives[min(int(u[-1] * n_alt), n_alt - 1)] if n_alt > 1 else campaign.alternatives[0]
            pars = tuple((p.key, p.value(parameter_value(nominal[alt], p.key), float(u[off + m])))
                         for m, p in enumerate(campaign.uncertain))
            seed = int(np.random.SeedSequence([campaign.seed, j, i]).generate_state(1)[0])
            for c in campaign.controllers:
                cases.append(Case(f"{j}-{i:05d}-{c}", j, i, c, alt, pars, var, seed))
    return cases


def varied_scenario(sc: Scenario, variations: tuple[tuple[str, float], ...], seed: int,
                    duration: float | None) -> Scenario:
    """The scenario with a case's variations, noise seed and the campaign's duration."""
    v = dict(variations)
    changes: dict = {"seed": seed}
    if duration is not None:
        changes["duration"] = duration
    if "depth_step" in v:
        t1 = sc.depth_ref[-1][0]
        changes["depth_ref"] = sc.depth_ref[:-1] + ((t1, sc.initial_depth + v["depth_step"]),)
    if "heading_change_deg" in v:
        if sc.mode == "cruise":
            t1 = sc.heading_ref_deg[-1][0]
            changes["heading_ref_deg"] = sc.heading_ref_deg[:-1] + (
                (t1, sc.initial_heading_deg + v["heading_change_deg"]),)
        else:
            assert sc.glide is not None
            changes["glide"] = dataclasses.replace(sc.glide,
                                                   heading_deg=sc.initial_heading_deg + v["heading_change_deg"])
    if {"current_speed", "current_direction_deg", "current_down"} & set(v):
        c = sc.current
        speed = v.get("current_speed", c.speed_surface)
        direction = v.get("current_direction_deg", c.direction_surface_deg)
        changes["current"] = Current(speed_surface=speed, direction_surface_deg=direction, speed_deep=speed,
                                     direction_deep_deg=direction, depth_deep=c.depth_deep,
                                     down=v.get("current_down", c.down))
    return dataclasses.replace(sc, **changes)


