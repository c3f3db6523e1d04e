"""Registry of the paper's checkable claims and their recomputation.

Each claim is a function registered with :func:`register` that returns a frozen
:class:`ClaimResult`. Statuses are computed from numbers: a printed value ``1.60``
is reproduced when a recomputation lies within half a unit of its last printed
digit (``+- 0.005``), see :func:`printed_tolerance`.

Other modules (e.g. the simulator's scenario claims) add theirs with::

    from mapof_hybrid.claims.registry import ClaimResult, Status, register

    @register("scenario1_t_avoid", "Section V-A")
    def _scenario1_t_avoid() -> ClaimResult: ...

and :func:`check_claims` picks them up once their module is imported (list the
module in :data:`PLUGIN_MODULES` so the CLI imports it).

References
----------
Archila, Vande Wouwer, Schiffer; every claim cites its equation or section.
"""

from __future__ import annotations

import functools
import importlib
import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from decimal import Decimal
from enum import Enum
from typing import Any

import numpy as np

from ..errors import MapofError, ParameterError
from ..model import paper
from ..model.params import Mode

__all__ = [
    "PLUGIN_MODULES",
    "ClaimResult",
    "Status",
    "check_claims",
    "claim_ids",
    "implied_constants",
    "printed_tolerance",
    "register",
    "status_from_readings",
]


class Status(str, Enum):
    """Outcome of checking one claim."""

    REPRODUCED = "reproduced"
    NOT_REPRODUCED = "not_reproduced"
    AMBIGUOUS = "ambiguous"
    NOT_CHECKABLE = "not_checkable"


@dataclass(frozen=True)
class ClaimResult:
    """One claim of the paper, its recomputation and the verdict.

    Attributes
    ----------
    id : str
    equation : str
        Where the claim is made (``"Eq. (27), Section V"``).
    paper_value : Any
        As printed (number, or a short text for qualitative claims).
    recomputed : Any
        Number, or dict label -> number for several readings.
    status : Status
    explanation : str
        What was computed and why the status follows, for a reviewer.
    """

    id: str
    equation: str
    paper_value: Any
    recomputed: Any
    status: Status
    explanation: str

    def as_dict(self) -> dict[str, Any]:
        """The JSON record of ``check-paper --json``."""
        return {
            "id": self.id,
            "paper_value": self.paper_value,
            "recomputed": self.recomputed,
            "status": self.status.value,
            "equation": self.equation,
            "explanation": self.explanation,
        }


@dataclass(frozen=True)
class _Entry:
    id: str
    equation: str
    func: Callable[[], ClaimResult] = field(compare=False)


_REGISTRY: dict[str, _Entry] = {}

#: Modules that register further claims when imported (the simulator's scenario
#: claims, the falsifier's collision-avoidance claim); :func:`check_claims` imports them.
PLUGIN_MODULES: tuple[str, ...] = (
    "mapof_hybrid.claims.scenarios",
    "mapof_hybrid.claims.safety",
    "mapof_hybrid.claims.requirements",  # last: it re-registers the behavioural claims
)


def register(
    claim_id: str, equation: str, *, replace: bool = False
) -> Callable[[Callable[[], ClaimResult]], Callable[[], ClaimResult]]:
    """Decorator adding a claim-check function to the registry.

    ``replace=True`` swaps the check of a registered id (keeping its place in the
    order): a plugin that decides a claim another way (the STL requirements of
    :mod:`~mapof_hybrid.claims.requirements`).

    Raises
    ------
    ParameterError
        If ``claim_id`` is already registered (and ``replace`` is False), or ``replace``
        is True and it is not.
    """
    def deco(func: Callable[[], ClaimResult]) -> Callable[[], ClaimResult]:
        if replace and claim_id not in _REGISTRY:
            raise ParameterError(f"claim id {claim_id!r} is not registered: nothing to replace")
        if claim_id in _REGISTRY and not replace:
            raise ParameterError(f"claim id {claim_id!r} is already registered")
        _REGISTRY[claim_id] = _Entry(claim_id, equation, func)
        return func

    return deco


