"""Dwell times side by side: the paper's formulas, tight constants, LMI certificates.

One pure function, :func:`compare_dwell_times`, computes what ``mapof-hybrid
certify``, ``reproduce`` and ``analyze`` show: for ``T_D1`` (Eq. 27) and ``T_D2``
(Eq. 28 / Eq. 37) the value of the paper's formula with the paper's constants
(Eq. 21-24), with the tight constants of :mod:`mapof_hybrid.bounds.expbounds`, and the
bracket ``[lower bound, certified]`` of the LMI certificates of
:mod:`mapof_hybrid.certify.lmi`, each certificate already re-verified without the solver.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (27), (28), (37); Geromel & Colaneri (2006);
Briat (2015) for the clock-dependent conditions.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ..errors import ParameterError
from ..model import paper
from ..model.params import Gains, Geometry, Mode, check_types

__all__ = ["DwellComparison", "compare_dwell_times"]


@dataclass(frozen=True)
class DwellComparison:
    """The ``T_D1`` / ``T_D2`` comparison.

    Attributes
    ----------
    gains : Gains
    T_t, T_D1_used : float
        Maximum time in mode 4 and the ``T_D1`` assumed by the ``T_D2`` certificate, s.
    rules : str
        Switching rules of the ``T_D2`` certificate (``"corollary1"``, ``"theorem1"``,
        ``"eq11"``).
    segments : int
    T_D1, T_D2 : dict
        Keys ``certified``, ``lower_bound``, ``method``, ``paper`` (formula with the
        paper's constants), ``theorem_tight`` (formula with tight constants),
        ``paper_printed``, ``formula``; ``T_D1`` also ``certified_pwl``, ``T_D2``
        also ``witness``.
    certificates : dict
        Serialised certificates (:meth:`DwellCertificate.to_dict`).
    """

    gains: Gains
    T_t: float
    T_D1_used: float
    rules: str
    segments: int
    T_D1: dict[str, Any]
    T_D2: dict[str, Any]
    certificates: dict[str, Any]

    def as_dict(self) -> dict[str, Any]:
        """The JSON record of ``certify --json``."""
        return {
            "gains": self.gains,
            "T_t": self.T_t,
            "rules": self.rules,
            "segments": self.segments,
            "T_D1": self.T_D1,
            "T_D2": self.T_D2,
            "certificates": self.certificates,
            "note": "certificates are for the 2x2 blocks of Eq. (17); DwellCertificate.kron(2) "
            "lifts them to the 4x4 modes (same inequalities, each eigenvalue twice)",
        }


#: Largest exponent kept by the certificates: ``e^{A_4 T_t}`` has norm up to
#: ``e^{a + alpha^+ T_t}``; beyond ~709 it overflows, and the margin leaves room for ``a``.
_MAX_EXPONENT = 600.0

#: Shortest time accepted for T_t and T_D1, s: the bisections work to 1e-4..1e-3 s, and
#: far shorter times only make exact arithmetic on ``1 / T`` overflow floating point.
_MIN_TIME = 1e-9


def _time(name: str, value: float) -> float:
    if isinstance(value, str | bytes | bool):
        raise ParameterError(f"{name} must be a time in s, got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a time in s, got {value!r}") from None
    if not (math.isfinite(v) and v > 0.0):
        raise ParameterError(f"{name} must be a finite time > 0 s, got {value!r}")
    if v < _MIN_TIME:
        raise ParameterError(f"{name} = {value!r} s is below the supported {_MIN_TIME:g} s "
                             "(the certificates resolve times to about 1e-4 s)")
    return v


def _length(name: str, value: float) -> float:
    if isinstance(value, str | bytes | bool):
        raise ParameterError(f"{name} must be a length in m, got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a length in m, got {value!r}") from None
    if not (math.isfinite(v) and v > 0.0):
        raise ParameterError(f"{name} must be a finite length > 0 m, got {value!r}")
    return v


def _check_growth(gains: Gains, T_t: float) -> None:
    """Refuse a ``T_t`` for which ``e^{A_4 T_t}`` (Eq. 22) is not a finite float."""
    from ..bounds.expbounds import spectral_abscissa
    from ..model.modes import block_matrix

    growth = spectral_abscissa(block_matrix(gains, Mode.REPULSION))
    if growth * T_t > _MAX_EXPONENT:
        raise ParameterError(
            f"T_t = {T_t!r} s is too long for these gains: mode 4 grows like "
            f"e^{{{growth:.4g} t}} (Eq. 22), so e^(A_4 T_t) overflows floating point; "
            f"T_t must be <= {_MAX_EXPONENT / growth:.4g} s"
        )


def compare_dwell_times(
    gains: Gains,
    geometry: Geometry | None = None,
    *,
    T_t: float | None = None,
    T_D1: float | None = None,
    segments: int = 16,
    rules: str = "corollary1",
    rho: float | None = None,
    mu: float | None = None,
    progress: Callable[[str], None] | None = None,
    route: str = "fast",
) -> DwellComparison:
    """Compute the comparison for any gains.

    Parameters
    ----------
    gains : Gains
    geometry : Geometry, optional
        Default the paper's (only ``r_m`` matters, through ``T_t`` of Eq. 26).
    T_t : float, optional
        Maximum time in mode 4, s; default the paper's 0.5 s (Section V).
    T_D1 : float, optional
        ``T_D1`` assumed by the ``T_D2`` certificate; default the printed 1.60 s.
    segments : int, default 16
        Pieces of the piecewise-linear ``P(tau)``.
    rules : {"corollary1", "theorem1", "eq11", "prompt", "prompt_eq11"}
    rho, mu : float, optional
        Margin ``rho`` and minimum distance ``mu`` of Eq. (26)-(28); default the
        paper's 0.1 and 0.05 m.
    progress : callable, optional
        Called with a one-line description after every bisection step.
    route : {"fast", "reference"}
        Solver route of the certificates (:data:`mapof_hybrid.certify.lmi.ROUTES`).

    Returns
    -------
    DwellComparison

    Raises
    ------
    CertificateError
        If a solver fails in a way the bisection cannot absorb.
    ParameterError
        Bad times, lengths, gains or geometry (wrong type), ``segments`` outside
        [1, 512], unknown ``rules`` or ``route``: all checked before the first stage.
    """
    from ..bounds.dwell import dwell_report
    from ..certify.certifier import ROUTES, check_segments
    from ..certify.lmi import min_dwell_time, min_recovery_dwell
    from ..certify.switching_graph import MAPOF_AUTOMATON_RULES
    from ..model.modes import block_matrix

    # every argument checked before the first (minutes-long) stage runs
    geometry = paper.GEOMETRY if geometry is None else geometry
    check_types(gains=(gains, Gains), geometry=(geometry, Geometry))
    segments = check_segments(segments)
    if rules not in MAPOF_AUTOMATON_RULES:
        raise ParameterError(f"rules must be one of {', '.join(map(repr, MAPOF_AUTOMATON_RULES))}"
                             f", got {rules!r}")
    if route not in ROUTES:
        raise ParameterError(f"route must be one of {ROUTES}, got {route!r}")
    if progress is not None and not callable(progress):
        raise ParameterError(f"progress must be callable or None, got {progress!r}")
    T_t = paper.T_T if T_t is None else _time("T_t", T_t)
    T_D1_used = paper.DWELL.T_D1 if T_D1 is None else _time("T_D1", T_D1)
    _check_growth(gains, T_t)
    rho = paper.RHO if rho is None else _length("rho", rho)
    mu = paper.MU_MIN if mu is None else _length("mu", mu)
    rep = dwell_report(gains, geometry, rho, mu, T_t=T_t).by_label
    pap, tig = rep.get("paper"), rep.get("tight")
    stable = {m: block_matrix(gains, m) for m in (1, 2, 3)}
    def tag(label: str) -> Callable[[str], None] | None:
        if progress is None:
            return None
        say = progress
        return lambda step: say(f"{label}: {step}")

    c1 = min_dwell_time(stable, method="expm", tol=1e-4, progress=tag("T_D1 expm"),
                        route=route)
    c1_pwl = min_dwell_time(stable, method="pwl", segments=segments, tol=1e-4, lower_bound=False,
                            progress=tag("T_D1 pwl"), route=route)
    c2 = min_recovery_dwell(gains, T_D1=T_D1_used, T_t=T_t, segments=segments, rules=rules,
                            progress=tag("T_D2"), route=route)
    eq = "T_D2_theorem" if rules == "theorem1" else "T_D2_corollary"
    return DwellComparison(
        gains=gains,
        T_t=T_t,
        T_D1_used=T_D1_used,
        rules=rules,
        segments=segments,
        T_D1={
            "certified": c1.value,
            "certified_pwl": c1_pwl.value,
            "lower_bound": c1.lower_bound,
            "method": "Geromel-Colaneri exp(A'T) P_j exp(AT) < P_i, modes 1-3, all switches",
            "paper": None if pap is None else pap.T_D1,
            "theorem_tight": None if tig is None else tig.T_D1,
            "paper_printed": paper.DWELL.T_D1,
            "formula": "Eq. (27)",
        },
        T_D2={
            "certified": c2.value,
            "lower_bound": c2.lower_bound,
            "method": f"clock-dependent piecewise-linear P(tau), {segments} segments, rules "
            f"{rules}, T_D1 = {T_D1_used:g} s, T_t = {T_t:g} s",
            "paper": None if pap is None else getattr(pap, eq),
            "theorem_tight": None if tig is None else getattr(tig, eq),
            "paper_printed": paper.DWELL.T_D2,
            "formula": "Eq. (28)" if rules == "theorem1" else "Eq. (37)",
            "witness": c2.witness,
        },
        certificates={"T_D1": c1.to_dict(), "T_D1_pwl": c1_pwl.to_dict(), "T_D2": c2.to_dict()},
    )
