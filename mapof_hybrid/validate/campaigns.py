"""Validation campaigns: the checks of :mod:`mapof_hybrid.validate.checks` on simulated runs.

:func:`validate_run` assembles every check on one trajectory (Theorem 1 and
Corollary 1 bounds and premises, Eq. 30, dwell achieved, time in mode 4, the
Lyapunov certificates of :func:`make_certificates` along the linear part, the
mode-4 passage predictions of :func:`mapof_hybrid.bounds.dwell.mode4_passage`);
:func:`scenario_reports` runs it on the paper's scenarios and :func:`campaign` on
random admissible ones (seeded ``numpy.random.Generator``), with a summary per
check id and a reproducible record for each run that violates a prediction.
Returns data only: the CLI writes the files.

Units: m, s. References: Archila, Vande Wouwer, Schiffer, Section II (assumptions),
Section V (scenarios, constants), Eq. (11), (26), (36), (41).
"""

from __future__ import annotations

import math
import signal
import threading
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import CertificateError, MapofError, ParameterError, SimulationError
from ..model.params import DwellTimes, Gains, Geometry, Mode, Scenario, check_scenario
from .checks import (
    REL_TOL,
    BoundRow,
    Check,
    LyapunovTrace,
    SwitchedRun,
    _check,
    bound_rows,
    eq30_residuals,
    lyapunov_trace,
    run_from_trajectory,
)

__all__ = [
    "PASSAGE_TOL",
    "PREMISE_IDS",
    "CampaignReport",
    "RunReport",
    "campaign",
    "make_certificates",
    "random_gains",
    "random_scenario",
    "scenario_record",
    "scenario_reports",
    "summarize",
    "validate_run",
]

Array = NDArray[np.float64]

#: Absolute tolerance (s, m) for the mode-4 passage predictions: both sides are
#: closed forms of the same flow; the simulator locates the disk crossings to 1e-13 s
#: and reads the zone 1e-9 s after a crossing (``peek``), so they agree to ~1e-9.
PASSAGE_TOL = 1e-6


def make_certificates(
    gains: Gains, dwell: DwellTimes, T_t: float, *, segments: int = 16,
) -> tuple[dict[str, tuple[Any, dict[int, Array]]], list[str]]:
    """The LMI certificates a run is checked against (needs cvxpy; each verified).

    ``"T_D1 expm"``: modes 1-3, minimum dwell ``T_D1`` (Geromel-Colaneri);
    ``"MAPOF pwl"``: modes 1-4 under the Corollary 1 rules
    (:func:`~mapof_hybrid.certify.switching_graph.mapof_automaton`, ``T_D1``, ``T_D2``,
    ``T_t``), clock-dependent piecewise-linear ``P(tau)``. Returns the
    certificates with their 2x2 blocks, and notes for those that could not be
    certified (a :class:`CertificateError` is a result here, not a crash).
    """
    from ..certify.lmi import certify
    from ..certify.switching_graph import SwitchingGraph, dwell_automaton, mapof_automaton
    from ..model.modes import block_matrix

    B = {m: block_matrix(gains, m) for m in (1, 2, 3, 4)}
    out: dict[str, tuple[Any, dict[int, Array]]] = {}
    notes: list[str] = []
    stable = {m: B[m] for m in (1, 2, 3)}
    tries = [
        ("T_D1 expm", stable, dwell_automaton(SwitchingGraph.complete([1, 2, 3]),
                                              dwell.T_D1), "expm"),
        ("MAPOF pwl", B, mapof_automaton(T_D1=dwell.T_D1, T_D2=dwell.T_D2, T_t=T_t,
                                         rules="corollary1"), "pwl"),
    ]
    for name, mats, aut, method in tries:
        try:
            # all four blocks: the linear part is propagated through every stay
            out[name] = (certify(mats, aut, method=method, segments=segments), B)
        except (CertificateError, ParameterError) as exc:
            notes.append(f"{name}: no certificate ({exc})")
    return out, notes



