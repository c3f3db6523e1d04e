"""Validation: the paper's analytical results held against simulated trajectories.

Per-run checks of Theorem 1, Corollary 1 and the certificates
(:mod:`~mapof_hybrid.validate.checks`) and random campaigns over gains and scenarios
(:mod:`~mapof_hybrid.validate.campaigns`), the latter also as resumable chunks on an
executor (:mod:`~mapof_hybrid.validate.campaign_tasks`). A study: it uses the engines.
"""

from __future__ import annotations

from .campaign_tasks import (
    DistributedCampaign,
    campaign_tasks,
    merge_campaign,
    report_of_record,
    run_campaign,
    run_campaign_task,
)
from .campaigns import (
    PASSAGE_TOL,
    PREMISE_IDS,
    CampaignReport,
    RunReport,
    campaign,
    make_certificates,
    random_gains,
    random_scenario,
    scenario_record,
    scenario_reports,
    summarize,
    validate_run,
)
from .checks import (
    REL_TOL,
    BoundRow,
    Check,
    LyapunovTrace,
    SwitchedRun,
    bound_rows,
    corollary1_rhs,
    eq30_residuals,
    lyapunov_trace,
    run_from_signal,
    run_from_trajectory,
    switch_records,
    theorem1_rhs,
)

__all__ = [
    "bound_rows",
    "BoundRow",
    "campaign",
    "campaign_tasks",
    "DistributedCampaign",
    "merge_campaign",
    "report_of_record",
    "run_campaign",
    "run_campaign_task",
    "CampaignReport",
    "Check",
    "corollary1_rhs",
    "eq30_residuals",
    "lyapunov_trace",
    "LyapunovTrace",
    "make_certificates",
    "PASSAGE_TOL",
    "PREMISE_IDS",
    "random_gains",
    "random_scenario",
    "REL_TOL",
    "run_from_signal",
    "run_from_trajectory",
    "RunReport",
    "scenario_record",
    "scenario_reports",
    "summarize",
    "switch_records",
    "SwitchedRun",
    "theorem1_rhs",
    "validate_run",
]
