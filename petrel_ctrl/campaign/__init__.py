"""Robustness campaigns: closed-loop Monte Carlo over the model's uncertainty, on Dask.

A campaign file (:mod:`.spec`) names scenarios and their variations, controllers, the
design model and the plant's uncertainty; :mod:`.cases` samples it (scipy.stats.qmc) into
plain-data cases; :mod:`.runner` flies one case into a flat record; :mod:`.executors` runs
cases serially or on Dask; :mod:`.store` streams records to Parquet; :mod:`.engine` ties
them together (resume, rerun); :mod:`.screen` is the linear robust screen and
:mod:`.report` the campaign report.
"""

from __future__ import annotations

from .cases import Case, perturbed_plant, sample_cases, varied_scenario
from .engine import (
    CampaignRun,
    CostEstimate,
    Rerun,
    campaign_cases,
    campaign_of_results,
    cost_estimate,
    record_differences,
    rerun_case,
    rescreen,
    run_campaign,
)
from .executors import DaskExecutor, SerialExecutor, executor
from .report import summarize, write_campaign_report
from .runner import campaign_guard, case_setup, fly_case, meets_spec, run_case
from .spec import BUNDLED_CAMPAIGNS, Campaign, Uncertain, bundled_campaign_text, load_campaign, loads_campaign
from .store import ResultStore, read_results

__all__ = [
    "Campaign", "Uncertain", "load_campaign", "loads_campaign", "bundled_campaign_text", "BUNDLED_CAMPAIGNS",
    "Case", "sample_cases", "perturbed_plant", "varied_scenario", "run_case", "fly_case", "meets_spec",
    "campaign_guard", "SerialExecutor", "DaskExecutor", "executor", "ResultStore", "read_results",
    "CampaignRun", "CostEstimate", "cost_estimate", "run_campaign", "campaign_cases", "rerun_case", "campaign_of_results", "Rerun",
    "record_differences", "case_setup", "summarize", "write_campaign_report", "rescreen",
]
