"""Safety section of the report and its figures (closed-form limits, certification).

References
----------
Archila, Vande Wouwer, Schiffer, Section V (mu = 5 cm).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from ..model import paper
from ..model.params import DwellTimes, Gains, Geometry, Scenario
from .markdown import md_table

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ..safety.certify import SafetyCertificate
    from ..sim.trajectory import HybridTrajectory

__all__ = ["plot_certificate", "plot_clearance", "safety_section"]

#: Half-width of the start box around Scenario 1's start certified by ``reproduce``
#: (quick, full), m.
BOX_HALF_WIDTH = {True: 0.01, False: 0.05}

#: Budget of sub-boxes (quick, full): beyond it the verdict is honestly "unknown".
MAX_BOXES = {True: 64, False: 600}


def safety_section(
    gains: Gains,
    geometry: Geometry,
    dwell: DwellTimes,
    *,
    scenario: Scenario | None = None,
    quick: bool = False,
    progress: Callable[[str], None] | None = None,
    figures: dict[str, Any] | None = None,
    workers: int = 1,
) -> tuple[str, dict[str, Any]]:
    """Markdown and data of the safety section: limits, a start-box certificate, and the
    region maps of Scenario 2 (:func:`mapof_hybrid.report.safety_region.region_maps`, on
    ``workers`` processes; their figures are added to ``figures`` when it is given)."""
    from ..safety.certify import certify_start_set
    from ..safety.limits import safety_limits

    say = progress or (lambda _: None)
    say("safety: closed-form limits of the mode-4 passage")
    R = paper.MU_MIN
    lim = safety_limits(gains, geometry, R)
    sc = paper.SCENARIO_1 if scenario is None else scenario
    hw = BOX_HALF_WIDTH[quick]
    x, y = sc.start
    box = (x - hw, x + hw, y - hw, y + hw)
    say(f"safety: certifying the start box +-{hw:g} m around {sc.name}'s start")
    cert = certify_start_set(sc, gains, geometry, dwell, box, radius=R,
                             max_boxes=MAX_BOXES[quick])
    lb = cert.clearance_lower_bound
    text = [
        "## Safety: collision avoidance (docs/safety.md)",
        "",
        f"Closed-form limits of the mode-4 passage for clearance R = {R:g} m "
        "(`mapof-hybrid safety limits`):",
        "",
        md_table(["quantity", "value"], [
            ("critical radial entry speed for R (m/s)", lim.critical_entry_speed),
            ("stable-manifold speed, clearance 0 (m/s)", lim.stable_manifold_speed),
            ("mode-1 peak speed / distance to target (1/s)", lim.mode1_peak_speed_ratio),
            ("largest safe head-on start distance (m)", lim.head_on_safe_distance),
        ]),
        "",
        f"Certification of every start in [{box[0]:g}, {box[1]:g}] x [{box[2]:g}, {box[3]:g}] "
        f"(at rest) of {sc.name} (`mapof-hybrid safety certify`): **{cert.verdict}**, "
        f"{cert.boxes} sub-boxes, clearance lower bound "
        f"{'-' if lb is None else f'{lb:.4f} m'} (smallest exact clearance of the "
        f"simulated starts {cert.sampled_min:.4f} m), claim "
        f"{'over every whole run' if math.isinf(cert.t_claim) else f'up to {cert.t_claim:g} s'}.",
    ]
    data = {"limits": lim.as_dict(), "radius": R, "start_box": list(box),
            "certificate": cert.as_dict()}
    from .safety_region import region_maps

    rtext, rdata, rfigs = region_maps(gains, geometry, dwell, quick=quick,
                                      figures=figures is not None, progress=say,
                                      workers=workers)
    text += ["", rtext]
    data["region_maps"] = rdata
    if figures is not None:
        figures.update(rfigs)
    return "\n".join(text), data


def plot_clearance(tr: HybridTrajectory, axes: Any = None, radius: float = paper.MU_MIN
                   ) -> Figure:
    """A run with its security disks (left) and its distance to each obstacle (right).

    The exact minimum (:func:`mapof_hybrid.sim.clearance.trajectory_clearance`) is marked
    on both panels.
    """
    import matplotlib.pyplot as plt

    from ..sim.clearance import trajectory_clearance
    from .plotting import plot_trajectories

    if axes is None:
        fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    else:
        fig = axes[0].figure
    a1, a2 = axes
    plot_trajectories(tr, a1)
    c = trajectory_clearance(tr)
    ts = np.linspace(0.0, tr.t_end, 2000)
    xi, _ = tr.state(ts)
    for j, z in enumerate(tr.scenario.zetas):
        a2.plot(ts, np.hypot(*(xi - z).T), lw=1.2, label=f"obstacle {j}")
    if c.obstacle >= 0:
        p, _ = tr.state(c.time)
        a1.plot(*p[0], "r.", ms=10, label=f"closest approach {c.distance:.3f} m")
        a2.plot(c.time, c.distance, "r.", ms=10)
        a1.legend(fontsize=7, loc="best")
    a2.axhline(tr.geometry.r_m, color="0.4", ls="-", lw=0.8, label="$r_m$")
    a2.axhline(radius, color="r", ls=":", lw=1.0, label=f"collision radius {radius:g} m")
    a2.set_yscale("log")
    a2.set_xlabel("t (s)")
    a2.set_ylabel("distance to obstacle (m)")
    a2.legend(fontsize=7, loc="best")
    fig.tight_layout()
    return fig


def plot_certificate(cert: SafetyCertificate, scenario: Scenario, gains: Gains,
                     ax: Axes | None = None) -> Figure:
    """The sub-boxes of a certificate on the start plane, coloured by status."""
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    if ax is None:
        fig, ax = plt.subplots(figsize=(6, 5))
    else:
        fig = ax.figure  # type: ignore[assignment]
    colours = {"proved": "tab:green", "proved_until": "tab:olive", "unknown": "0.7",
               "violated": "tab:red"}
    for b in cert.leaves:
        (x0, y0, _, _), (x1, y1, _, _) = b.box.lo, b.box.hi
        ax.add_patch(Rectangle((x0, y0), max(x1 - x0, 1e-9), max(y1 - y0, 1e-9),
                               fc=colours[b.status], ec="k", lw=0.3, alpha=0.8))
    if cert.counterexample is not None:
        ax.plot(*cert.counterexample.start, "kx", ms=9, label="counterexample")
        ax.legend(fontsize=7)
    ax.autoscale_view()
    for s, c in colours.items():
        ax.plot([], [], "s", color=c, label=s)
    ax.legend(fontsize=7, loc="best")
    lb = cert.clearance_lower_bound
    until = "" if math.isinf(cert.t_claim) or cert.verdict != "proved_until" else (
        f" (up to {cert.t_claim:g} s)")
    ax.set_title(f"{scenario.name}: {cert.verdict}{until}, {cert.boxes} boxes, bound "
                 f"{'-' if lb is None else f'{lb:.3f} m'}", fontsize=9)
    ax.set_xlabel("start x (m)")
    ax.set_ylabel("start y (m)")
    ax.set_aspect("equal")
    fig.tight_layout()
    return fig