def claim_ids() -> list[str]:
    """Registered ids in registration order."""
    return list(_REGISTRY)


def _load_plugins() -> None:
    # plugins ship with the package: a failing import is a bug and must be loud
    for name in PLUGIN_MODULES:
        importlib.import_module(name)


def check_claims(ids: Iterable[str] | None = None) -> list[ClaimResult]:
    """Run the registered claim checks (all, or those in ``ids``).

    A check that raises a :class:`MapofError` becomes a ``not_checkable``
    result carrying the message, so one broken check never hides the others.

    Raises
    ------
    ParameterError
        Unknown id.
    """
    _load_plugins()
    wanted = list(_REGISTRY) if ids is None else list(ids)
    out: list[ClaimResult] = []
    for cid in wanted:
        if cid not in _REGISTRY:
            raise ParameterError(f"unknown claim id {cid!r}; known: {claim_ids()}")
        e = _REGISTRY[cid]
        try:
            out.append(e.func())
        except MapofError as exc:
            out.append(ClaimResult(cid, e.equation, None, None, Status.NOT_CHECKABLE,
                                   f"check failed: {exc}"))
    return out


# --------------------------------------------------------------------------- helpers
def printed_tolerance(printed: str) -> float:
    """Half a unit of the last printed digit: ``"1.60" -> 0.005``, ``"0.5" -> 0.05``."""
    try:
        d = Decimal(printed.strip())
    except Exception:
        raise ParameterError(f"printed value must be a decimal numeral, got {printed!r}") from None
    exp = d.as_tuple().exponent
    if not isinstance(exp, int):
        raise ParameterError(f"printed value must be finite, got {printed!r}")
    return 0.5 * 10.0**exp


def status_from_readings(
    printed: str, values: dict[str, float], primary: str = "paper"
) -> Status:
    """``reproduced`` if the primary reading rounds to the printed value, ``ambiguous``
    if only another reading does, ``not_reproduced`` otherwise."""
    p, tol = float(printed), printed_tolerance(printed)

    def ok(v: float) -> bool:
        return math.isfinite(v) and abs(v - p) <= tol * (1 + 1e-9)

    if primary in values and ok(values[primary]):
        return Status.REPRODUCED
    if any(ok(v) for v in values.values()):
        return Status.AMBIGUOUS
    return Status.NOT_REPRODUCED


def _r(x: float, n: int = 4) -> float:
    return float(round(x, n)) if math.isfinite(x) else x


def _scenario1_points() -> dict[str, np.ndarray]:
    from ..model.geometry import virtual_goals

    eta = paper.SCENARIO_1.eta
    zeta = paper.SCENARIO_1.zetas[0]
    g1, g2 = virtual_goals(zeta, eta, paper.GEOMETRY)
    return {"eta": eta, "zeta": zeta, "g1": g1, "g2": g2}


def implied_constants(
    T_D1: float = paper.DWELL.T_D1,
    T_D2: float = paper.DWELL.T_D2,
    T_t: float = paper.T_T,
    rho: float = paper.RHO,
    alpha_minus: float | None = None,
) -> dict[str, float]:
    """Constants that would reproduce the printed dwell times exactly.

    With ``alpha^-`` fixed (default: Eq. 21 at the paper's gains), Eq. (27)
    gives ``a``; then Eq. (28) or Eq. (37) with the printed ``T_t`` gives
    ``alpha^+``, and Eq. (26) is evaluated at those. Solving Eq. (26)-(28) (or
    (26), (27), (37)) as equalities for all three unknowns is also reported.
    """
    from ..bounds.expbounds import paper_rates

    am = alpha_minus if alpha_minus is not None else paper_rates(paper.GAINS)[Mode.AVOID_1]
    L = math.log(paper.GEOMETRY.r_m / paper.MU_MIN)
    a = T_D1 * am - rho
    ap_thm = (T_D2 * am - 2 * a - rho) / T_t
    ap_cor = (T_D2 * am - 3 * a - rho) / T_t
    # all three as equalities: Eq. (26) a + alpha^+ T_t = L
    am_thm = L / (T_D2 - T_D1)
    am_cor = (L - rho) / (T_D2 - 2 * T_D1)
    a_thm, a_cor = T_D1 * am_thm - rho, T_D1 * am_cor - rho
    return {
        "alpha_minus": am,
        "a_from_T_D1": a,
        "alpha_plus_from_T_D2_theorem": ap_thm,
        "alpha_plus_from_T_D2_corollary": ap_cor,
        "T_t_eq26_at_theorem_constants": (L - a) / ap_thm,
        "T_t_eq26_at_corollary_constants": (L - a) / ap_cor,
        "all_equalities_theorem_alpha_minus": am_thm,
        "all_equalities_theorem_a": a_thm,
        "all_equalities_theorem_alpha_plus": (L - a_thm) / T_t,
        "all_equalities_corollary_alpha_minus": am_cor,
        "all_equalities_corollary_a": a_cor,
        "all_equalities_corollary_alpha_plus": (L - a_cor) / T_t,
    }


