"""The plants a design must hold on: a :class:`DesignSet`.

A design set is built from a campaign's plant description (its ``[plant]`` alternatives and
``[plant.uncertain]`` box, :mod:`petrel_ctrl.campaign.spec`): every alternative's nominal
set, ``samples`` Latin-hypercube points of the box per alternative and, on request, box
corners.  Its samples are drawn from a stream of their own (``seed``, then a fixed stream
tag), never the campaign's: a design tuned on a design set is then flown on the campaign's
own samples, which it has not seen.

Points of the box are given in unit coordinates ``q`` (one per uncertain parameter; 0 and
1 the box's edges, 0.5 its centre): :func:`box_plant` makes the plant at any ``q``, also
outside the unit box (a box scaled about its centre, for the robust stability margin).

Units: each parameter's own (the parameter file's); ``q`` is dimensionless.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.stats import qmc

from ..campaign.cases import perturbed_plant
from ..campaign.spec import Campaign, Uncertain, box_parameters, load_campaign, load_vehicle
from ..errors import InputError
from ..params import Vehicle
from ..validate import integer_in

__all__ = ["Member", "DesignSet", "design_set", "box_plant", "box_parameters", "DESIGN_SET_STREAM"]

#: the design set's sample stream (SeedSequence([seed, DESIGN_SET_STREAM, alternative])): a
#: campaign's scenarios use the streams 0, 1, ...; this one is far from them
DESIGN_SET_STREAM = 7_919


@dataclass(frozen=True)
class Member:
    """One plant of a design set.

    Attributes
    ----------
    label : str
        ``'<alternative>'`` (its nominal set), ``'<alternative> #k'`` (the k-th sample) or
        ``'<alternative> corner k'``.
    alternative : str
        The bundled parameter set (or file) the box is applied to.
    q : tuple of float
        Its unit box coordinates (0.5 everywhere for the nominal).
    parameters : tuple of (str, float)
        The uncertain parameters' values (dotted key, the parameter's unit).
    vehicle : Vehicle
        The plant.
    """

    label: str
    alternative: str
    q: tuple[float, ...]
    parameters: tuple[tuple[str, float], ...]
    vehicle: Vehicle = field(compare=False, repr=False)


@dataclass(frozen=True)
class DesignSet:
    """The plants a design must hold on (module docstring)."""

    name: str
    alternatives: tuple[str, ...]
    uncertain: tuple[Uncertain, ...]
    members: tuple[Member, ...]
    seed: int
    source: str

    @property
    def keys(self) -> tuple[str, ...]:
        return tuple(u.key for u in self.uncertain)

    def summary(self) -> dict[str, object]:
        """Machine-readable: the set's origin and every member's label, alternative and q."""
        return {"name": self.name, "source": self.source, "seed": self.seed, "alternatives": list(self.alternatives),
                "uncertain": [dataclasses.asdict(u) for u in self.uncertain],
                "members": [{"label": m.label, "alternative": m.alternative, "q": list(m.q)} for m in self.members]}


def box_plant(ds: DesignSet, alternative: str, q: np.ndarray) -> Vehicle:
    """The plant ``alternative`` at unit box coordinates ``q`` (a
    :class:`~petrel_ctrl.errors.ParameterError` if it is no valid vehicle)."""
    if alternative not in ds.alternatives:
        raise InputError(f"alternative = {alternative!r}: the design set's are {list(ds.alternatives)}")
    nominal = load_vehicle(alternative)
    return perturbed_plant(nominal, box_parameters(ds.uncertain, nominal, q))


def design_set(campaign: Campaign | str | Path, *, samples: int = 8, seed: int = 2026, corners: int = 0) -> DesignSet:
    """The design set of a campaign's plant description (module docstring).

    Parameters
    ----------
    campaign : Campaign, or a bundled campaign's name or a campaign file
    samples : int
        Latin-hypercube samples of the box per alternative (0-1000), besides its nominal.
    seed : int
        The samples' seed (their stream is not the campaign's).
    corners : int
        Box corners per alternative (0-1000), drawn at random from the 2^d (all of them if
        2^d is fewer).
    """
    c = campaign if isinstance(campaign, Campaign) else load_campaign(campaign)
    samples = integer_in("samples", samples, 0, 1000)
    seed = integer_in("seed", seed, 0, 2**32 - 1)
    corners = integer_in("corners", corners, 0, 1000)
    d = len(c.uncertain)
    members: list[Member] = []
    for a, alt in enumerate(c.alternatives):
        nominal = load_vehicle(alt)
        members.append(Member(alt, alt, (0.5,) * d, box_parameters(c.uncertain, nominal, np.full(d, 0.5))
                              if d else (), nominal))
        if d == 0:
            continue
        rng = np.random.default_rng(np.random.SeedSequence([seed, DESIGN_SET_STREAM, a]))
        Q = qmc.LatinHypercube(d, seed=rng).random(samples) if samples else np.zeros((0, d))
        for k, q in enumerate(Q):
            pars = box_parameters(c.uncertain, nominal, q)
            members.append(Member(f"{alt} #{k}", alt, tuple(map(float, q)), pars, perturbed_plant(nominal, pars)))
        n_corner = min(corners, 2**d) if d < 60 else corners
        bits = (rng.choice(2**d, n_corner, replace=False) if d < 60 and n_corner else
                rng.integers(0, 2, (n_corner, d)))
        for k, b in enumerate(bits):
            q = (np.array([(int(b) >> i) & 1 for i in range(d)], dtype=float) if np.ndim(b) == 0 else
                 np.asarray(b, dtype=float))
            # the corner at the box's edge (q = 1 is the upper edge for a uniform)
            pars = box_parameters(c.uncertain, nominal, q)
            members.append(Member(f"{alt} corner {k}", alt, tuple(map(float, q)), pars,
                                  perturbed_plant(nominal, pars)))
    return DesignSet(c.name, c.alternatives, c.uncertain, tuple(members), seed, c.origin)