# --------------------------------------------------------------------------- safety
def _stay_clearance(tr: Any, t0: float, t1: float, zeta: Array) -> float:
    """Smallest distance to ``zeta`` over ``[t0, t1]``: exact on the closed-form segments
    (:func:`~mapof_hybrid.sim.clearance.segment_clearance`), sampled and refined by a bounded
    scalar minimiser for a ``solve_ivp`` run."""
    from ..sim.clearance import segment_clearance

    segs = [sg for sg in tr.segments if sg.t1 > t0 and sg.t0 < t1]
    inside = all(sg.t0 >= t0 - 1e-12 and sg.t1 <= t1 + 1e-12 for sg in segs)
    if tr.method == "exact" and segs and inside:  # the stay is whole segments
        return min(segment_clearance(sg, zeta)[0] for sg in segs)
    from scipy.optimize import minimize_scalar

    ts = np.linspace(t0, t1, 201)
    d = np.hypot(*(tr.state(ts)[0] - zeta).T)
    i = int(np.argmin(d))
    lo, hi = ts[max(i - 1, 0)], ts[min(i + 1, len(ts) - 1)]
    res = minimize_scalar(lambda t, z=zeta: float(np.hypot(*(tr.state(t)[0][0] - z))),
                          bounds=(lo, hi), method="bounded", options={"xatol": 1e-12})
    return min(float(res.fun), float(d.min()))


def _passage_checks(tr: Any, run: SwitchedRun, rname: str) -> list[Check]:
    """Each entry into a security disk against :func:`~mapof_hybrid.bounds.dwell.mode4_passage`."""
    from ..bounds.dwell import mode4_passage

    r_m = tr.geometry.r_m
    out: list[Check] = []
    for j in range(1, run.K + 1):
        if run.modes[j] is not Mode.REPULSION:
            continue
        zeta = tr.scenario.zetas[run.obstacles[j]]
        t0, t1 = float(run.times[j]), float(run.times[j + 1])
        xi, v = tr.state(t0)
        r = xi[0] - zeta
        dist, speed = float(np.hypot(*r)), float(np.hypot(*v[0]))
        where = f"entry {j} at t = {t0:.6g} s, obstacle {run.obstacles[j]}"
        if abs(dist - r_m) > PASSAGE_TOL or speed == 0 or j == run.K:
            why = ("the run ends inside the disk" if j == run.K else
                   f"entry at |xi - zeta| = {dist:.9g} m, not r_m = {r_m:g} m")
            out.append(Check("mode4_entry_premise", rname, False, -abs(dist - r_m),
                             f"{where}: {why}; mode4_passage assumes entry at r_m"))
            continue
        cosang = float(np.clip(-(v[0] @ r) / (speed * dist), -1.0, 1.0))
        angle = math.acos(cosang)
        if not angle < 0.5 * math.pi:
            out.append(Check("mode4_entry_premise", rname, False, 0.5 * math.pi - angle,
                             f"{where}: velocity not inward (angle {angle:.6g} rad)"))
            continue
        pred = mode4_passage(tr.gains, r_m, speed, angle)
        d_min = _stay_clearance(tr, t0, t1, zeta)
        e_exit = abs(pred.exit_time - (t1 - t0))
        e_min = abs(pred.min_distance - d_min)
        out.append(_check("mode4_exit_prediction", rname, PASSAGE_TOL - e_exit,
                          f"{where}: speed {speed:.6g} m/s, angle {angle:.6g} rad; predicted "
                          f"exit {pred.exit_time:.9g} s, simulated {t1 - t0:.9g} s, error "
                          f"{e_exit:.2g} s (tolerance {PASSAGE_TOL:g} s)"))
        out.append(_check("mode4_min_distance_prediction", rname, PASSAGE_TOL - e_min,
                          f"{where}: predicted min distance {pred.min_distance:.9g} m, "
                          f"simulated {d_min:.9g} m, error {e_min:.2g} m (tolerance "
                          f"{PASSAGE_TOL:g} m)"))
    return out


# --------------------------------------------------------------------------- one run
@dataclass(frozen=True, eq=False)
class RunReport:
    """Everything checked on one run: the rows of Eq. (36)/(41), traces and checks."""

    name: str
    run: SwitchedRun
    rows: tuple[BoundRow, ...]
    traces: tuple[LyapunovTrace, ...]
    checks: tuple[Check, ...]
    eq30: Array = field(repr=False)
    record: dict[str, Any] = field(default_factory=dict, repr=False)

    def table(self) -> list[dict[str, Any]]:
        """Per switching instant: bound, ``||z(t_k)||``, margin, failed premises."""
        return [{"result": r.result, "label": r.label, "k": r.k, "t": r.t,
                 "norm_z": r.norm_z, "bound": r.bound, "margin": r.margin,
                 "chain_bound": r.chain_bound, "bound_summed": r.bound_sum, "rho": r.rho,
                 "premises_failed": list(r.premises)} for r in self.rows]