@functools.lru_cache(maxsize=4)
def _report(T_t: float | None) -> dict[str, Any]:
    """The paper's-gains dwell report, cached: several claims read it (and it solves SDPs)."""
    from ..bounds.dwell import dwell_report

    r = dwell_report(paper.GAINS, paper.GEOMETRY, paper.RHO, paper.MU_MIN, T_t=T_t)
    return r.by_label


# --------------------------------------------------------------------------- claims
@register("modes_hurwitz", "Eq. (17), Section III-E")
def _modes_hurwitz() -> ClaimResult:
    from ..model.modes import is_hurwitz, mode_matrices

    As = mode_matrices(paper.GAINS)
    eig = {int(m): sorted(np.linalg.eigvals(A).real.round(6).tolist()) for m, A in As.items()}
    hurwitz = {int(m): is_hurwitz(A) for m, A in As.items()}
    ok = hurwitz == {1: True, 2: True, 3: True, 4: False}
    return ClaimResult(
        "modes_hurwitz", "Eq. (17), Section III-E",
        "A_1, A_2, A_3 Hurwitz; A_4 unstable",
        {"hurwitz": hurwitz, "eigenvalues": eig},
        Status.REPRODUCED if ok else Status.NOT_REPRODUCED,
        "Eigenvalues at the paper's gains. For all positive gains: the characteristic "
        "polynomial s^2 + k_d s + k (k = k_eta, k_g) has positive coefficients, hence is "
        "Hurwitz, and s^2 + k_d s - k_zeta has roots of opposite sign (product -k_zeta < 0): "
        "A_4 is a saddle (proofs/p03_hurwitz_saddle.py).",
    )


@register("distinct_eigenvalues", "Section IV-B, before Eq. (20)")
def _distinct_eigenvalues() -> ClaimResult:
    from ..model.params import Gains

    g = Gains(k_eta=4.0, k_zeta=20.0, k_d=4.0, k_g=1.9)  # k_d^2 = 4 k_eta
    lam = np.linalg.eigvals(np.array([[0.0, 1.0], [-g.k_eta, -g.k_d]]))
    return ClaimResult(
        "distinct_eigenvalues", "Section IV-B, before Eq. (20)",
        "A_1, A_2, A_3 have 2 distinct eigenvalues for any choice of gains",
        {"counterexample_k_eta": 4.0, "counterexample_k_d": 4.0,
         "eigenvalues": sorted(lam.real.round(8).tolist())},
        Status.NOT_REPRODUCED if abs(lam[0] - lam[1]) < 1e-6 else Status.REPRODUCED,
        "False in general: k_d^2 = 4 k_eta (or 4 k_g) gives a double eigenvalue -k_d/2 with "
        "a Jordan block, e.g. k_eta = k_d = 4. Eq. (20) still holds for every rate "
        "alpha_i < k_d/2 but not at alpha_i = k_d/2 (t e^{-k_d t/2} growth). At the paper's "
        "gains the eigenvalues are distinct.",
    )


