"""Figures (mapof_hybrid.report.plotting) on the Agg backend: what is drawn, not how it looks."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from mapof_hybrid import paper  # noqa: E402
from mapof_hybrid.report.plotting import plot_force_map, plot_modes, plot_trajectories  # noqa: E402
from mapof_hybrid.sim.scenarios import run_scenario1, run_scenario2  # noqa: E402


@pytest.fixture(scope="module")
def s1():
    return run_scenario1()


def test_trajectory_figure_has_circles_goals_and_switch_markers(s1):
    fig = plot_trajectories(s1)
    ax = fig.axes[0]
    radii = sorted(p.get_radius() for p in ax.patches)
    assert radii == [paper.GEOMETRY.r_m, paper.GEOMETRY.r_d]
    markers = [ln for ln in ax.lines if ln.get_marker() == "p" and len(ln.get_xdata())]
    assert len(markers) == s1.switches
    path = [ln for ln in ax.lines if len(ln.get_xdata()) > 100][0]
    assert np.allclose([path.get_xdata()[0], path.get_ydata()[0]], paper.SCENARIO_1.start)
    plt.close(fig)


def test_trajectory_figure_on_given_axes_and_highlight():
    runs = run_scenario2(starts=paper.SCENARIO_2_STARTS[:2])
    fig0, ax = plt.subplots()
    fig = plot_trajectories(runs, ax, highlight=1)
    assert fig is fig0
    styles = [ln.get_linestyle() for ln in ax.lines if len(ln.get_xdata()) > 100]
    assert styles == ["-", ":"]
    assert len(ax.patches) == 2 * len(paper.SCENARIO_2.obstacles)
    plt.close(fig)


def test_mode_figure_steps_through_the_modes(s1):
    fig = plot_modes(s1)
    mode_line = fig.axes[0].lines[0]
    ys = set(np.asarray(mode_line.get_ydata()).astype(int).tolist())
    assert ys == {int(m) for m in s1.modes_visited}
    plt.close(fig)


@pytest.mark.parametrize("reading", ["corrected", "literal"])
def test_force_map_colours_the_zones(reading):
    fig = plot_force_map((6.0, 0.0), (18.0, -1.0), paper.GEOMETRY, reading, n=81)
    mesh = fig.axes[0].collections[0]
    vals = set(np.unique(np.asarray(mesh.get_array())).astype(int).tolist())
    assert vals == ({1, 2, 3, 4} if reading == "corrected" else {1, 4})
    plt.close(fig)
