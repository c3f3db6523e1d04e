"""The region maps of the report's safety section and the map figure."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402

from mapof_hybrid import paper  # noqa: E402
from mapof_hybrid.report.region_plots import plot_region_map  # noqa: E402
from mapof_hybrid.report.safety_region import QUICK_REGION, region_maps  # noqa: E402
from mapof_hybrid.safety.region import Label, RegionMap  # noqa: E402
from mapof_hybrid.sim.clearance import trajectory_clearance  # noqa: E402
from mapof_hybrid.sim.exact import simulate  # noqa: E402


def test_quick_region_maps_name_their_method_and_replay():
    text, data, figs = region_maps(paper.GAINS, paper.GEOMETRY, paper.DWELL, quick=True,
                                   figures=True)
    method = "set"
    assert data["method"] == method and f"leaf method **{method}**" in text
    assert set(data["maps"]) == {"corollary", "prompt"}
    assert data["region"] == {"lo": list(QUICK_REGION[0]), "hi": list(QUICK_REGION[1])}
    for rules, d in data["maps"].items():
        assert sum(d["area_fractions"].values()) == pytest.approx(1.0, abs=1e-12)
        assert d["verdict"] in ("proved", "proved_until", "violated", "unknown")
        if d["counterexample"] is not None:  # a violation must replay below the radius
            ce = d["counterexample"]
            sc = paper.SCENARIO_2.with_start(ce["start"])
            dist = trajectory_clearance(simulate(sc, paper.GAINS, paper.GEOMETRY, paper.DWELL,
                                                 rules=rules)).distance
            assert dist < 0.05 and dist == pytest.approx(d["sampled_min"], abs=1e-12)
    # the square around (-5, 2) holds violating starts under the paper's rules
    # (docs/safety.md: 39 % of the starts with y in [1.5, 2) violate)
    assert data["maps"]["corollary"]["verdict"] == "violated"
    assert set(figs) == {"region_map_corollary", "region_map_prompt"}
    for f in figs.values():
        plt.close(f)


def test_quick_region_maps_are_the_same_on_two_workers():
    # reproduce --workers 2: the boxes on a pool, the maps those of one process
    one = region_maps(paper.GAINS, paper.GEOMETRY, paper.DWELL, quick=True)[1]
    two = region_maps(paper.GAINS, paper.GEOMETRY, paper.DWELL, quick=True, workers=2)[1]
    assert two == one


def _leaf(lo, hi, label, lb=None, wu=None):
    from mapof_hybrid.safety.region import Leaf
    return Leaf(lo, hi, label, lb, None, float("inf"), wu, None)


def test_map_figure_colours_and_legend():
    lv = (_leaf((0, 0, 0, 0), (1, 1, 0, 0), Label.SAFE, 0.5),
          _leaf((1, 0, 0, 0), (2, 1, 0, 0), Label.SAFE, 2.0),
          _leaf((0, 1, 0, 0), (1, 2, 0, 0), Label.UNSAFE),
          _leaf((1, 1, 0, 0), (2, 2, 0, 0), Label.MIXED, wu=(1.5, 1.5, 0, 0, 0.01)))
    m = RegionMap("violated", lv, {"safe": 0.5, "unsafe": 0.25, "mixed": 0.25, "unknown": 0.0},
                  None, None, 4, 0.0, 0.05, "corollary", "fake",
                  ((0, 0, 0, 0), (2, 2, 0, 0)))
    fig = plot_region_map(m)
    ax = fig.axes[0]
    faces = [p.get_facecolor() for p in ax.patches]
    assert len(faces) == 4
    assert faces[0] != faces[1]  # shaded by clearance: the 2 m leaf is darker
    assert sum(faces[1][:3]) < sum(faces[0][:3])
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert texts == ["safe 50.0%", "unsafe 25.0%", "mixed 25.0%", "unknown 0.0%"]
    assert len(fig.axes) == 2  # the clearance colour bar
    plt.close(fig)


def test_long_region_maps_say_how_far_they_are():
    from mapof_hybrid.report.safety_region import _box_counter

    lines: list[str] = []
    adv = _box_counter(lines.append, "prompt", every=10)
    for n in (3, 4, 2, 1, 25, 1):  # 3, 7, 9, 10, 35, 36 tasks done
        adv(n)
    assert [ln.split(": ")[2].split()[0] for ln in lines] == ["10", "35"]
    assert all("region map under prompt" in ln for ln in lines)