@register("eq22_bound_valid", "Eq. (22)-(23)")
def _eq22_bound_valid() -> ClaimResult:
    from ..bounds.expbounds import paper_rates, transient_bound
    from ..model.modes import block_matrix

    a4 = paper_rates(paper.GAINS)[Mode.REPULSION]
    tb = transient_bound(block_matrix(paper.GAINS, Mode.REPULSION), a4)
    return ClaimResult(
        "eq22_bound_valid", "Eq. (22)-(23)",
        "a finite a_4 exists with ||e^{A_4 t}|| <= e^{a_4 + alpha_4 t}, alpha_4 of Eq. (23)",
        {"alpha_4_eq23": _r(a4, 6), "a_4_exact": _r(tb.a, 6)},
        Status.REPRODUCED if math.isfinite(tb.a) else Status.NOT_REPRODUCED,
        "Any rate at or above the growth rate admits a finite constant; alpha_4 of Eq. (23) "
        f"= {a4:.6f} exceeds the growth rate, and the exact smallest a_4 is {tb.a:.6f}.",
    )


@register("alpha_4", "Eq. (23)")
def _alpha_4() -> ClaimResult:
    from ..bounds.expbounds import paper_rates, spectral_abscissa
    from ..model.modes import block_matrix

    printed = paper_rates(paper.GAINS)[Mode.REPULSION]
    growth = spectral_abscissa(block_matrix(paper.GAINS, Mode.REPULSION))
    tol = 1e-9 * max(1.0, abs(growth))
    return ClaimResult(
        "alpha_4", "Eq. (23)",
        {"alpha_4 = max|Re lambda(A_4)|": _r(printed, 6)},
        {"growth_rate_of_exp(A_4 t)": _r(growth, 6), "stable_eigenvalue": _r(-printed, 6)},
        Status.REPRODUCED if abs(printed - growth) <= tol else Status.NOT_REPRODUCED,
        "Eq. (23) takes max |Re| over both eigenvalues -k_d/2 +- sqrt(k_d^2/4 + k_zeta); for "
        "the saddle A_4 that is the magnitude of the stable eigenvalue "
        f"({printed:.6f}), not the growth rate of e^{{A_4 t}}, which is the positive "
        f"eigenvalue {growth:.6f} = -k_d/2 + sqrt(k_d^2/4 + k_zeta). Eq. (22) stays true "
        "with the larger rate (see eq22_bound_valid) but it is not the growth rate, and "
        "it changes T_t (Eq. 26) and T_D2 (Eq. 28, 37).",
    )


@register("shared_rate", "Eq. (20), (24), (31)-(35)")
def _shared_rate() -> ClaimResult:
    from ..bounds.expbounds import mode_constants

    paper_c = mode_constants(paper.GAINS, "paper")
    tight = mode_constants(paper.GAINS, "tight")
    a1_own = paper_c.bounds[Mode.ATTRACTION].a
    a1_shared = tight.bounds[Mode.ATTRACTION].a
    return ClaimResult(
        "shared_rate", "Eq. (20), (24), (31)-(35)",
        "a = max a_i with a_i at each mode's own rate alpha_i",
        {"a_1_at_alpha_1": _r(a1_own), "a_1_at_alpha_minus": _r(a1_shared),
         "a_paper_reading": _r(paper_c.a), "a_shared_rate": _r(tight.a)},
        Status.AMBIGUOUS if a1_shared < a1_own else Status.REPRODUCED,
        "The proof only uses ||e^{A_i t}|| <= e^{a - alpha^- t} for every stable mode (one "
        "rate alpha^- = min alpha_i). Bounding mode 1 at its own faster rate alpha_1 "
        f"needs a_1 = {a1_own:.4f}; at the shared rate alpha^- it needs only "
        f"{a1_shared:.4f}. So a = max a_i of Eq. (24) is larger than needed when each a_i "
        "is taken at its own alpha_i; the paper does not say which a_i it used.",
    )


