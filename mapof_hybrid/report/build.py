"""The full report behind ``mapof-hybrid reproduce`` and ``mapof-hybrid analyze``.

:func:`build_report` runs every analysis of the package for one set of gains and
geometry: the paper's claims (``reproduce`` only), the constants and dwell times
of Eq. (20)-(28), (37) under each labelled choice of constants, the LMI dwell-time
certificates with their brackets, and simulations of the scenarios, and returns a
:class:`Report`: the markdown text, all numbers as a JSON-ready dict, and the
matplotlib figures. Writing the files is the CLI's job.

References
----------
Archila, Vande Wouwer, Schiffer, Sections IV-V; ``docs/`` of this project.
"""

from __future__ import annotations

import datetime as _dt
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from .. import __version__
from ..model import paper
from ..model.params import DwellTimes, Gains, Geometry, Scenario
from .markdown import md_table

__all__ = ["Report", "build_report", "md_table"]

Progress = Callable[[str], None]


@dataclass(frozen=True)
class Report:
    """What :func:`build_report` produced.

    Attributes
    ----------
    markdown : str
        ``report.md``; figures are referenced as ``<name>.png`` beside it.
    data : dict
        ``report.json``: every number, with the package version and the parameters.
    figures : dict of str -> matplotlib.figure.Figure
        Name (without ``.png``) to figure.
    """

    markdown: str
    data: dict[str, Any]
    figures: dict[str, Any] = field(default_factory=dict)


def _noop(_: str) -> None:
    return None


# --------------------------------------------------------------------------- sections
def _claims_section(progress: Progress) -> tuple[str, list[dict[str, Any]]]:
    from ..claims.registry import check_claims

    progress("claims: recomputing every registered claim of the paper")
    results = check_claims()
    rows = [
        (r.id, r.equation, r.paper_value, r.recomputed, f"**{r.status.value}**", r.explanation)
        for r in results
    ]
    counts: dict[str, int] = {}
    for r in results:
        counts[r.status.value] = counts.get(r.status.value, 0) + 1
    text = [
        "## 1. The paper's claims",
        "",
        "Each claim recomputed independently; the tolerance follows from the digits the paper "
        "prints (half a unit of the last digit). Status counts: "
        + ", ".join(f"{k} {v}" for k, v in sorted(counts.items()))
        + ". Same table: `mapof-hybrid check-paper`.",
        "",
        md_table(["id", "where", "paper", "recomputed", "status", "explanation"], rows),
    ]
    return "\n".join(text), [r.as_dict() for r in results]


def _bounds_section(
    gains: Gains, geometry: Geometry, rho: float, mu: float, T_t: float, progress: Progress
) -> tuple[str, dict[str, Any]]:
    from ..bounds.dwell import dwell_report
    from ..bounds.expbounds import CONSTANT_LABELS

    progress("bounds: constants a, alpha^-, alpha^+ and dwell times (Eq. 20-28, 37)")
    data: dict[str, Any] = {}
    text = [
        "## 2. Constants and dwell-time formulas",
        "",
        "`||e^{A_p t}|| <= e^{a_p - alpha_p t}` (Eq. 20, 22) with the constants chosen as "
        "labelled, then `a = max a_p`, `alpha^- = min alpha_p` (Eq. 24), T_t from Eq. (26) "
        "and the dwell times of Eq. (27), (28), (37). Same table: `mapof-hybrid bounds`.",
    ]
    for T_t_used, title in ((None, "T_t from Eq. (26)"), (T_t, f"T_t = {T_t:g} s as given")):
        rep = dwell_report(gains, geometry, rho, mu, T_t=T_t_used)
        rows = []
        for lab, v in rep.by_label.items():
            rows.append((lab, v.a, v.alpha_minus, v.alpha_plus, v.T_t, v.T_D1,
                         v.T_D2_theorem, v.T_D2_corollary))
        key = "T_t_eq26" if T_t_used is None else "T_t_given"
        data[key] = {lab: v for lab, v in rep.by_label.items()}
        text += [
            "",
            f"**{title}** (rho = {rho:g}, mu = {mu:g} m, r_m = {geometry.r_m:g} m):",
            "",
            md_table(["constants", "a", "alpha^-", "alpha^+", "T_t", "T_D1 (27)",
                      "T_D2 (28)", "T_D2 (37)"], rows),
        ]
    text += ["", "Labels:", ""]
    text += [f"- `{lab}`: {desc}" for lab, desc in CONSTANT_LABELS.items()]
    return "\n".join(text), data


