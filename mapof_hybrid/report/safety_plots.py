"""Figures of the falsification study: robustness against evaluations, worst runs.

matplotlib only, imported inside the functions. Every function takes results and an
optional ``ax`` and returns the Figure; none calls ``show()``.

References
----------
Archila, Vande Wouwer, Schiffer, Section V (mu = 5 cm, security radius r_m).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from ..safety.evaluate import trajectory_min_clearance
from ..safety.falsify import FalsificationResult
from ..sim.exact import HybridTrajectory
from .plotting import MODE_COLOURS, _axes, plot_trajectories

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["plot_clearance", "plot_robustness_history", "plot_worst_trajectory"]


def plot_robustness_history(
    results: FalsificationResult | Sequence[FalsificationResult], ax: Axes | None = None
) -> Figure:
    """Best robustness found against the number of simulations, one line per result.

    The y axis is ``clearance - radius`` on a symmetric-log scale (so both the metres of
    a safe search and the millimetres of a near-collision are readable); below 0 is a
    violation.
    """
    res = [results] if isinstance(results, FalsificationResult) else list(results)
    fig, ax = _axes(ax)
    for r in res:
        best = np.asarray(r.best_so_far)
        ax.step(np.arange(1, len(best) + 1), best, where="post",
                label=f"{r.optimizer} seed {r.seed}")
        ax.plot(np.arange(1, len(best) + 1), r.history, ".", ms=2, alpha=0.3,
                color=ax.lines[-1].get_color())
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_yscale("symlog", linthresh=1e-3)
    ax.set_xlabel("simulations")
    ax.set_ylabel(f"robustness = clearance - {res[0].radius:g} m (m)")
    ax.set_title(f"falsification of the minimum distance, space '{res[0].space.name}'")
    ax.legend(fontsize=7)
    return fig


def plot_worst_trajectory(tr: HybridTrajectory, ax: Axes | None = None,
                          radius: float = 0.05) -> Figure:
    """The run with its obstacles and security disks, the closest approach marked."""
    fig = plot_trajectories(tr, ax)
    a = fig.axes[0] if ax is None else ax
    d, j, t = trajectory_min_clearance(tr)
    if j >= 0:
        p = tr.state(t)[0][0]
        a.plot(*p, "o", ms=9, mfc="none", mec="red", mew=1.5,
               label=f"closest: {d:.3g} m at {t:.2f} s")
        a.legend(fontsize=7, loc="best")
    a.set_title(f"{tr.scenario.name}: clearance {d:.3g} m (radius {radius:g} m)")
    return fig


def plot_clearance(tr: HybridTrajectory, ax: Axes | None = None, radius: float = 0.05,
                   dt: float = 0.005) -> Figure:
    """Distance to each obstacle over time (log scale), coloured by the applied mode.

    The curve is sampled every ``dt`` for display only; the marked minimum is the
    measured clearance of the run.
    """
    fig, ax = _axes(ax, (7.0, 3.2))
    ts, xi = tr.sample(dt)
    modes = tr.mode_at(ts)
    for j, z in enumerate(tr.scenario.zetas):
        dist = np.hypot(*(xi - z).T)
        ax.plot(ts, dist, color="0.75", lw=0.8, zorder=1)
        for m, c in MODE_COLOURS.items():
            sel = np.where(modes == m, dist, np.nan)
            ax.plot(ts, sel, color=c, lw=1.4, label=f"mode {m}" if j == 0 else None)
    d, j, t = trajectory_min_clearance(tr)
    if j >= 0:
        ax.plot(t, d, "o", mfc="none", mec="red", label=f"min {d:.3g} m (obstacle {j})")
    ax.axhline(tr.geometry.r_m, color="0.4", ls="-", lw=0.6)
    ax.axhline(radius, color="red", ls="--", lw=0.8, label=f"radius {radius:g} m")
    ax.set_yscale("log")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("distance to obstacle (m)")
    ax.set_title(f"{tr.scenario.name}: distance to every obstacle")
    ax.legend(fontsize=7, loc="best", ncol=2)
    return fig