def _dwell_claim(cid: str, eq: str, printed: str, attr: str, T_t: float | None,
                 extra: str) -> ClaimResult:
    by = _report(T_t)
    vals = {lab: float(getattr(v, attr)) for lab, v in by.items()}
    st = status_from_readings(printed, vals)
    tol = printed_tolerance(printed)
    rec = {lab: _r(v) for lab, v in vals.items()}
    match = [lab for lab, v in vals.items() if abs(v - float(printed)) <= tol]
    return ClaimResult(
        cid, eq, float(printed), rec, st,
        f"Recomputed under each reading of the constants (labels: see "
        f"mapof_hybrid.bounds.expbounds.CONSTANT_LABELS); reproduced means within +-{tol:g} of "
        f"the printed {printed} under the paper's reading, ambiguous if only another "
        f"reading matches (matching: {match or 'none'}). {extra}",
    )


@register("T_t", "Eq. (25)-(26), Section V")
def _T_t() -> ClaimResult:
    from ..bounds.dwell import mode4_passage, radial_speed_for_min_distance

    res = _dwell_claim(
        "T_t", "Eq. (25)-(26), Section V", "0.5", "T_t", None,
        "Values are the right-hand side of Eq. (26) with mu = 0.05 m, r_m = 3 m.",
    )
    v = radial_speed_for_min_distance(paper.GAINS, paper.GEOMETRY.r_m, paper.MU_MIN)
    p = mode4_passage(paper.GAINS, paper.GEOMETRY.r_m, v)
    rec = dict(res.recomputed)
    rec["exact_passage_time_radial_mu_5cm"] = _r(p.exit_time)
    return ClaimResult(
        res.id, res.equation, res.paper_value, rec, res.status,
        res.explanation + " Eq. (25) bounds growth from above, so it bounds the exit time "
        "from below, not above. The exact mode-4 passage that comes within 5 cm of the "
        f"obstacle (radial entry at {v:.3f} m/s) lasts {p.exit_time:.3f} s.",
    )


@register("T_t_bounded", "Eq. (25)-(26), proof of Theorem 1")
def _T_t_bounded() -> ClaimResult:
    from ..bounds.dwell import critical_speed, mode4_passage

    vc = critical_speed(paper.GAINS, paper.GEOMETRY.r_m)
    times = {f"{s:g}": _r(mode4_passage(paper.GAINS, paper.GEOMETRY.r_m, s * vc).exit_time)
             for s in (0.5, 0.9, 0.99, 0.9999)}
    return ClaimResult(
        "T_t_bounded", "Eq. (25)-(26), proof of Theorem 1",
        "every activation of mode 4 lasts at most T_t",
        {"critical_radial_speed_m_per_s": _r(vc), "exit_time_at_fraction_of_critical": times},
        Status.NOT_REPRODUCED if max(times.values()) > paper.T_T else Status.REPRODUCED,
        "Mode 4 is a saddle: a radial entry at r_m |lambda_-| = "
        f"{vc:.4f} m/s lies on its stable manifold and converges to the obstacle (never "
        "leaves zone 4); faster radial entries reach the obstacle in finite time. The exit "
        "time grows without bound as the entry speed approaches that value, so no T_t "
        "bounds every activation; a bound needs a bound on the entry speed "
        "(mapof_hybrid.bounds.dwell.energy_speed_bound, proofs/p07_exit_time.py).",
    )


@register("T_D1", "Eq. (27), Section V")
def _T_D1() -> ClaimResult:
    return _dwell_claim("T_D1", "Eq. (27), Section V", "1.60", "T_D1", paper.T_T,
                        "rho = 0.1.")


@register("T_D2", "Eq. (28) / Eq. (37), Section V")
def _T_D2() -> ClaimResult:
    by = _report(paper.T_T)
    vals: dict[str, float] = {}
    for lab, v in by.items():
        vals[f"{lab}/theorem"] = v.T_D2_theorem
        vals[f"{lab}/corollary"] = v.T_D2_corollary
    primary = {"paper": vals["paper/theorem"]}
    st = status_from_readings("6.25", {**primary, **vals})
    return ClaimResult(
        "T_D2", "Eq. (28) / Eq. (37), Section V", 6.25,
        {k: _r(v) for k, v in vals.items()}, st,
        "T_D2 with the printed T_t = 0.5 s and rho = 0.1, by Theorem 1 (Eq. 28) and by "
        "Corollary 1 (Eq. 37); Section V does not say which. Reproduced means within "
        "+-0.005 under the paper's reading; ambiguous if only another reading matches.",
    )