def _required_dwell(run: SwitchedRun, j: int) -> float:
    """Dwell the run's own rules (Eq. 11, :mod:`mapof_hybrid.model.supervisor`) demand of stay j."""
    if j == 0 or run.modes[j] is Mode.REPULSION:
        return 0.0  # the initial mode may be left at once (no t_k yet)
    if run.modes[j + 1] is Mode.REPULSION:
        return 0.0 if run.rules in ("corollary", "prompt") else run.dwell.T_D1
    if run.rules == "prompt" and run.modes[j] is Mode.ATTRACTION:
        return 0.0  # Rules.PROMPT (safety.remedy): avoidance is entered at once
    return run.dwell.T_D2 if run.entered_from_4(j) else run.dwell.T_D1


def _bound_checks(rows: Sequence[BoundRow], rname: str) -> list[Check]:
    out: list[Check] = []
    keys = sorted({(r.result, r.label) for r in rows})
    for res, lab in keys:
        sel = [r for r in rows if r.result == res and r.label == lab]
        for prem in (True, False):
            part = [r for r in sel if (not r.premises) == prem]
            if not part:
                continue
            w = min(part, key=lambda r: r.margin)
            why = "" if prem else f"; premise failed: {w.premises[0]}"
            out.append(_check(
                f"{res}_bound", rname, w.margin,
                f"{lab}: rho = {w.rho:.4g}, {len(part)} instants with premises "
                f"{'holding' if prem else 'failing'}; worst k = {w.k} (t = {w.t:.4g} s): "
                f"bound {w.bound:.6g} vs ||z(t_k)|| = {w.norm_z:.6g}{why}", prem))
        if res == "corollary1":
            part = [r for r in sel if not r.premises]
            if part:
                w = min(part, key=lambda r: r.bound_sum - r.norm_z)
                out.append(_check(
                    "corollary1_bound_summed", rname, w.bound_sum - w.norm_z,
                    f"{lab}: Eq. (41) with the sum of Eq. (40) summed directly, "
                    f"{len(part)} instants with premises holding; worst k = {w.k}: "
                    f"{w.bound_sum:.6g} vs {w.norm_z:.6g}", True))
        if res == "theorem1":
            w = min(sel, key=lambda r: r.chain_bound - r.norm_z)
            out.append(_check("proof_chain_bound", rname, w.chain_bound - w.norm_z,
                              f"{lab}: Eq. (31)/(34) with the actual stays, worst k = {w.k}: "
                              f"{w.chain_bound:.6g} vs {w.norm_z:.6g}"))
        bad = [r for r in sel if r.premises]
        tags: dict[str, int] = {}
        for r in bad:
            for t in {p.split("]")[0] + "]" for p in r.premises}:
                tags[t] = tags.get(t, 0) + 1
        out.append(Check(f"{res}_premises", rname, not bad, -float(len(bad)),
                         f"{lab}: premises fail at {len(bad)} of {len(sel)} instants"
                         + (f" ({', '.join(f'{t} {n}' for t, n in sorted(tags.items()))}); "
                            f"first: k = {bad[0].k}: {bad[0].premises[0]}" if bad else "")))
    return out


