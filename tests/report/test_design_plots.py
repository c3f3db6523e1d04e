"""report.design_plots: the design-search figure from a search summary."""

import pytest

from mapof_hybrid.errors import MapofError
from mapof_hybrid.report.design_plots import plot_design_front


def rec(k, med, cl, ok):
    return {"key": k, "median": med, "min_clearance": cl, "passed": ok}


def _summary():
    return {
        "screened": [rec("a", 14.8, 3.0, True), rec("b", 16.8, 3.0, True),
                     rec("c", 15.0, 2.0, True), rec("paper", 14.5, 0.036, False),
                     rec("d", None, 0.0, False)],
        "certified": {"a": {"safety": {"verdict": "proved", "clearance_lower_bound": 0.49}},
                      "b": {"safety": {"verdict": "proved", "clearance_lower_bound": 0.5}},
                      "c": {"safety": {"verdict": "unknown", "clearance_lower_bound": None}}},
        "front": ["a"],
        "references": {"paper": "paper", "prompt": "c"},
    }


def test_every_design_with_a_median_is_drawn_and_the_front_at_its_certified_clearance():
    fig = plot_design_front(_summary(), radius=0.05)
    ax = fig.axes[0]
    pts = {(round(x, 3), round(y, 3)) for ln in ax.lines for x, y in ln.get_xydata()}
    # the four designs with a median, the front's certified clearance, the radius line
    assert {(14.8, 3.0), (16.8, 3.0), (15.0, 2.0), (14.5, 0.036), (14.8, 0.49)} <= pts
    assert not any(x is None for x, _ in pts)
    assert {t.get_text() for t in ax.texts} == {"paper", "prompt"}
    assert any(ln.get_ydata()[0] == 0.05 for ln in ax.lines)  # the radius


@pytest.mark.parametrize("bad", [{}, {"screened": []}, {"screened": [{"key": "a"}]},
                                 {"screened": "x"}])
def test_a_summary_without_screened_records_is_a_named_error(bad):
    with pytest.raises(MapofError):
        plot_design_front(bad)