@register("dwell_constants_consistent", "Eq. (26)-(28), (37), Section V")
def _dwell_constants_consistent() -> ClaimResult:
    from ..bounds.expbounds import mode_constants

    imp = implied_constants()
    a_need = imp["a_from_T_D1"]
    tol_a = printed_tolerance("1.60") * imp["alpha_minus"]
    cands: dict[str, float] = {}
    for lab in ("paper", "tight", "eigvec", "lyapunov"):
        try:
            mc = mode_constants(paper.GAINS, lab)
        except MapofError:
            continue
        cands[f"{lab}: a"] = mc.a
        for m, b in mc.bounds.items():
            cands[f"{lab}: a_{int(m)}"] = b.a
    hits = [k for k, v in cands.items() if abs(v - a_need) <= tol_a]
    return ClaimResult(
        "dwell_constants_consistent", "Eq. (26)-(28), (37), Section V",
        {"T_t": 0.5, "T_D1": 1.60, "T_D2": 6.25, "rho": 0.1},
        {"implied": {k: _r(v) for k, v in imp.items()},
         "candidate_a": {k: _r(v) for k, v in cands.items()}, "matches": hits},
        Status.AMBIGUOUS if hits else Status.NOT_REPRODUCED,
        f"T_D1 = 1.60 with alpha^- = {imp['alpha_minus']:.6f} needs a = {a_need:.4f} "
        f"(+-{tol_a:.4f}); then T_D2 = 6.25 and T_t = 0.5 need alpha^+ = "
        f"{imp['alpha_plus_from_T_D2_theorem']:.4f} (Eq. 28) or "
        f"{imp['alpha_plus_from_T_D2_corollary']:.4f} (Eq. 37), neither the growth rate "
        "2.7924 nor Eq. (23)'s 7.1624, and Eq. (26) at those constants gives T_t = "
        f"{imp['T_t_eq26_at_theorem_constants']:.3f} / "
        f"{imp['T_t_eq26_at_corollary_constants']:.3f}, not 0.5. No transient constant "
        "computed here (exact, eigenvector, Lyapunov; per mode or max) equals the needed a"
        + (f" except {hits}." if hits else "."),
    )


@register("lemma1_equilibrium", "Eq. (19), Lemma 1")
def _lemma1_equilibrium() -> ClaimResult:
    from ..model.modes import closed_loop_modes

    pts = _scenario1_points()
    modes = closed_loop_modes(paper.GAINS, pts["eta"], pts["zeta"], pts["g1"], pts["g2"])
    centers = {Mode.ATTRACTION: pts["eta"], Mode.AVOID_1: pts["g1"],
               Mode.AVOID_2: pts["g2"], Mode.REPULSION: pts["zeta"]}
    printed = {m: np.concatenate([np.zeros(2), pts["eta"] - c]) for m, c in centers.items()}
    swapped = {m: np.concatenate([pts["eta"] - c, np.zeros(2)]) for m, c in centers.items()}
    ok_printed = all(np.allclose(modes[m].x_eq, printed[m]) for m in Mode)
    ok_swapped = all(np.allclose(modes[m].x_eq, swapped[m]) for m in Mode)
    return ClaimResult(
        "lemma1_equilibrium", "Eq. (19), Lemma 1",
        "x^{p*} = [0_2; eta - c_p] (c_p = eta, g_1*, g_2*, zeta)",
        {f"x^{int(m)}*": (modes[m].x_eq.round(6) + 0.0).tolist() for m in Mode},
        Status.REPRODUCED if ok_printed else Status.NOT_REPRODUCED,
        "-A_p^{-1} b_p at Scenario 1 (virtual goals from mapof_hybrid.model.geometry). With "
        "x = [x_1; x_2] the equilibria are [eta - c_p; 0_2] (position error eta - c_p, zero "
        "velocity): Eq. (19) prints the blocks in the wrong order"
        + (" (the swapped order matches exactly)." if ok_swapped else ".")
        + " The positions named in the text (target, virtual goals, obstacle) are right.",
    )


