"""Scenario and figure sections of the report (:mod:`mapof_hybrid.report.build`).

Runs the simulator on the paper's scenarios (or a user's), compares with the
Section V narrative, measures chattering at the security circle, and builds the
figures (trajectories, mode signals, force maps, exp(A t) bound curves).

References
----------
Archila, Vande Wouwer, Schiffer, Section V, Fig. 3-7.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ..model import paper
from ..model.params import DwellTimes, Gains, Geometry, Scenario
from .markdown import md_table

__all__ = ["analysis_figures", "scenarios_section"]


def _run_table(runs: list[Any]) -> str:
    rows = []
    for tr in runs:
        s = tr.summary()
        rows.append((tr.scenario.name, tuple(tr.scenario.start), s["switches"],
                     " ".join(str(m) for m in s["modes_visited"]),
                     min(s["min_distance"]) if s["min_distance"] else None,
                     s["reached_target"], s["time_to_target"], s["termination"]))
    return md_table(["run", "start", "switches", "modes visited", "min distance (m)",
                      "reached", "time to target (s)", "termination"], rows)


def scenarios_section(
    gains: Gains,
    geometry: Geometry,
    dwell: DwellTimes,
    *,
    paper_comparison: bool,
    scenario: Scenario | None,
    quick: bool,
    figures: bool,
    progress: Callable[[str], None],
) -> tuple[str, dict[str, Any], dict[str, Any]]:
    """Text, data and figures of the scenario section."""
    from ..sim.exact import simulate
    from ..sim.scenarios import (
        chattering_study,
        narrative_comparison,
        narrative_markdown,
        run_scenario2,
        zeno_free,
    )

    data: dict[str, Any] = {}
    figs: dict[str, Any] = {}
    text: list[str] = ["## 4. Simulations (exact hybrid simulator)"]
    sc1 = paper.SCENARIO_1 if scenario is None else scenario
    progress(f"scenarios: simulating {sc1.name} (corrected reading, corollary rules)")
    tr1 = simulate(sc1, gains, geometry, dwell)
    data["scenario1" if scenario is None else "scenario"] = tr1.summary()
    ev = ", ".join(f"{e.t:.3f} s: {int(e.from_mode)} -> {int(e.to_mode)}" for e in tr1.events)
    text += [
        "",
        f"**{sc1.name}** from {sc1.start} to {sc1.target}, obstacles {list(sc1.obstacles)}: "
        f"switches {ev or 'none'}; termination `{tr1.termination.value}` at "
        f"{tr1.t_end:.3f} s; minimum distance to the obstacles "
        + ", ".join(f"{d:.3f} m" for d, _ in tr1.min_distance) + ".",
    ]
    runs2: list[Any] = []
    if paper_comparison:
        progress("scenarios: Scenario 2 from the eight starts of paper.SCENARIO_2_STARTS")
        runs2 = list(run_scenario2(gains, geometry, dwell))
        data["scenario2"] = [t.summary() for t in runs2]
        text += [
            "",
            "**Scenario 2** (obstacles (6, 0), (18.5, 3.5), (30, -1); target (40, 2)); the "
            "paper prints no start positions, ours are x = -5 m, y = -6, -4, ..., 8 m "
            "(`paper.SCENARIO_2_STARTS`):",
            "",
            _run_table(runs2),
        ]
        progress("scenarios: Section V narrative under each reading and rule set")
        rows = narrative_comparison()
        data["narrative"] = [r.__dict__ for r in rows]
        text += [
            "",
            "**The Section V narrative against the simulator**, each reading x rule set "
            "(status `match` within the printed precision, 0.005 s for times):",
            "",
            narrative_markdown(rows),
        ]
        progress("scenarios: chattering at the security circle")
        chat = chattering_study()
        data["chattering"] = [r.__dict__ for r in chat]
        agg: dict[tuple[str, str], list[Any]] = {}
        for r in chat:
            agg.setdefault((r.reading, r.rules), []).append(r)
        crow = []
        for (rd, rl), rs in agg.items():
            stays = [r.shortest_stay_mode4 for r in rs if r.shortest_stay_mode4 is not None]
            crow.append((rd, rl, len(rs), sum(r.entries_mode4 for r in rs),
                         min(stays) if stays else None,
                         max(r.max_switches_per_second for r in rs),
                         sum(r.termination in ("zeno", "switch_limit") for r in rs)))
        text += [
            "",
            "**Chattering** (Eq. 11 lets mode 4 be entered and left at once), over Scenario 1 "
            "and the eight Scenario 2 runs; "
            + ("no run was stopped for Zeno behaviour." if zeno_free(chat)
               else "some runs were stopped for Zeno behaviour or the switch limit."),
            "",
            md_table(["reading", "rules", "runs", "entries into mode 4",
                       "shortest stay in mode 4 (s)", "max switches in 1 s", "Zeno stops"],
                      crow),
        ]
    if figures:
        from .plotting import plot_force_map, plot_modes, plot_trajectories

        progress("figures: trajectories, mode signals, force map")
        f = plot_trajectories(tr1)
        f.set_label(f"{sc1.name}: trajectory, switches, r_m and r_d circles (cf. Fig. 4)")
        key = "scenario1" if scenario is None else "scenario"
        figs[f"{key}_trajectory"] = f
        f = plot_modes(tr1)
        f.set_label(f"{sc1.name}: applied mode and zone over time (cf. Fig. 5)")
        figs[f"{key}_modes"] = f
        if runs2:
            most = max(range(len(runs2)), key=lambda i: runs2[i].switches)
            f = plot_trajectories(runs2, highlight=most)
            f.set_label("Scenario 2: eight starts; dotted: the run with the most switches "
                        "(cf. Fig. 6)")
            figs["scenario2_trajectories"] = f
            f = plot_modes(runs2[most])
            f.set_label(f"Scenario 2, start {runs2[most].scenario.start}: applied mode and zone "
                        "(cf. Fig. 7)")
            figs["scenario2_modes"] = f
        for rd in ("corrected", "literal", "minimal") if len(sc1.zetas) else ():
            f = plot_force_map(sc1.zetas[0].tolist(), sc1.eta.tolist(), geometry, rd)
            f.set_label(f"force map (zones of Eq. 10) around the first obstacle, {rd} reading "
                        "(cf. Fig. 3)")
            figs[f"force_map_{rd}"] = f
    return "\n".join(text), data, figs


def analysis_figures(
    gains: Gains, geometry: Geometry, *, rho: float, mu: float, T_t: float
) -> dict[str, Any]:
    """Figures that need no simulation: the exp(A t) bound curves."""
    from .plotting import plot_expm_bounds

    f = plot_expm_bounds(gains, ("paper", "tight"))
    f.set_label("||exp(A_p t)||_2 against e^{a_p + c_p t}: paper's constants (red) and tight "
                "constants (blue); dotted: the shared constants a, alpha^-, alpha^+ (Eq. 24)")
    return {"expm_bounds": f}
