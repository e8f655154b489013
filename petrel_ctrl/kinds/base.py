"""What a controller kind gives the workbench: one :class:`ControllerKind` per kind, read by
every command that designs, flies, screens or reviews a controller (``sim``, ``campaign``,
``mission``, ``review``, the stability report).  Code outside :mod:`petrel_ctrl.kinds` never
compares a kind's name with a string: it asks the registry for the kind and calls its parts.

Units and frames are those of the parts' own modules: SI and radians, deviations from the
trim for the LTI forms, the body and NED frames of docs/model.md sec. 1.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ..control.interface import Controller
from ..loops.checks import DesignLoop, Review
from ..loops.lti import ControllerLTI
from ..params import Vehicle
from ..request import DesignRequest
from ..scenario import Scenario

__all__ = ["ControllerKind"]


@dataclass(frozen=True, kw_only=True)
class ControllerKind:
    """One kind of controller and what the workbench needs of it.

    The design parts (``build``, ``design_loops``, ``screen``, ``fixed_phase``,
    ``scheduled``) are called with a :class:`~petrel_ctrl.request.DesignRequest` or a
    :class:`~petrel_ctrl.scenario.Scenario`; the kind's own function is always handed the
    request (a scenario's is :meth:`DesignRequest.of` it), so a kind is written once for
    scenarios and mission legs alike.

    Attributes
    ----------
    name : str
        The name users give (``--controller NAME``, ``controllers = [...]`` in a campaign,
        ``controller = NAME`` in a mission leg).
    summary : str
        One line for help texts and reports.
    build : callable
        ``build(vehicle, req, *, gains=None, schedule=False) -> Controller``: the controller
        designed on ``vehicle`` for the design request ``req`` (its mode, trim, sample
        time, noise, limits and options), with fresh state.  ``gains`` (a loaded gains file) and ``schedule``
        (cruise speed scheduling) are refused with an :class:`~petrel_ctrl.errors.InputError`
        by a kind that has none.
    design_loops : callable
        ``design_loops(vehicle, req, plant_vehicle) -> list[DesignLoop]``: one (sampled
        plant, LTI controller) pair per phase the controller runs, designed on ``vehicle``
        and closed on ``plant_vehicle``'s linearisation at the same trim specification.
    review : callable
        ``review(vehicle, sc, plant_vehicle) -> Review``: the closed-loop checks of every
        phase and the kind's own design checks, designed on the scenario's request and
        judged against the scenario (its spec and references).
    screen : callable
        ``screen(design_vehicle, plant_vehicle, req) -> dict``: the campaign's linear screen
        of one sampled plant closed by the nominal design (``stable``, ``disk_margin`` [-],
        ``phase_margin_deg`` and the kind's own figures).
    fixed_phase : callable
        ``fixed_phase(vehicle, req) -> (Controller, ControllerLTI)``: the controller held in
        its first phase (a glide never turning its dive), and that phase's LTI form, for a
        frequency response measured over runs longer than a yo.
    scheduled : callable
        ``scheduled(req) -> bool``: whether the controller switches its design with the
        measured speed under this request (then no fixed-design speed check applies).
    metrics : frozenset of str
        Campaign metrics (``m.`` keys) only this kind reports.
    own_metrics : callable
        ``own_metrics(sc, result) -> dict``: those metrics of one closed-loop run (a
        :class:`~petrel_ctrl.closed_loop.ClosedLoopResult`), keyed as in ``metrics``.
    color : str
        Its colour in the comparison figures (a matplotlib colour).
    sim_cost_s : tuple of float
        Worker seconds per simulated second of one of its closed-loop runs on the
        nonlinear model, (cruise, glide), measured (cruise_depth_heading and glide_sawtooth,
        300 s each, the 2-core machine under load): what a campaign's cost estimate multiplies.
    """

    name: str
    summary: str
    build: Callable[..., Controller]
    design_loops: Callable[[Vehicle, DesignRequest, Vehicle], list[DesignLoop]]
    review: Callable[[Vehicle, Scenario, Vehicle | None], Review]
    screen: Callable[[Vehicle, Vehicle, DesignRequest], dict[str, Any]]
    fixed_phase: Callable[[Vehicle, DesignRequest], tuple[Controller, ControllerLTI]]
    scheduled: Callable[[DesignRequest], bool]
    metrics: frozenset[str] = frozenset()
    own_metrics: Callable[[Scenario, Any], dict[str, float]] = lambda sc, result: {}
    color: str = "k"
    sim_cost_s: tuple[float, float] = (0.01, 0.01)

    def cost_s(self, mode: str) -> float:
        """Worker seconds per simulated second in ``mode`` ('cruise' or 'glide')."""
        return self.sim_cost_s[0 if mode == "cruise" else 1]

    def __post_init__(self) -> None:
        # each design part is handed a DesignRequest, whatever its caller gave (argument
        # position of the request in its signature)
        for part, pos in (("build", 1), ("design_loops", 1), ("fixed_phase", 1), ("screen", 2), ("scheduled", 0)):
            object.__setattr__(self, part, _requesting(getattr(self, part), pos))


def _requesting(fn: Callable[..., Any], pos: int) -> Callable[..., Any]:
    """``fn`` with its positional argument ``pos`` made a :class:`DesignRequest`."""
    if getattr(fn, "_requesting", False):
        return fn

    @functools.wraps(fn)
    def call(*args: Any, **kw: Any) -> Any:
        if len(args) > pos:
            args = (*args[:pos], DesignRequest.of(args[pos]), *args[pos + 1:])
        return fn(*args, **kw)

    call._requesting = True  # type: ignore[attr-defined]
    return call
