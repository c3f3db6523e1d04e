"""Figure of the narrative study (:mod:`mapof_hybrid.studies.narrative`).

Left: ``t_zone1`` (first return to zone 1 after avoidance) against the distance of the
virtual goals from the obstacle's centre, one panel per cone choice of Eq. (10), one
line per convention (rotation, goal direction, goal side), with the printed 1.71 s and
the +-0.02 s band of the match test. A goal ``d`` m from the security circle is ``r_m + d``
m from the centre, so both goal references share this axis (the same point is the
same run). Runs that enter the security disk are drawn with crosses. Right: the
trajectories of the matching cases (one per distinct run), or of the closest ones
when none matches. matplotlib only, imported inside; never ``show()``.

References
----------
Archila, Vande Wouwer, Schiffer, Section V-A, Fig. 4-5.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ..model import paper
from ..sim.exact import simulate
from ..studies.narrative import NarrativeCase, NarrativeStudy, run_key

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

__all__ = ["plot_narrative_study"]

_STYLE = {("column", "zone"): "-", ("column", "index"): ":", ("row", "zone"): "--",
          ("row", "index"): "-."}


def _distinct(cases: tuple[NarrativeCase, ...], n: int) -> list[NarrativeCase]:
    seen: set[tuple[Any, ...]] = set()
    out = []
    for c in cases:
        key = run_key(c)
        if key not in seen:
            seen.add(key)
            out.append(c)
    return out[:n]


def plot_narrative_study(study: NarrativeStudy, *, max_trajectories: int = 6) -> Figure:
    """The study's figure (module docstring); returns the Figure."""
    import matplotlib.pyplot as plt

    geo = study.geometry
    nar = paper.SCENARIO_1_NARRATIVE
    cones = ("tangent", "pc_printed", "p12_printed")
    fig = plt.figure(figsize=(15, 8.5))
    gs = fig.add_gridspec(3, 2, width_ratios=[1.0, 1.15])
    axes = [fig.add_subplot(gs[i, 0]) for i in range(3)]
    for ax, cone in zip(axes, cones, strict=True):
        fams: dict[tuple[str, str, str], list[NarrativeCase]] = {}
        for c in study.cases:
            p = c.partition
            if p.cone == cone and p.angle == "atan2":  # arctan == atan2 in Scenario 1
                fams.setdefault((p.rotation, p.goal_direction, p.goal_side), []).append(c)
        for (rot, gdir, side), cs in sorted(fams.items()):
            pts = sorted(((c.partition.goal_radius(geo), c) for c in cs), key=lambda q: q[0])
            rho = np.array([r for r, _ in pts])
            t = np.array([np.nan if c.t_zone1 is None else c.t_zone1 for _, c in pts])
            bad = np.array([c.enters_security_disk for _, c in pts])
            _, uniq = np.unique(rho, return_index=True)
            line, = ax.plot(rho[uniq], t[uniq], _STYLE[(rot, side)],
                            lw=1.2 if gdir == "p12" else 2.4, alpha=0.85,
                            label=f"{rot}, goals {gdir}/{side}")
            ax.plot(rho[uniq][bad[uniq]], t[uniq][bad[uniq]], "x", color=line.get_color())
        ax.axhline(nar["t_zone1"], color="k", lw=1)
        ax.axhspan(nar["t_zone1"] - 0.02, nar["t_zone1"] + 0.02, color="k", alpha=0.1)
        for rho0, txt in ((paper.GEOMETRY.goal_offset, "4.5 m from centre"),
                          (geo.r_m + paper.GEOMETRY.goal_offset, "4.5 m from circle")):
            ax.axvline(rho0, color="grey", lw=0.8, ls=":")
            ax.text(rho0, 0.02, txt, rotation=90, transform=ax.get_xaxis_transform(),
                    fontsize=7, color="grey", ha="right", va="bottom")
        ax.set_ylim(0, 5)
        ax.set_ylabel("t_zone1 [s]")
        ax.set_title(f"cone: {cone} (x: enters the security disk)", fontsize=9)
    axes[-1].set_xlabel("distance of the virtual goals from the obstacle's centre [m]")
    axes[0].legend(fontsize=7, ncol=2, loc="upper right")
    _trajectories(fig.add_subplot(gs[:, 1]), study, max_trajectories)
    fig.tight_layout()
    return fig


def _trajectories(ax: Any, study: NarrativeStudy, n: int) -> None:
    import matplotlib.patches as mpatches

    sc = paper.SCENARIO_1
    geo = study.geometry
    pick = _distinct(study.matching, n)
    what = "matching cases"
    if not pick:
        pick, what = _distinct(study.closest(5 * n), n), "closest cases (none matches)"
    zeta = sc.zetas[0]
    for r, ls in ((geo.r_m, "-"), (geo.r_d, "--")):
        ax.add_patch(mpatches.Circle(tuple(zeta), r, fill=False, ls=ls, color="grey"))
    for c in pick:
        tr = simulate(sc, study.gains, geo, study.dwell, reading=c.partition)
        ts = np.linspace(0.0, tr.t_end, 800)
        xi = tr.state(ts)[0]
        p = c.partition
        line, = ax.plot(xi[:, 0], xi[:, 1], lw=1.3,
                        label=f"{p.cone}/{p.rotation}/{p.goal_side}, goals "
                              f"{p.goal_radius(geo):g} m: {c.t_avoid:.3f}/"
                              f"{c.t_zone1 if c.t_zone1 is None else round(c.t_zone1, 3)}/"
                              f"{c.t_attract if c.t_attract is None else round(c.t_attract, 3)}"
                              f" s")
        for t in (c.t_avoid, c.t_zone1, c.t_attract):
            if t is not None:
                x = tr.state(np.array([t]))[0][0]
                ax.plot(*x, "o", ms=4, color=line.get_color())
    ax.plot(*sc.eta, "k*", ms=10)
    ax.plot(*sc.start, "ks", ms=6)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"Scenario 1, {what}; dots at t_avoid, t_zone1, t_attract "
                 f"(printed 0.33/1.71/1.93 s)", fontsize=9)
    ax.legend(fontsize=7, loc="lower left")
