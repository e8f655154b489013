"""Figures from results (the only package that imports matplotlib).

Every function takes result objects and returns a :class:`matplotlib.figure.Figure`;
saving is the caller's business (:mod:`petrel_ctrl.report`).  Angles are shown in degrees,
depth positive down.

Submodules: :mod:`.common` (shared helpers), :mod:`.time_histories` (open- and closed-loop
runs), :mod:`.maps` (trim and eigenvalue maps across the envelope), :mod:`.design`
(Bode plots, linear-validity steps, the MPC tuning trade-off), :mod:`.loops` (closed-loop
sensitivities, disk margins across the envelope, the measured nonlinear frequency response),
:mod:`.identify` (correlations and residuals of a fit), :mod:`.campaign` (a campaign's
distributions and sensitivities), :mod:`.mission` (a mission's track,
timeline, controls and energy; the planner's energy-per-km map), :mod:`.robust` (nominal
against robust design on every plant, the cost of robustness, the flown spec fractions).
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")  # files only; no display is assumed anywhere (set before pyplot is imported)

from .campaign import campaign_ecdf, campaign_sensitivity, campaign_sobol
from .common import close
from .design import bode_channels, mpc_tradeoff, validity_steps
from .identify import correlation_heatmap, residual_bars
from .loops import margin_envelope, measured_bode, sensitivity_sigma
from .maps import TRIM_QUANTITIES, eigen_map, trim_map
from .robust import robust_members, robust_spec_fractions, robust_tradeoff, schedule_margins
from .mission import energy_per_km_map, mission_controls, mission_energy, mission_timeline, mission_track
from .time_histories import closed_loop_figure, sim_time_histories

__all__ = [
    "campaign_ecdf", "campaign_sensitivity", "campaign_sobol",
    "TRIM_QUANTITIES", "close", "sim_time_histories", "trim_map", "eigen_map",
    "bode_channels", "validity_steps", "closed_loop_figure", "mpc_tradeoff", "sensitivity_sigma",
    "margin_envelope", "measured_bode", "correlation_heatmap", "residual_bars",
    "mission_track", "mission_timeline", "mission_controls", "mission_energy", "energy_per_km_map",
    "robust_members", "robust_tradeoff", "robust_spec_fractions", "schedule_margins"
]