@register("lemma1_goals_in_zone1", "Lemma 1, proof, first bullet")
def _lemma1_goals_in_zone1() -> ClaimResult:
    from ..model.geometry import Reading, virtual_goals, zone_of

    eta, zeta = paper.SCENARIO_1.eta, paper.SCENARIO_1.zetas[0]
    zones: dict[str, list[int]] = {}
    for rd in Reading:
        g1, g2 = virtual_goals(zeta, eta, paper.GEOMETRY, rd)
        zones[rd.value] = [int(zone_of(g, zeta, eta, paper.GEOMETRY, rd)) for g in (g1, g2)]
    ok = all(z == [1, 1] for z in zones.values())
    return ClaimResult(
        "lemma1_goals_in_zone1", "Lemma 1, proof, first bullet",
        "g_1*, g_2* (x^{2*}, x^{3*}) belong to subregion 1",
        {"zones_of_g1_g2": zones},
        Status.REPRODUCED if ok else Status.NOT_REPRODUCED,
        "Zone of each virtual goal for Scenario 1 under both readings of the partition "
        "(mapof_hybrid.model.geometry). Checked for this geometry only; the paper gives no "
        "general argument, and x^{2*}, x^{3*} must be read with the corrected block order.",
    )


@register("lemma1_obstacle_equilibrium", "Lemma 1, proof, second bullet")
def _lemma1_obstacle() -> ClaimResult:
    from ..bounds.dwell import critical_speed, mode4_passage

    vc = critical_speed(paper.GAINS, paper.GEOMETRY.r_m)
    p = mode4_passage(paper.GAINS, paper.GEOMETRY.r_m, vc)
    return ClaimResult(
        "lemma1_obstacle_equilibrium", "Lemma 1, proof, second bullet",
        "x^{4*} (UAV at the obstacle) is not admissible: the UAV cannot start there",
        {"critical_radial_speed_m_per_s": _r(vc), "exit_time": p.exit_time},
        Status.AMBIGUOUS if p.reaches_obstacle else Status.REPRODUCED,
        "x^{4*} is an equilibrium of the closed loop (mode 4 is active at xi = zeta, and "
        "the velocity is 0). Excluding it because the UAV does not *start* there does not "
        "exclude trajectories that *converge* to it: a radial entry into zone 4 at "
        f"{vc:.4f} m/s lies on the stable manifold of this saddle and tends to the "
        "obstacle. 'Admissible' is not defined in the paper.",
    )


@register("theorem1_sum_eq33", "Eq. (33)")
def _sum_eq33() -> ClaimResult:
    rho, k = paper.RHO, 12
    lhs = sum(math.exp(-(k - i) * rho / 2) for i in range(1, k))
    rhs = (math.exp(-(k - 1) * rho / 2) - 1) / (1 - math.exp(rho / 2))
    return ClaimResult(
        "theorem1_sum_eq33", "Eq. (33)",
        "sum_{i=1}^{k-1} e^{-(k-i) rho/2} = (e^{-(k-1) rho/2} - 1)/(1 - e^{rho/2})",
        {"lhs_k12": lhs, "rhs_k12": rhs},
        Status.REPRODUCED if math.isclose(lhs, rhs, rel_tol=1e-12) else Status.NOT_REPRODUCED,
        "Geometric sum; exact identity for all k in proofs/p05_theorem1.py.",
    )


