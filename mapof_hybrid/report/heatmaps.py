"""Heat maps of a gain sweep (:class:`mapof_hybrid.studies.sweep.SweepResult`).

One panel per quantity over the grid of (at most) two swept gains: the certified
``T_D2`` bracket ``[lower bound, certified]`` (Eq. 37 is beside it in the records), the
worst clearance found (falsify) or the nominal clearance, the time to target of the
nominal run, and the number of runs with a failing prediction (validate). matplotlib is
imported when drawn; nothing is shown or written here.

References: Archila, Vande Wouwer, Schiffer, Eq. (37), Corollary 1, Section V.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import ParameterError

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

__all__ = ["plot_sweep_heatmaps", "sweep_panels"]

_LABEL = {"k_eta": r"$k_\eta$", "k_zeta": r"$k_\zeta$", "k_d": "$k_d$", "k_g": "$k_g$"}


def _fmt(v: float) -> str:
    return f"{v:.3g}" if np.isfinite(v) else ("none" if v == np.inf else "-")


def sweep_panels(sweep: Any) -> list[tuple[str, Any, Any]]:
    """``(title, values, cell texts)`` per panel, each 2-D ``(rows, columns)``.

    Raises
    ------
    ParameterError
        More than two swept gains with more than one value.
    """
    names = [n for n, v in sweep.axes.items() if len(v) > 1] or list(sweep.axes)[:1]
    if len(names) > 2:
        raise ParameterError(f"heat maps need at most two gains with several values; this "
                             f"sweep varies {names}")

    def grid(path: str) -> Any:
        Z = sweep.field(path).reshape([len(v) for v in sweep.axes.values()])
        keep = [i for i, n in enumerate(sweep.axes) if n in names]
        Z = Z.squeeze(axis=tuple(i for i in range(Z.ndim) if i not in keep))
        return Z.reshape(1, -1) if Z.ndim == 1 else Z

    panels: list[tuple[str, Any, Any]] = []
    if "certify" in sweep.what:
        hi, lo = grid("certify.T_D2"), grid("certify.T_D2_lower")
        seg = sweep.points[0]["certify"]["segments"]
        txt = np.vectorize(lambda a, b: f"[{_fmt(a)}, {_fmt(b)}]" if np.isfinite(a)
                           else _fmt(b))(lo, hi)
        panels.append((f"certified T_D2 (s), LMI {seg} segments; text [lower, certified]",
                       hi, txt))
    if "falsify" in sweep.what:
        Z = grid("falsify.worst_clearance")
        n = sweep.points[0]["falsify"]["samples"]
        panels.append((f"worst clearance found (m), {n} random starts", Z,
                       np.vectorize(_fmt)(Z)))
    else:
        Z = grid("nominal.min_clearance")
        panels.append(("clearance of the nominal run (m)", Z, np.vectorize(_fmt)(Z)))
    Z = grid("nominal.time_to_target")
    panels.append(("time to target, nominal run (s; - not reached)", Z, np.vectorize(_fmt)(Z)))
    if "validate" in sweep.what:
        Z = grid("validate.violating_runs")
        n = sweep.points[0]["validate"]["runs"]
        panels.append((f"runs with a failing prediction (of {n})", Z, np.vectorize(_fmt)(Z)))
    return panels


def plot_sweep_heatmaps(sweep: Any) -> Figure:
    """One heat map per :func:`sweep_panels` panel; blank cells: no finite value."""
    import matplotlib.pyplot as plt

    panels = sweep_panels(sweep)
    names = [n for n, v in sweep.axes.items() if len(v) > 1] or list(sweep.axes)[:1]
    rows = names[0] if len(names) == 2 else None
    cols = names[-1]
    fig, axes = plt.subplots(1, len(panels), figsize=(4.4 * len(panels), 3.8), squeeze=False)
    for ax, (title, Z, txt) in zip(axes[0], panels, strict=True):
        im = ax.imshow(np.where(np.isfinite(Z), Z, np.nan), origin="lower", aspect="auto",
                       cmap="viridis")
        for i in range(Z.shape[0]):
            for j in range(Z.shape[1]):
                ax.text(j, i, txt[i, j], ha="center", va="center", fontsize=6,
                        color="w" if np.isfinite(Z[i, j]) else "k")
        fig.colorbar(im, ax=ax)
        ax.set_xticks(range(Z.shape[1]), [f"{v:.3g}" for v in sweep.axes[cols]])
        ax.set_xlabel(_LABEL.get(cols, cols))
        if rows is not None:
            ax.set_yticks(range(Z.shape[0]), [f"{v:.3g}" for v in sweep.axes[rows]])
            ax.set_ylabel(_LABEL.get(rows, rows))
        else:
            ax.set_yticks([])
        ax.set_title(title, fontsize=7)
    g0 = sweep.points[0]["gains"]
    fixed = ", ".join(f"{n} = {g0[n]:g}" for n in ("k_eta", "k_zeta", "k_d", "k_g")
                      if n not in names)
    fig.suptitle(f"gain sweep ({fixed})", fontsize=8)
    fig.set_label("gain sweep heat maps")
    fig.tight_layout()
    return fig
