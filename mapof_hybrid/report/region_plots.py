"""The figure of a region map: leaves on the start plane, safe ones shaded by clearance.

matplotlib only, imported inside the function; returns the Figure, never ``show()``.

References
----------
Archila, Vande Wouwer, Schiffer, Section V (mu = 5 cm), Section V-B (Scenario 2).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from ..safety.region import Label, RegionMap

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["LABEL_COLOURS", "plot_region_map"]

#: Face colours of the labels that are not shaded by clearance.
LABEL_COLOURS = {Label.UNSAFE: "tab:red", Label.MIXED: "tab:orange", Label.UNKNOWN: "0.75"}


def plot_region_map(rmap: RegionMap, ax: Axes | None = None, title: str | None = None
                    ) -> Figure:
    """Leaves of ``rmap`` on the (x, y) start plane.

    Safe leaves are shaded by their certified clearance lower bound (greens, colour
    bar in m); unsafe leaves red, mixed orange, unknown grey. Every concrete violating
    start of a leaf is a black cross, the counterexample a circled cross. Leaves that
    differ only in velocity are drawn over each other (the projection on positions).
    """
    import matplotlib.pyplot as plt
    from matplotlib import cm, colors
    from matplotlib.patches import Patch, Rectangle

    if ax is None:
        fig, ax = plt.subplots(figsize=(6.5, 6.0))
    else:
        fig = ax.figure  # type: ignore[assignment]
    safe = [lf.clearance_lower_bound for lf in rmap.leaves
            if lf.label is Label.SAFE and lf.clearance_lower_bound is not None]
    vmin = min(safe, default=rmap.radius)
    vmax = max(safe, default=rmap.radius + 1.0)
    norm = colors.Normalize(vmin=vmin, vmax=vmax if vmax > vmin else vmin + 1e-3)
    cmap = plt.get_cmap("Greens")
    (X0, Y0, _, _), (X1, Y1, _, _) = rmap.region
    ex = max(X1 - X0, Y1 - Y0, 1e-9) * 1e-3  # draw zero-width leaves as thin strips
    for lf in rmap.leaves:
        (x0, y0, _, _), (x1, y1, _, _) = lf.lo, lf.hi
        fc: Any
        if lf.label is Label.SAFE and lf.clearance_lower_bound is not None:
            fc = cmap(0.25 + 0.75 * norm(lf.clearance_lower_bound))
        else:
            fc = LABEL_COLOURS.get(lf.label, "0.75")
        ax.add_patch(Rectangle((x0, y0), max(x1 - x0, ex), max(y1 - y0, ex), fc=fc,
                               ec="k", lw=0.15))
        if lf.witness_unsafe is not None:
            ax.plot(lf.witness_unsafe[0], lf.witness_unsafe[1], "x", color="k", ms=3, mew=0.8)
    ce = rmap.counterexample
    if ce is not None:
        ax.plot(*ce.start, "o", mfc="none", mec="k", ms=10, mew=1.4)
    ax.set_xlim(X0 - ex, X1 + ex)
    ax.set_ylim(Y0 - ex, Y1 + ex)
    fr = rmap.area_fractions
    handles: list[Any] = [Patch(fc=cmap(0.8), ec="k", label=f"safe {fr['safe']:.1%}")]
    handles += [Patch(fc=c, ec="k", label=f"{lab.value} {fr[lab.value]:.1%}")
                for lab, c in LABEL_COLOURS.items()]
    if ce is not None:
        handles.append(plt.Line2D([], [], ls="", marker="o", mfc="none", mec="k",
                                  label="counterexample"))
    ax.legend(handles=handles, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.09),
              ncol=3, frameon=False)
    if safe:
        sm = cm.ScalarMappable(norm=norm, cmap=cmap)
        fig.colorbar(sm, ax=ax, label="certified clearance of safe leaves (m)", shrink=0.8)
    lb = rmap.clearance_lower_bound
    ax.set_title(title or (f"{rmap.verdict}: {rmap.boxes} boxes, method {rmap.method}, "
                           f"rules {rmap.rules}, bound {'-' if lb is None else f'{lb:.3f} m'}"),
                 fontsize=9)
    ax.set_xlabel("start x (m)")
    ax.set_ylabel("start y (m)")
    ax.set_aspect("equal", adjustable="box")
    return fig