def _certificates_section(
    gains: Gains, geometry: Geometry, T_t: float, T_D1: float, segments: int,
    progress: Progress,
) -> tuple[str, dict[str, Any]]:
    from ..errors import CertificateError
    from ..studies.compare import compare_dwell_times

    progress(f"certificates: LMI dwell times ({segments} segments), verified without the solver")
    try:
        cmp = compare_dwell_times(gains, geometry, T_t=T_t, T_D1=T_D1, segments=segments)
    except CertificateError as exc:
        text = "\n".join([
            "## 3. LMI dwell-time certificates",
            "",
            f"No certificate: {exc}",
        ])
        return text, {"error": str(exc)}
    rows = []
    for key in ("T_D1", "T_D2"):
        v = getattr(cmp, key)
        rows.append((key, v["lower_bound"], v["certified"], v["paper"], v["theorem_tight"],
                     v["paper_printed"], v["formula"]))
    w = cmp.T_D2.get("witness")
    wtext = ""
    if w:
        seq = ", ".join(f"mode {n} for {t:.3f} s" for n, t in zip(w["locations"], w["dwells"],
                                                                  strict=True))
        wtext = (f"The lower bound on T_D2 comes from a periodic switching signal ({seq}) whose "
                 f"monodromy matrix has spectral radius {w['spectral_radius']:.4f} > 1.")
    text = "\n".join([
        "## 3. LMI dwell-time certificates",
        "",
        "The true minimum dwell time lies in `[lower, certified]`: `certified` from a "
        "multiple-Lyapunov certificate (Geromel-Colaneri for T_D1; clock-dependent "
        f"piecewise-linear P(tau), {segments} segments, Corollary 1 rules with T_D1 = "
        f"{T_D1:g} s and T_t = {T_t:g} s for T_D2), re-verified in exact rational and interval "
        "arithmetic; `lower` from a destabilising periodic switching signal. Same numbers: "
        "`mapof-hybrid certify`.",
        "",
        md_table(["dwell", "lower", "certified", "formula, paper constants",
                  "formula, tight constants", "printed", "formula"], rows),
        "",
        wtext,
    ])
    return text, cmp.as_dict()


