"""The figure of a design search: every screened design, the certified ones and the front.

matplotlib only, imported inside the function; returns the Figure, never ``show()``.
Input: the ``search_summary.json`` that ``mapof-hybrid design`` writes (its
``screened`` records, ``certified``, ``front`` and ``references``).

References
----------
Archila, Vande Wouwer, Schiffer, Section V-B (Scenario 2, mu = 5 cm).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from ..errors import MapofError

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

__all__ = ["plot_design_front"]


def plot_design_front(summary: Mapping[str, Any], radius: float = 0.05) -> Figure:
    """Median time to target against the smallest sampled clearance of every screened
    design (grey: passed the screening, crosses: rejected), the designs whose reach-avoid
    is proved (green; stars: the front, also at their certified clearance, a triangle
    joined to the star) and the three references named.

    Raises
    ------
    MapofError
        ``summary`` has no ``screened`` list of records with ``median`` and
        ``min_clearance``.
    """
    import matplotlib.pyplot as plt

    screened = summary.get("screened")
    if not isinstance(screened, list) or not screened:
        raise MapofError("a design summary needs a non-empty 'screened' list "
                         "(search_summary.json of mapof-hybrid design)")
    try:
        rows = [(s["key"], s["median"], s["min_clearance"], bool(s["passed"]))
                for s in screened]
    except (KeyError, TypeError):
        raise MapofError("each screened record needs 'key', 'median', 'min_clearance' "
                         "and 'passed'") from None
    certified = summary.get("certified") or {}
    front = set(summary.get("front") or ())
    refs = {v: k for k, v in (summary.get("references") or {}).items()}
    fig, ax = plt.subplots(figsize=(7.0, 4.8))
    for key, med, clear, ok in rows:
        if med is None:
            continue
        proved = key in certified and (certified[key].get("safety") or {}).get(
            "verdict") == "proved"
        if key in front:
            ax.plot(med, clear, "*", ms=14, color="tab:green", zorder=4)
            cl = certified[key]["safety"]["clearance_lower_bound"]
            ax.plot([med, med], [cl, clear], ":", color="tab:green", zorder=3)
            ax.plot(med, cl, "^", ms=8, color="tab:green", zorder=4)
        elif proved:
            ax.plot(med, clear, "o", ms=7, color="tab:green", zorder=3)
        elif ok:
            ax.plot(med, clear, "o", ms=4, color="0.6", zorder=2)
        else:
            ax.plot(med, clear, "x", ms=4, color="0.75", zorder=1)
        if key in refs:
            ax.annotate(refs[key], (med, clear), textcoords="offset points",
                        xytext=(6, 4), fontsize=8)
    ax.axhline(radius, color="tab:red", lw=0.8, ls="--")
    ax.set_xlabel("median time to target over the sample (s)")
    ax.set_ylabel("clearance (m): smallest sampled; triangle: certified")
    ax.set_title("design search: grey passed the screening, x rejected, green proved, "
                 "stars the front", fontsize=9)
    fig.tight_layout()
    return fig