def validate_run(
    tr: Any, *, constants: Mapping[str, Any], certificates: Mapping[str, Any] | None = None,
    T_t: float = 0.5, name: str | None = None, run: SwitchedRun | None = None,
) -> RunReport:
    """All checks of items 1-3 on one trajectory (or on a hand-built ``run``).

    Parameters
    ----------
    tr : HybridTrajectory or None
        The simulated run; None with ``run`` given (then no safety checks).
    constants : mapping label -> DwellValues
        ``dwell_report(...).by_label``.
    certificates : mapping name -> (DwellCertificate, blocks), optional
        From :func:`make_certificates`.
    T_t : float
        Maximum time in mode 4 for the premises and the certificates (s).
    """
    if run is None:
        if tr is None:
            raise ParameterError("validate_run needs a trajectory or a run")
        run = run_from_trajectory(tr, name)
    rname = name or run.name
    checks: list[Check] = []
    res = eq30_residuals(run)
    worst = float(res.max()) if len(res) else 0.0
    checks.append(_check("eq30_identity", rname, REL_TOL - worst,
                         f"max relative residual of Eq. (30) over {run.K} switches: "
                         f"{worst:.3g} (tolerance {REL_TOL:g})"))
    s = run.stays
    if run.K:
        mar = [s[j] - _required_dwell(run, j) for j in range(run.K)]
        j = int(np.argmin(mar))
        checks.append(_check("dwell_achieved", rname, float(mar[j]) + REL_TOL,
                             f"rules {run.rules}: stay {j} (mode {int(run.modes[j])}) lasted "
                             f"{s[j]:.6g} s, required {_required_dwell(run, j):g} s"))
    four = [j for j in range(run.K) if run.modes[j] is Mode.REPULSION]
    if four:
        j = max(four, key=lambda i: s[i])
        checks.append(_check("mode4_time", rname, T_t - float(s[j]),
                             f"longest of {len(four)} stays in mode 4: {s[j]:.6g} s "
                             f"(stay {j}) vs T_t = {T_t:g} s"))
    rows = bound_rows(run, constants, T_t=T_t)
    checks += _bound_checks(rows, rname)
    traces: list[LyapunovTrace] = []
    z0 = run.x[0] - run.x_eq[0]
    for cname, (cert, blocks) in (certificates or {}).items():
        tr_v = lyapunov_trace(cert, cname, blocks, run.modes, run.stays.tolist(), z0)
        traces.append(tr_v)
        unc = f"; {len(tr_v.uncovered)} outside its rules" if tr_v.uncovered else ""
        if tr_v.n_flow:
            checks.append(_check("lyapunov_decrease", rname, tr_v.flow_margin + REL_TOL,
                                 f"{cname}: {tr_v.n_flow} stays, worst relative increase "
                                 f"{-tr_v.flow_margin:.3g}{unc}"))
        if tr_v.n_jump:
            checks.append(_check("lyapunov_jump", rname, tr_v.jump_margin + REL_TOL,
                                 f"{cname} ({cert.method}): {tr_v.n_jump} switches, worst "
                                 f"relative margin {tr_v.jump_margin:.3g}{unc}"))
    if tr is not None:
        checks += _passage_checks(tr, run, rname)
    return RunReport(rname, run, tuple(rows), tuple(traces), tuple(checks), res)


# --------------------------------------------------------------------------- campaigns
class _Timeout(MapofError, RuntimeError):
    """Wall-clock limit hit (not a SimulationError, which the simulator absorbs)."""


@contextmanager
def _time_limit(seconds: float | None) -> Iterator[None]:
    """Wall-clock limit for one simulation (SIGALRM; main thread on POSIX only)."""
    usable = (seconds is not None and hasattr(signal, "setitimer")
              and threading.current_thread() is threading.main_thread())
    if not usable:
        yield
        return

    def handler(signum: int, frame: Any) -> None:
        raise _Timeout(f"simulation exceeded {seconds:g} s of wall-clock time")

    old = signal.signal(signal.SIGALRM, handler)
    signal.setitimer(signal.ITIMER_REAL, float(seconds or 0.0))
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, old)


def random_gains(rng: np.random.Generator, spread: float = 0.3) -> Gains:
    """Gains drawn uniformly within ``+-spread`` (relative) of Section V's."""
    from ..model import paper

    g = paper.GAINS
    f = rng.uniform(1 - spread, 1 + spread, size=4)
    return Gains(g.k_eta * f[0], g.k_zeta * f[1], g.k_d * f[2], g.k_g * f[3])


def random_scenario(
    rng: np.random.Generator, geometry: Geometry, *, name: str = "random",
    max_obstacles: int = 3, max_tries: int = 1000,
) -> Scenario:
    """A scenario that satisfies Section II (checked by :func:`check_scenario`).

    Start at the origin, target 25-45 m away in a random direction, 1 to
    ``max_obstacles`` obstacles near the straight path (20-80 % of the way,
    lateral offset N(0, 2 m)); redrawn until the assumptions hold.
    """
    for _ in range(max_tries):
        L, phi = rng.uniform(25.0, 45.0), rng.uniform(0.0, 2 * math.pi)
        u = np.array([math.cos(phi), math.sin(phi)])
        n = np.array([-u[1], u[0]])
        k = int(rng.integers(1, max_obstacles + 1))
        obs = [f * L * u + rng.normal(0.0, 2.0) * n for f in rng.uniform(0.2, 0.8, size=k)]
        sc = Scenario(start=(0.0, 0.0), target=(float(L * u[0]), float(L * u[1])),
                      obstacles=tuple((float(o[0]), float(o[1])) for o in obs), name=name)
        try:
            check_scenario(sc, geometry)
        except ParameterError:
            continue
        return sc
    raise ParameterError(f"no admissible scenario in {max_tries} draws")


