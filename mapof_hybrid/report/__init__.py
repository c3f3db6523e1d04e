"""Report: what only presents results (markdown, figures, the reproduce report).

:func:`build_report` assembles the claims, bounds, certificates and scenarios into
markdown, JSON-ready data and matplotlib figures (:mod:`~mapof_hybrid.report.build`,
:mod:`~mapof_hybrid.report.scenarios`); :mod:`~mapof_hybrid.report.plotting` draws them
(matplotlib, imported when a figure is drawn; never ``show()``), and
:mod:`~mapof_hybrid.report.heatmaps` the heat maps of a gain sweep. Nothing here writes files:
the command line does.
"""

from __future__ import annotations

from .build import (
    Report,
    build_report,
)
from .heatmaps import (
    plot_sweep_heatmaps,
    sweep_panels,
)
from .markdown import (
    md_table,
)
from .narrative_plots import (
    plot_narrative_study,
)
from .plotting import (
    plot_force_map,
    plot_modes,
    plot_trajectories,
)
from .scenarios import (
    analysis_figures,
    scenarios_section,
)

__all__ = [
    "plot_sweep_heatmaps",
    "sweep_panels",
    "analysis_figures",
    "build_report",
    "md_table",
    "plot_force_map",
    "plot_modes",
    "plot_narrative_study",
    "plot_trajectories",
    "Report",
    "scenarios_section",
]