@register("theorem1_conclusion", "Eq. (36), Theorem 1")
def _theorem1_conclusion() -> ClaimResult:
    pts = _scenario1_points()
    c = [pts["eta"], pts["g1"], pts["g2"], pts["zeta"]]
    delta = max(float(np.hypot(*(p - q))) for p in c for q in c)
    rho = paper.RHO
    C = 1.0 + 1.0 / (math.exp(rho / 2) - 1.0)  # limit k -> inf of Eq. (36)'s delta factor
    return ClaimResult(
        "theorem1_conclusion", "Eq. (36), Theorem 1",
        "the origin is a stable equilibrium point",
        {"delta_scenario1_m": _r(delta), "ultimate_bound_factor": _r(C),
         "bound_as_z0_to_0_m": _r(C * delta)},
        Status.NOT_REPRODUCED if C * delta > 0 else Status.REPRODUCED,
        "Eq. (36) bounds ||z(t_k)|| by e^{-k rho/2} ||z(t_0)|| + C delta with delta = sup "
        "||delta_k|| fixed by the geometry (not by the initial state): as ||z(t_0)|| -> 0 "
        f"the bound stays at C delta = {C * delta:.1f} m. That is boundedness at the "
        "switching instants, not Lyapunov stability of the origin, and it says nothing "
        "between switches. (Locally the origin is stable for another reason: near the "
        "target no obstacle is detected and only the Hurwitz mode 1 acts.)",
    )


@register("corollary1_premise_eq40", "Eq. (40)")
def _cor_premise() -> ClaimResult:
    # a window of k - i = 6 stable-to-stable switches: v = 6, q = 0
    v, q, n = 6, 0, 6
    return ClaimResult(
        "corollary1_premise_eq40", "Eq. (40)",
        "v(k,i) + q(k,i) <= (k-i)/3",
        {"counterexample": {"k_minus_i": n, "v": v, "q": q, "v_plus_q": v + q}},
        Status.NOT_REPRODUCED if v + q > n / 3 else Status.REPRODUCED,
        "The stated inequality has the wrong direction (6 stable activations: v + q = 6 > "
        "6/3), and bounding e^{-(v+q) rho} from above needs the reverse, v + q >= (k-i)/3, "
        "which does hold for windows of complete stable-unstable-stable groups "
        "(k - i = v + 3q). The sum itself is right (proofs/p06_corollary1.py).",
    )


@register("corollary1_constant_c", "Eq. (39), (41)")
def _cor_constant() -> ClaimResult:
    rho = paper.RHO
    from_39 = 2 * math.exp(-rho) + 1
    printed = math.exp(-2 * rho) + math.exp(-rho) + 1
    return ClaimResult(
        "corollary1_constant_c", "Eq. (39), (41)",
        {"c + 1 (Eq. 41)": _r(printed, 6)},
        {"2 e^{-rho} + 1 (Eq. 39)": _r(from_39, 6)},
        Status.NOT_REPRODUCED if not math.isclose(printed, from_39) else Status.REPRODUCED,
        "Eq. (39) ends with (sum + 2 e^{-rho} + 1) delta, but Eq. (41) uses c + 1 with "
        "c = e^{-2 rho} + e^{-rho}, which is smaller; the bound of Eq. (41) does not follow "
        "from Eq. (39) as written (c should be 2 e^{-rho}). Eq. (39) also writes products of "
        "exponents and alpha^- in place of alpha^+ in its third line (typos).",
    )


@register("T_in_algebra", "Eq. (42)-(43)")
def _T_in() -> ClaimResult:
    from ..bounds.dwell import T_in_bound

    a, am, d, L = 0.7, 0.49, 2.0, 5.0
    T = T_in_bound(a, am, d, L)
    resid = L * math.exp(a - am * T) - (L - d)
    return ClaimResult(
        "T_in_algebra", "Eq. (42)-(43)",
        "Eq. (43) solves Eq. (42) for T_in",
        {"residual_at_sample": resid},
        Status.REPRODUCED if abs(resid) < 1e-12 else Status.NOT_REPRODUCED,
        "Eq. (43) is Eq. (42) solved for T_in (here an upper bound on the crossing time: "
        "the upper bound on ||x|| of a stable mode guarantees progress, unlike Eq. 25). "
        "p_in, d_in are not given numerically in the paper, so T_in itself is not checkable.",
    )
