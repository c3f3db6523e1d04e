"""Figures of Section V: trajectories (Fig. 4, 6), modes over time (Fig. 5, 7), force map (Fig. 3).

matplotlib only, imported inside the functions. Every function takes results and an
optional ``ax`` and returns the Figure; none calls ``show()``.

References
----------
Archila, Vande Wouwer, Schiffer, Fig. 3-7, Section V.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ..model.geometry import Reading, virtual_goals, zones
from ..model.params import Geometry
from ..sim.exact import HybridTrajectory

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["plot_force_map", "plot_modes", "plot_trajectories"]

#: One colour per mode / zone 1..4 (attraction, avoid 1, avoid 2, repulsion).
MODE_COLOURS = {1: "#4c72b0", 2: "#55a868", 3: "#dd8452", 4: "#c44e52"}


def _axes(ax: Axes | None, figsize: tuple[float, float] = (7.0, 4.5)) -> tuple[Figure, Axes]:
    import matplotlib.pyplot as plt

    if ax is None:
        fig, ax = plt.subplots(figsize=figsize)
        return fig, ax
    return ax.figure, ax  # type: ignore[return-value]


def plot_trajectories(
    runs: HybridTrajectory | Sequence[HybridTrajectory],
    ax: Axes | None = None,
    *,
    highlight: int | None = None,
) -> Figure:
    """Trajectories with obstacles, ``r_m``/``r_d`` circles, virtual goals and switches.

    The paper's Fig. 4 (one run) and Fig. 6 (several). Switches are pentagons coloured
    by the mode entered; ``highlight`` draws that run dotted, as Fig. 6/7 do.
    """
    trs = [runs] if isinstance(runs, HybridTrajectory) else list(runs)
    fig, ax = _axes(ax)
    first = trs[0]
    geo, sc = first.geometry, first.scenario
    for j, z in enumerate(sc.zetas):
        for r, ls in ((geo.r_m, "-"), (geo.r_d, "--")):
            ax.add_patch(_circle(z, r, ls))
        ax.plot(*z, "kx", ms=8)
        ax.annotate(f"obstacle {j}", z, textcoords="offset points", xytext=(4, 4), fontsize=7)
        g1, g2 = virtual_goals(z, sc.eta, geo, first.reading)
        ax.plot([g1[0], g2[0]], [g1[1], g2[1]], "k^", ms=5, mfc="none",
                label="virtual goals $g_1^*, g_2^*$" if j == 0 else None)
    ax.plot(*sc.eta, "k*", ms=12, label="target $\\eta$")
    for i, tr in enumerate(trs):
        _, xi = tr.sample(0.01)
        style = ":" if highlight == i else "-"
        ax.plot(xi[:, 0], xi[:, 1], style, color="0.2", lw=1.2)
        ax.plot(*tr.scenario.xi0, "ko", ms=4)
        if tr.events:
            pts = tr.state(np.array([e.t for e in tr.events]))[0]
            for e, p in zip(tr.events, pts, strict=True):
                ax.plot(*p, "p", ms=8, color=MODE_COLOURS[int(e.to_mode)], mec="k", mew=0.5)
    for m, c in MODE_COLOURS.items():
        ax.plot([], [], "p", color=c, mec="k", mew=0.5, label=f"switch to mode {m}")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"{first.scenario.name.split(' start')[0]}: {first.reading.value} reading, "
                 f"{first.rules.value} rules")
    ax.legend(fontsize=7, loc="best")
    return fig


def _circle(c: Any, r: float, ls: str) -> Any:
    from matplotlib.patches import Circle

    return Circle(tuple(c), r, fill=False, ls=ls, lw=0.8, color="0.4")


def plot_modes(tr: HybridTrajectory, ax: Axes | None = None) -> Figure:
    """Applied mode ``sigma(t)`` (steps) and zone ``sigma_s(t)`` (thin line): Fig. 5/7."""
    fig, ax = _axes(ax, (7.0, 2.8))
    iv = tr.mode_intervals()
    ts = [a for _, a, _ in iv] + [tr.t_end]
    ms = [int(m) for m, _, _ in iv]
    ax.step(ts, ms + [ms[-1]], where="post", color="k", lw=1.5, label="mode $\\sigma$")
    zt = [t for t, _, _ in tr.zone_changes] + [tr.t_end]
    zz = [int(z) for _, z, _ in tr.zone_changes]
    ax.step(zt, zz + [zz[-1]], where="post", color="tab:orange", lw=0.8, ls="--",
            label="zone $\\sigma_s$")
    for e in tr.events:
        ax.axvline(e.t, color="0.85", lw=0.6, zorder=0)
    ax.set_yticks([1, 2, 3, 4])
    ax.set_ylim(0.5, 4.5)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("subsystem")
    ax.set_title(f"{tr.scenario.name}: {tr.switches} switches ({tr.reading.value}, "
                 f"{tr.rules.value})")
    ax.legend(fontsize=7, loc="upper right")
    return fig


def plot_force_map(
    zeta: Sequence[float],
    eta: Sequence[float],
    geometry: Geometry,
    reading: Reading | str = Reading.CORRECTED,
    ax: Axes | None = None,
    *,
    n: int = 301,
    half_width: float | None = None,
) -> Figure:
    """Zones of Eq. (10) coloured on a grid around one obstacle (Fig. 3)."""
    from matplotlib.colors import ListedColormap

    fig, ax = _axes(ax, (6.0, 5.0))
    z, e = np.asarray(zeta, dtype=float), np.asarray(eta, dtype=float)
    w = 1.3 * geometry.r_d if half_width is None else half_width
    xs = np.linspace(z[0] - w, z[0] + w, n)
    ys = np.linspace(z[1] - w, z[1] + w, n)
    X, Y = np.meshgrid(xs, ys)
    Z = zones(np.column_stack([X.ravel(), Y.ravel()]), z, e, geometry, reading).reshape(X.shape)
    cmap = ListedColormap([MODE_COLOURS[k] for k in (1, 2, 3, 4)])
    ax.pcolormesh(X, Y, Z, cmap=cmap, vmin=0.5, vmax=4.5, shading="auto", alpha=0.6)
    for k in (1, 2, 3, 4):
        ax.plot([], [], "s", color=MODE_COLOURS[k], label=f"zone {k} ($F_{k}$)")
    for r, ls in ((geometry.r_m, "-"), (geometry.r_d, "--")):
        ax.add_patch(_circle(z, r, ls))
    g1, g2 = virtual_goals(z, e, geometry, reading)
    ax.plot(*g1, "k^", ms=6)
    ax.annotate("$g_1^*$", (g1[0], g1[1]), textcoords="offset points", xytext=(4, -10))
    ax.plot(*g2, "k^", ms=6)
    ax.annotate("$g_2^*$", (g2[0], g2[1]), textcoords="offset points", xytext=(4, 4))
    ax.plot(*z, "kx", ms=8)
    tip = z + 0.8 * w * (e - z) / np.hypot(*(e - z))
    ax.annotate("direction of $\\eta$", (z[0], z[1]), xytext=(tip[0], tip[1]),
                arrowprops={"arrowstyle": "<-"}, fontsize=7)
    ax.set_aspect("equal")
    ax.set_xlim(xs[0], xs[-1])
    ax.set_ylim(ys[0], ys[-1])
    ax.set_title(f"force map, {Reading(reading).value} reading")
    ax.legend(fontsize=7, loc="lower left")
    return fig


# ---- validation figures (validate.py)
__all__ += ["plot_validation"]
def plot_validation(report: Any, *, labels: tuple[str, ...] = ("rho=0.1", "tight", "paper"),
                    axes: Any = None) -> Any:
    """``||z(t_k)||`` against Eq. (36) / (41) over k, and ``V(x(t))`` of each certificate.

    Parameters
    ----------
    report : mapof_hybrid.validate.campaigns.RunReport
    labels : tuple of str
        Constant sets whose bounds are drawn (see ``dwell_report``).
    axes : pair of matplotlib Axes, optional

    Returns
    -------
    matplotlib.figure.Figure
        Left: the shifted state of Eq. (29) at each switching instant and the
        right-hand sides of Eq. (36) (solid) and Eq. (41) (dashed), hollow markers
        where a premise of the result fails. Right: ``V = y'P(tau)y`` along the
        linear part of the run for each certificate (log scale).
    """
    import matplotlib.pyplot as plt

    if axes is None:
        fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    else:
        ax1, ax2 = axes
        fig = ax1.figure
    rows = report.rows
    ks = sorted({r.k for r in rows})
    nz = {r.k: r.norm_z for r in rows}
    ax1.semilogy(ks, [nz[k] for k in ks], "ko-", label="||z(t_k)|| (Eq. 29)")
    for i, lab in enumerate(labels):
        for res, ls in (("theorem1", "-"), ("corollary1", "--")):
            sel = sorted((r for r in rows if r.label == lab and r.result == res),
                         key=lambda r: r.k)
            if not sel:
                continue
            color = f"C{i}"
            mk = "s" if res == "theorem1" else "D"
            ax1.semilogy([r.k for r in sel], [max(r.bound, 1e-12) for r in sel], ls,
                         marker=mk, ms=4, color=color,
                         label=f"Eq. ({36 if res == 'theorem1' else 41}) {lab}")
            bad = [r for r in sel if r.premises]
            ax1.semilogy([r.k for r in bad], [max(r.bound, 1e-12) for r in bad], mk, ms=7,
                         mfc="white", color=color)
    from matplotlib.ticker import MaxNLocator

    ax1.xaxis.set_major_locator(MaxNLocator(integer=True))
    if ks:
        ax1.set_xlim(min(ks) - 0.5, max(ks) + 0.5)
    ax1.set_xlabel("switching instant k")
    ax1.set_ylabel("norm")
    ax1.set_title(f"{report.name}: bounds at t_k (hollow: premise fails)", fontsize=9)
    ax1.legend(fontsize=7)
    for tr in report.traces:
        ok = np.isfinite(tr.V) & (tr.V > 0)
        ax2.semilogy(tr.t[ok], tr.V[ok], ".", ms=2, label=tr.name)
    for t in report.run.times[1:-1]:
        ax2.axvline(t, color="0.8", lw=0.8)
    ax2.set_xlabel("t (s)")
    ax2.set_ylabel("V(y(t)) along the linear part")
    ax2.set_title("Lyapunov certificates (grey: switches)", fontsize=9)
    if report.traces:
        ax2.legend(fontsize=7)
    fig.tight_layout()
    return fig


# ---- analysis figures (report.py, notebooks)
__all__ += ["plot_expm_bounds", "plot_sweep"]


def plot_expm_bounds(
    gains: Any,
    labels: tuple[str, ...] = ("paper", "tight"),
    *,
    t_max: float = 8.0,
    axes: Any = None,
) -> Figure:
    """``||e^{A_p t}||_2`` against the bounds ``e^{a_p + c_p t}`` of Eq. (20), (22).

    One panel per distinct block (mode 1, modes 2 = 3, mode 4), log scale; for each
    label of :func:`mapof_hybrid.bounds.expbounds.mode_constants` the per-mode bound (dashed)
    and the shared bound the proofs use, ``e^{a - alpha^- t}`` for the stable modes and
    ``e^{a + alpha^+ t}`` for mode 4 (dotted).
    """
    import matplotlib.pyplot as plt
    from scipy.linalg import expm

    from ..bounds.expbounds import mode_constants
    from ..model.modes import block_matrix
    from ..model.params import Mode

    if axes is None:
        fig, axes = plt.subplots(1, 3, figsize=(11.0, 3.6))
    else:
        fig = axes[0].figure
    t = np.linspace(0.0, t_max, 400)
    consts = {lab: mode_constants(gains, lab) for lab in labels}
    colours = ["tab:red", "tab:blue", "tab:green", "tab:purple", "tab:brown"]
    for ax, (m, name) in zip(axes, ((1, "mode 1"), (2, "modes 2, 3"), (4, "mode 4")),
                             strict=True):
        B = block_matrix(gains, m)
        norms = [np.linalg.norm(expm(B * s), 2) for s in t]
        ax.semilogy(t, norms, "k", lw=2, label="$\\|e^{A t}\\|_2$")
        for col, lab in zip(colours, labels, strict=False):
            mc = consts[lab]
            b = mc.bounds[Mode(m)]
            if np.isfinite(b.a):
                ax.semilogy(t, np.exp(b.a + b.c * t), "--", color=col,
                            label=f"{lab}: $e^{{{b.a:.2f} {b.c:+.2f} t}}$")
            shared_c = mc.alpha_plus if m == 4 else -mc.alpha_minus
            if np.isfinite(mc.a) and np.isfinite(shared_c):
                ax.semilogy(t, np.exp(mc.a + shared_c * t), ":", color=col,
                            label=f"{lab} shared: $e^{{{mc.a:.2f} {shared_c:+.2f} t}}$")
        ax.set_title(name)
        ax.set_xlabel("t (s)")
        ax.legend(fontsize=6, loc="best")
    axes[0].set_ylabel("norm")
    fig.suptitle("transient bounds, Eq. (20)-(24)", fontsize=9)
    fig.set_label("||exp(A_p t)|| and its bounds e^{a + c t} (Eq. 20-24)")
    fig.tight_layout()
    return fig


def plot_sweep(sweep: Any, *, axes: Any = None) -> Figure:
    """Heat maps of a :class:`mapof_hybrid.studies.sweep.GainSweep`: certified ``T_D2``,
    Eq. (37) with tight constants, and the simulated minimum clearance."""
    import matplotlib.pyplot as plt

    panels = [("T_D2_tight", "T_D2, Eq. (37), tight constants (s)"),
              ("min_clearance", "minimum clearance to the obstacle (m)")]
    if sweep.T_D2_certified is not None:
        panels.insert(0, ("T_D2_certified", f"T_D2 certified, LMI ({sweep.segments} seg.) (s)"))
    if axes is None:
        fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 3.6))
    else:
        fig = axes[0].figure
    axes = np.atleast_1d(axes)
    for ax, (attr, title) in zip(axes, panels, strict=True):
        Z = np.asarray(getattr(sweep, attr), dtype=float)
        # infinite entries (no certificate, no finite formula value) are left blank
        # and labelled "none"
        im = ax.imshow(np.where(np.isfinite(Z), Z, np.nan), origin="lower", aspect="auto",
                       cmap="viridis")
        for i in range(Z.shape[0]):
            for j in range(Z.shape[1]):
                txt = f"{Z[i, j]:.2f}" if np.isfinite(Z[i, j]) else "none"
                ax.text(j, i, txt, ha="center", va="center", fontsize=7, color="w")
        fig.colorbar(im, ax=ax)
        ax.set_xticks(range(len(sweep.k_d)), [f"{v:g}" for v in sweep.k_d])
        ax.set_yticks(range(len(sweep.k_g)), [f"{v:g}" for v in sweep.k_g])
        ax.set_xlabel("$k_d$ (1/s)")
        ax.set_ylabel("$k_g$ (1/s$^2$)")
        ax.set_title(title, fontsize=8)
    fig.set_label("gain trade-offs over k_g x k_d")
    fig.tight_layout()
    return fig
