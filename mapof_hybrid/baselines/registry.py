"""The controllers by name, with parameters by the stated rule, and one run of each.

Names: ``mapof`` (the exact hybrid simulator, :func:`mapof_hybrid.sim.exact.simulate`,
continuous time, exact measurements), ``mapof-zoh`` and ``mapof-nodwell`` (the sampled-
data MAPOF of :mod:`~mapof_hybrid.baselines.mapof_zoh`, with the paper's dwell times and
with ``DwellTimes(0, 0)``), ``apf`` (:mod:`~mapof_hybrid.baselines.apf`), ``cbf`` and
``cbf-qp`` (:mod:`~mapof_hybrid.baselines.cbf`). Baseline parameters come from the MAPOF
gains and geometry by the rules of ``Apf.matched``, ``Cbf.matched``, ``CbfQp.matched``
(``docs/baselines.md``), never tuned per scheme.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import ParameterError
from ..model.params import DwellTimes, Gains, Geometry, Scenario
from .apf import Apf
from .cbf import Cbf, CbfQp
from .mapof_zoh import MapofSampled
from .metrics import MU_COLLISION, RunMetrics, StallTest, exact_metrics
from .zoh import ZohRun, simulate_zoh

__all__ = ["CONTROLLERS", "make_controller", "run_controller"]

#: Every controller name, in table order.
CONTROLLERS: tuple[str, ...] = ("mapof", "mapof-zoh", "mapof-nodwell", "apf", "cbf", "cbf-qp")


def make_controller(name: str, gains: Gains, geometry: Geometry, dwell: DwellTimes) -> Any:
    """The sampled controller called ``name`` (``mapof`` gives the sampled MAPOF too).

    Raises
    ------
    ParameterError
        Unknown name.
    """
    if name in ("mapof", "mapof-zoh"):
        return MapofSampled(gains, geometry, dwell, name=name)
    if name == "mapof-nodwell":
        return MapofSampled(gains, geometry, DwellTimes(0.0, 0.0), name=name)
    if name == "apf":
        return Apf.matched(gains, geometry)
    if name == "cbf":
        return Cbf.matched(gains, geometry)
    if name == "cbf-qp":
        return CbfQp.matched(gains, geometry)
    raise ParameterError(f"unknown controller {name!r}; choose from {', '.join(CONTROLLERS)}")


def run_controller(
    name: str, scenario: Scenario, gains: Gains, geometry: Geometry, dwell: DwellTimes, *,
    rate: float = 100.0, horizon: float = 40.0, noise: float = 0.0,
    rng: np.random.Generator | None = None, mu: float = MU_COLLISION,
    stall: StallTest | None = None, sim: str = "zoh",
) -> tuple[RunMetrics, Any]:
    """One run: ``(metrics, trajectory)`` (a HybridTrajectory for ``mapof``, a ZohRun for
    ``sim="zoh"``, None for ``sim="continuous"``).

    ``mapof`` runs the exact simulator and so cannot see measurement noise: with
    ``noise > 0`` it is a :class:`ParameterError` (use ``mapof-zoh``). ``sim`` chooses
    how the other controllers run: ``"zoh"`` at ``rate`` Hz
    (:func:`~mapof_hybrid.baselines.zoh.simulate_zoh`) or ``"continuous"``
    (:func:`~mapof_hybrid.baselines.continuous.simulate_continuous`, noise-free,
    memoryless controllers only).
    """
    if sim not in ("zoh", "continuous"):
        raise ParameterError(f"sim must be 'zoh' or 'continuous', got {sim!r}")
    if name == "mapof":
        if noise > 0:
            raise ParameterError("'mapof' is the exact continuous-time simulator with exact "
                                 "measurements; with noise use 'mapof-zoh' or 'mapof-nodwell'")
        from ..sim.exact import simulate

        tr = simulate(scenario, gains, geometry, dwell, horizon=horizon)
        return exact_metrics(tr, mu=mu, stall=stall), tr
    ctrl = make_controller(name, gains, geometry, dwell)
    if sim == "continuous":
        if noise > 0:
            raise ParameterError("sim='continuous' has no sampled measurements: noise must be 0")
        from .continuous import simulate_continuous

        return simulate_continuous(scenario, ctrl, horizon=horizon, mu=mu, stall=stall), None
    run: ZohRun = simulate_zoh(scenario, ctrl, rate=rate, horizon=horizon, noise=noise,
                               rng=rng, stall=stall)
    return run.metrics(mu), run
