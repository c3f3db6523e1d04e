"""The safety section of the report (mapof_hybrid.report.safety)."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

from mapof_hybrid import paper  # noqa: E402
from mapof_hybrid.report.safety import plot_certificate, plot_clearance, safety_section  # noqa: E402
from mapof_hybrid.safety.certify import certify_start_set  # noqa: E402
from mapof_hybrid.safety.limits import safety_limits  # noqa: E402
from mapof_hybrid.sim.clearance import trajectory_clearance  # noqa: E402
from mapof_hybrid.sim.exact import simulate  # noqa: E402


def test_quick_safety_section():
    text, data = safety_section(paper.GAINS, paper.GEOMETRY, paper.DWELL, quick=True)
    assert data["limits"] == safety_limits(paper.GAINS, paper.GEOMETRY, 0.05).as_dict()
    assert data["certificate"]["verdict"] == "proved"
    assert "**proved**" in text and "head-on" in text


def test_figures():
    tr = simulate(paper.SCENARIO_2.with_start((-5.0, 0.0)), paper.GAINS, paper.GEOMETRY,
                  paper.DWELL)
    fig = plot_clearance(tr)
    ax = fig.axes[1]
    c = trajectory_clearance(tr)
    assert min(min(line.get_ydata()) for line in ax.get_lines()[:3]) >= c.distance - 1e-12
    plt.close(fig)
    cert = certify_start_set(paper.SCENARIO_1, paper.GAINS, paper.GEOMETRY, paper.DWELL,
                             (-5.005, -4.995, 1.995, 2.005))
    fig = plot_certificate(cert, paper.SCENARIO_1, paper.GAINS)
    assert "proved" in fig.axes[0].get_title()
    plt.close(fig)
