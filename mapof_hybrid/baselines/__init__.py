"""Baselines: the collision-avoidance controllers a user would pick instead of MAPOF.

On the same double integrator ``xi'' = u`` (Eq. 1), damping ``k_d``, targets and
obstacles as the paper: the classical artificial potential field of Khatib
(:mod:`~mapof_hybrid.baselines.apf`), exponential control-barrier-function safety
filters on MAPOF's attraction controller, in closed form and as a cvxpy + Clarabel QP
with an input bound (:mod:`~mapof_hybrid.baselines.cbf`), and MAPOF itself as a
sampled-data controller (:mod:`~mapof_hybrid.baselines.mapof_zoh`, with and without the
dwell times). Runs at a zero-order-hold control rate with measurement noise
(:mod:`~mapof_hybrid.baselines.zoh`) or in continuous time with ``solve_ivp``
(:mod:`~mapof_hybrid.baselines.continuous`), and the metrics of a run
(:mod:`~mapof_hybrid.baselines.metrics`). An engine: it uses the model and the
simulator's result types (``sim``); the campaign is in
:mod:`mapof_hybrid.studies.controllers`.
"""

from __future__ import annotations

from .apf import Apf, apf_control, apf_head_on_equilibrium
from .cbf import Cbf, CbfQp, cbf_constraints, cbf_filter, project_halfplane, qp_solve_cvxpy
from .continuous import simulate_continuous
from .mapof_zoh import MapofSampled
from .metrics import RunMetrics, StallTest, exact_metrics, mapof_clearance
from .registry import CONTROLLERS, make_controller, run_controller
from .zoh import ZohRun, simulate_zoh, zoh_clearance

__all__ = [
    "Apf",
    "apf_control",
    "apf_head_on_equilibrium",
    "Cbf",
    "CbfQp",
    "cbf_constraints",
    "cbf_filter",
    "CONTROLLERS",
    "exact_metrics",
    "make_controller",
    "mapof_clearance",
    "MapofSampled",
    "project_halfplane",
    "qp_solve_cvxpy",
    "run_controller",
    "RunMetrics",
    "simulate_continuous",
    "simulate_zoh",
    "StallTest",
    "zoh_clearance",
    "ZohRun",
]