def scenario_record(sc: Scenario, gains: Gains, dwell: DwellTimes, geometry: Geometry,
                    **extra: Any) -> dict[str, Any]:
    """A JSON-ready record that reproduces one run (``Scenario(**rec["scenario"])``)."""
    return {"scenario": {"start": list(sc.start), "target": list(sc.target),
                         "obstacles": [list(o) for o in sc.obstacles],
                         "start_velocity": list(sc.start_velocity), "name": sc.name},
            "gains": vars(gains).copy(), "dwell": vars(dwell).copy(),
            "geometry": vars(geometry).copy(), **extra}


#: Checks that test a premise of a result rather than a prediction.
PREMISE_IDS = frozenset({"theorem1_premises", "corollary1_premises", "mode4_time",
                         "mode4_entry_premise"})


def summarize(checks: Sequence[Check]) -> dict[str, dict[str, Any]]:
    """Per check id: number of checks, violations (and those with premises holding),
    worst margin and the run it came from."""
    out: dict[str, dict[str, Any]] = {}
    for c in checks:
        d = out.setdefault(c.id, {"checks": 0, "violations": 0,
                                  "violations_premises_hold": 0, "worst_margin": math.inf,
                                  "worst_run": None})
        d["checks"] += 1
        if not c.holds:
            d["violations"] += 1
            if c.premises_hold:
                d["violations_premises_hold"] += 1
        if c.margin < d["worst_margin"]:
            d["worst_margin"], d["worst_run"] = c.margin, c.run
    return dict(sorted(out.items()))


@dataclass(frozen=True, eq=False)
class CampaignReport:
    """Result of :func:`campaign` or :func:`scenario_reports`.

    ``violations``: one reproducible record per run with a failing non-premise check.
    """

    reports: tuple[RunReport, ...]
    checks: tuple[Check, ...]
    summary: dict[str, dict[str, Any]]
    violations: tuple[dict[str, Any], ...]
    notes: tuple[str, ...]


def _context(gains: Gains, geometry: Geometry, dwell: DwellTimes, T_t: float,
             use_certificates: bool, cache: dict[Gains, Any]) -> Any:
    from ..bounds.dwell import dwell_report
    from ..model import paper

    if gains not in cache:
        consts = dwell_report(gains, geometry, paper.RHO, paper.MU_MIN, T_t=T_t,
                              labels=("paper", "tight", "eigvec", "lognorm")).by_label
        certs, notes = make_certificates(gains, dwell, T_t) if use_certificates else ({}, [])
        cache[gains] = (consts, certs, notes)
    return cache[gains]


def _run_cases(
    cases: Sequence[tuple[str, Scenario, Gains, dict[str, Any]]], *, geometry: Geometry,
    dwell: DwellTimes, T_t: float, horizon: float, use_certificates: bool,
    time_limit: float | None, cache: dict[Gains, Any] | None = None,
    batch: bool = False,
) -> CampaignReport:
    """Simulate and check ``cases``; with ``batch`` the runs are simulated together by
    :func:`~mapof_hybrid.sim.batch.simulate_batch` (same trajectories; a run it cannot
    decide is simulated by the reference inside it), else one by one under ``time_limit``."""
    from ..sim.exact import simulate

    pre: list[Any] = [None] * len(cases)
    if batch and cases:
        from ..sim.batch import simulate_batch

        try:
            res = simulate_batch([c[1] for c in cases], [c[2] for c in cases], geometry,
                                 dwell, horizon=horizon, full=True)
            pre = [r.trajectory for r in res]
        except SimulationError:
            pre = [None] * len(cases)  # one run failed: redo them one by one below

    reports: list[RunReport] = []
    checks: list[Check] = []
    viol: list[dict[str, Any]] = []
    # certificates per gain set; a caller may pass a longer-lived cache
    cache = {} if cache is None else cache
    notes: list[str] = []
    for k, (rname, sc, gains, extra) in enumerate(cases):
        consts, certs, cnotes = _context(gains, geometry, dwell, T_t, use_certificates, cache)
        notes += [f"{rname}: {n}" for n in cnotes]
        tr: Any = pre[k]
        msg = "" if tr is None else tr.message
        if tr is None:
            try:
                with _time_limit(time_limit):
                    tr = simulate(sc, gains, geometry, dwell, horizon=horizon)
                msg = tr.message
            except (SimulationError, _Timeout) as exc:
                msg = str(exc)
        if tr is None or tr.termination.value == "error":
            checks.append(Check("simulation", rname, False, -math.inf, msg))
            viol.append(scenario_record(sc, gains, dwell, geometry, run=rname,
                                        failed=["simulation"], horizon=horizon, **extra))
            continue
        rep = validate_run(tr, constants=consts, certificates=certs, T_t=T_t, name=rname)
        rep = replace(rep, record=scenario_record(sc, gains, dwell, geometry, run=rname,
                                                  horizon=horizon, **extra))
        reports.append(rep)
        checks += rep.checks
        bad = sorted({c.id for c in rep.checks if not c.holds and c.id not in PREMISE_IDS})
        if bad:
            viol.append(scenario_record(sc, gains, dwell, geometry, run=rname, failed=bad,
                                        termination=tr.termination.value, **extra))
    return CampaignReport(tuple(reports), tuple(checks), summarize(checks), tuple(viol),
                          tuple(dict.fromkeys(notes)))


