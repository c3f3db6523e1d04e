"""Region maps of Scenario 2's start region for the report's safety section.

The region of Section V-B (x in [-7, -3], y in [-7, 9] m at rest, Scenario 2's target
and obstacles: :func:`mapof_hybrid.safety.space.preset_space` ``"scenario2"``) mapped
by :func:`mapof_hybrid.safety.region.certify_region` under the paper's rules
(COROLLARY) and under the remedy PROMPT. The leaf method is the set-based one where it
is installed, else the exact tube, and the text says which. The quick form maps a
0.2 m square in the violating band (around (-5, 2)) with a small budget, so that
``reproduce --quick`` stays fast.

References
----------
Archila, Vande Wouwer, Schiffer, Section V-B (Scenario 2), Section V (mu = 5 cm).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ..model import paper
from ..model.params import DwellTimes, Gains, Geometry
from ..runtime import progress_lines
from .markdown import md_table

__all__ = ["MAX_BOXES", "QUICK_REGION", "region_maps"]

#: The quick form's region (x, y at rest), m: a 0.2 m square in the band where
#: starts at rest violate under the paper's rules (docs/safety.md).
QUICK_REGION = ((-5.1, 1.9, 0.0, 0.0), (-4.9, 2.1, 0.0, 0.0))

#: Budget of boxes by (method, quick). The full form stays a few minutes long on one
#: core; the finer maps of docs/safety.md come from ``safety certify --preset scenario2
#: --max-boxes 10000 --workers 2``.
MAX_BOXES = {("set", True): 32, ("set", False): 1000, ("tube", True): 6, ("tube", False): 200}

RULES = ("corollary", "prompt")


def region_maps(
    gains: Gains, geometry: Geometry, dwell: DwellTimes, *, quick: bool = False,
    figures: bool = False, progress: Callable[[str], None] | None = None, workers: int = 1,
) -> tuple[str, dict[str, Any], dict[str, Any]]:
    """Markdown, data and (with ``figures``) figures ``region_map_<rules>`` of the maps,
    their boxes on ``workers`` processes (the maps do not depend on it: the driver's
    order is a function of the boxes' results alone)."""
    from ..safety.region import certify_region
    from ..safety.space import preset_space

    say = progress or (lambda _: None)
    method = "set"
    sp = preset_space("scenario2")
    sc = sp.decode([0.5] * sp.dim, name="scenario2")
    if quick:
        lo, hi = QUICK_REGION
    else:
        lo = (sp.start.x[0], sp.start.y[0], 0.0, 0.0)
        hi = (sp.start.x[1], sp.start.y[1], 0.0, 0.0)
    budget = MAX_BOXES[(method, quick)]
    rows: list[tuple[Any, ...]] = []
    maps: dict[str, Any] = {}
    figs: dict[str, Any] = {}
    data = {"method": method, "region": {"lo": list(lo), "hi": list(hi)},
            "max_boxes": budget, "maps": maps}
    for rules in RULES:
        say(f"safety: region map under {rules} ({method} method, at most {budget} boxes)")
        m = certify_region(sc, gains, geometry, dwell, lo, hi, rules=rules,
                           radius=paper.MU_MIN, method=method, max_boxes=budget,
                           samples=_samples(rules, quick), executor={"workers": workers},
                           progress=_box_counter(say, rules) if progress else None)
        fr = m.area_fractions
        ce = m.counterexample
        rows.append((rules, m.verdict, m.boxes, f"{fr['safe']:.1%}", f"{fr['unsafe']:.1%}",
                     f"{fr['mixed']:.1%}", f"{fr['unknown']:.1%}",
                     "-" if ce is None else f"({ce.start[0]:.4f}, {ce.start[1]:.4f}): "
                     f"{m.sampled_min:.3g} m"))
        d = m.as_dict()
        d.pop("leaves")
        d["leaves"] = len(m.leaves)
        maps[rules] = d
        fig = _figure(m, rules, method) if figures else None
        if fig is not None:
            figs[f"region_map_{rules}"] = fig
    what = ("a 0.2 m square of starts at rest around (-5, 2) (quick form)" if quick else
            "Section V-B's start region x in [-7, -3], y in [-7, 9] m at rest")
    text = "\n".join([
        f"Region maps (`mapof-hybrid safety certify --preset scenario2`, docs/safety.md "
        f"'Region maps') of {what}, leaf method **{method}**"
        + f", at most {budget} boxes, radius {paper.MU_MIN:g} m:",
        "",
        md_table(["rules", "verdict", "boxes", "safe", "unsafe", "mixed", "unknown",
                  "worst violating start: clearance"], rows),
    ])
    return text, data, figs


def _box_counter(say: Callable[[str], None], rules: str,
                 every: int = 256) -> Callable[[int], None]:
    """A ``certify_region`` progress callback that says a line every ``every`` boxes
    (the full maps take minutes each)."""
    return progress_lines(say, lambda n: f"safety: region map under {rules}: {n} tasks "
                          "done (boxes, then the samples of the leaves not proved safe)",
                          every)


def _samples(rules: str, quick: bool) -> int:
    """Random exact runs per undecided leaf besides its centre and corners (every rule
    set runs on the batch kernel)."""
    return 2 if quick else 4


def _figure(m: Any, rules: str, method: str) -> Any:
    try:
        import matplotlib  # noqa: F401
    except ImportError:  # pragma: no cover - matplotlib is a dependency
        return None
    from .region_plots import plot_region_map

    fig = plot_region_map(m, title=f"Scenario 2 start region, rules {rules}: {m.verdict} "
                          f"({method} method, {m.boxes} boxes)")
    fig.set_label(f"Region map of Scenario 2's starts under {rules} ({method} method)")
    return fig