# --------------------------------------------------------------------------- driver
def build_report(
    gains: Gains | None = None,
    geometry: Geometry | None = None,
    *,
    paper_comparison: bool = True,
    scenario: Scenario | None = None,
    dwell: DwellTimes | None = None,
    rho: float | None = None,
    mu: float | None = None,
    T_t: float | None = None,
    quick: bool = False,
    figures: bool = True,
    progress: Progress | None = None,
    sections: Sequence[str] = ("claims", "bounds", "certificates", "scenarios", "safety",
                               "figures"),
    workers: int = 1,
) -> Report:
    """Run every analysis and assemble the report.

    Parameters
    ----------
    gains, geometry : optional
        Default the paper's (Section V).
    paper_comparison : bool, default True
        ``reproduce``: include the claims table and the paper's scenarios and
        narrative. ``analyze`` passes False.
    scenario : Scenario, optional
        Scenario to simulate when ``paper_comparison`` is False; default the
        paper's Scenario 1.
    dwell : DwellTimes, optional
        Dwell times for the simulations; default the paper's printed ones.
    rho, mu, T_t : float, optional
        Default the paper's 0.1, 0.05 m, 0.5 s.
    quick : bool, default False
        Fewer LMI segments and a shorter scenario study (for CI: under 20 s).
    figures : bool, default True
        Build the matplotlib figures.
    progress : callable, optional
        Called with one line per step (the CLI prints it on stderr).
    sections : sequence of str
        Subset of sections to build.
    workers : int, default 1
        Worker processes of the safety section's region maps (1: in this process; the
        maps do not depend on it).

    Returns
    -------
    Report
    """
    gains = paper.GAINS if gains is None else gains
    geometry = paper.GEOMETRY if geometry is None else geometry
    dwell = paper.DWELL if dwell is None else dwell
    rho = paper.RHO if rho is None else rho
    mu = paper.MU_MIN if mu is None else mu
    T_t = paper.T_T if T_t is None else T_t
    say = progress or _noop
    segments = 4 if quick else 16

    title = ("# Reproduction report: MAPOF collision avoidance (Archila, Vande Wouwer, "
             "Schiffer)" if paper_comparison else "# MAPOF analysis report for user gains")
    stamp = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    head = [
        title,
        "",
        f"mapof_hybrid {__version__}, {stamp}{', quick mode' if quick else ''}.",
        "",
        f"Gains: k_eta = {gains.k_eta:g}, k_zeta = {gains.k_zeta:g}, k_d = {gains.k_d:g}, "
        f"k_g = {gains.k_g:g}. Geometry: r_m = {geometry.r_m:g} m, r_d = {geometry.r_d:g} m, "
        f"virtual goals at {geometry.goal_offset:g} m. rho = {rho:g}, mu = {mu:g} m, "
        f"T_t = {T_t:g} s; simulations with T_D1 = {dwell.T_D1:g} s, T_D2 = {dwell.T_D2:g} s.",
        "",
        "Partition reading: corrected by default (docs/interpretation.md); the literal and "
        "minimal readings are reported beside it where they matter.",
    ]
    parts: list[str] = ["\n".join(head)]
    data: dict[str, Any] = {
        "version": __version__,
        "generated": stamp,
        "quick": quick,
        "parameters": {"gains": gains, "geometry": geometry, "dwell": dwell, "rho": rho,
                       "mu": mu, "T_t": T_t, "segments": segments},
    }
    figs: dict[str, Any] = {}
    d: Any
    if paper_comparison and "claims" in sections:
        text, d = _claims_section(say)
        parts.append(text)
        data["claims"] = d
    if "bounds" in sections:
        text, d = _bounds_section(gains, geometry, rho, mu, T_t, say)
        parts.append(text)
        data["bounds"] = d
    if "certificates" in sections:
        text, d = _certificates_section(gains, geometry, T_t, dwell.T_D1, segments, say)
        parts.append(text)
        data["certificates"] = d
    if "scenarios" in sections:
        from .scenarios import scenarios_section

        text, d, f = scenarios_section(
            gains, geometry, dwell, paper_comparison=paper_comparison, scenario=scenario,
            quick=quick, figures=figures and "figures" in sections, progress=say,
        )
        parts.append(text)
        data["scenarios"] = d
        figs.update(f)
    if "safety" in sections:
        from .safety import safety_section

        text, d = safety_section(gains, geometry, dwell, scenario=scenario, quick=quick,
                                 progress=say, workers=workers,
                                 figures=figs if figures and "figures" in sections else None)
        parts.append(text)
        data["safety"] = d
    if figures and "figures" in sections:
        from .scenarios import analysis_figures

        say("figures: force map and exp(A t) bound curves")
        f = analysis_figures(gains, geometry, rho=rho, mu=mu, T_t=T_t)
        figs.update(f)
    if figs:
        lines = ["## Figures", ""]
        for name, fig in figs.items():
            caption = fig.get_label() or name
            lines += [f"![{caption}]({name}.png)", "", f"*{caption}*", ""]
        parts.append("\n".join(lines))
    return Report(markdown="\n\n".join(parts) + "\n", data=data, figures=figs)