def scenario_reports(
    which: str, *, T_t: float | None = None, horizon: float = 60.0,
    use_certificates: bool = True, time_limit: float | None = 30.0,
) -> CampaignReport:
    """The checks on the paper's Scenario 1 or on Scenario 2 from each of its starts.

    Parameters
    ----------
    which : {"scenario1", "scenario2"}
    T_t : float, optional
        Default Section V's 0.5 s.
    time_limit : float, optional
        Wall-clock limit per simulation (s); a run that exceeds it is reported as
        a failed ``simulation`` check.
    """
    from ..model import paper

    if which == "scenario1":
        scs = [paper.SCENARIO_1]
    elif which == "scenario2":
        scs = [paper.SCENARIO_2.with_start(s, name=f"scenario2 start {s}")
               for s in paper.SCENARIO_2_STARTS]
    else:
        raise ParameterError(f"which must be 'scenario1' or 'scenario2', got {which!r}")
    cases: list[tuple[str, Scenario, Gains, dict[str, Any]]] = [
        (sc.name, sc, paper.GAINS, {}) for sc in scs]
    return _run_cases(cases, geometry=paper.GEOMETRY, dwell=paper.DWELL,
                      T_t=paper.T_T if T_t is None else T_t, horizon=horizon,
                      use_certificates=use_certificates, time_limit=time_limit)


def campaign(
    runs: int, seed: int, *, n_gain_sets: int = 3, horizon: float = 40.0,
    T_t: float | None = None, use_certificates: bool = True,
    time_limit: float | None = 10.0,
) -> CampaignReport:
    """The checks over ``runs`` random admissible scenarios (seeded, reproducible).

    Parameters
    ----------
    runs : int
        Number of scenarios, >= 1.
    seed : int
        Seed of ``numpy.random.default_rng``; the gain pool is drawn first, then
        for each run a scenario and one gain set of the pool.
    n_gain_sets : int
        Size of the gain pool; set 0 is Section V's gains, the others
        :func:`random_gains`. Certificates are computed once per gain set.
    horizon : float
        Simulated time per run (s).
    """
    from ..model import paper

    if not (isinstance(runs, int | np.integer) and runs >= 1):
        raise ParameterError(f"runs must be an integer >= 1, got {runs!r}")
    if not (isinstance(n_gain_sets, int | np.integer) and n_gain_sets >= 1):
        raise ParameterError(f"n_gain_sets must be an integer >= 1, got {n_gain_sets!r}")
    rng = np.random.default_rng(seed)
    pool = [paper.GAINS] + [random_gains(rng) for _ in range(n_gain_sets - 1)]
    cases: list[tuple[str, Scenario, Gains, dict[str, Any]]] = []
    for i in range(int(runs)):
        sc = random_scenario(rng, paper.GEOMETRY, name=f"random {seed}/{i}")
        gi = int(rng.integers(0, len(pool)))
        cases.append((sc.name, sc, pool[gi], {"seed": seed, "index": i, "gain_set": gi}))
    return _run_cases(cases, geometry=paper.GEOMETRY, dwell=paper.DWELL,
                      T_t=paper.T_T if T_t is None else T_t, horizon=horizon,
                      use_certificates=use_certificates, time_limit=time_limit)
