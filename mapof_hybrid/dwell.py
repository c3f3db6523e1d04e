"""Dwell times of Theorem 1 and Corollary 1, the exit time T_t and T_in (Eq. 26-28, 37, 43).

Every formula is a pure function of the constants ``a``, ``alpha^-``, ``alpha^+``
(Eq. 24), typed from the paper; :func:`dwell_report` evaluates them for one set of
gains under several readings of the constants (:mod:`mapof_hybrid.expbounds`).

Times in seconds, distances in metres, rates in 1/s. ``math.inf`` is allowed for
``a`` (no finite transient constant) and propagates; ``alpha^- <= 0`` (no decay
certified) gives ``math.inf``.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (25)-(28), (37), (42)-(43).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .errors import ParameterError
from .params import Gains, Geometry

__all__ = [
    "DwellReport",
    "DwellValues",
    "T_D1_bound",
    "T_D2_corollary",
    "T_D2_theorem",
    "T_in_bound",
    "T_t_bound",
    "dwell_report",
    "dwell_values",
]


def _num(name: str, v: float, *, allow_inf: bool = False) -> float:
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a real number, got {v!r}") from None
    if math.isnan(x) or (math.isinf(x) and not allow_inf):
        raise ParameterError(f"{name} must be finite, got {x!r}")
    return x


def _pos(name: str, v: float) -> float:
    x = _num(name, v)
    if x <= 0:
        raise ParameterError(f"{name} must be > 0, got {x!r}")
    return x


def _over(num: float, den: float) -> float:
    """``num / den`` with den <= 0 meaning no certified decay (inf)."""
    if den <= 0 or math.isinf(num):
        return math.inf
    return num / den


def T_t_bound(a: float, alpha_plus: float, r_m: float, mu: float) -> float:
    """Right-hand side of Eq. (26): ``(ln(r_m / mu) - a) / alpha^+``.

    Parameters
    ----------
    a : float
        Transient constant of Eq. (24) (may be inf: result -inf).
    alpha_plus : float
        Growth rate bound of mode 4, > 0.
    r_m : float
        Security radius, m.
    mu : float
        Minimum UAV-obstacle distance of Eq. (25), ``0 < mu < r_m``, m.

    Returns
    -------
    float
        May be <= 0: Eq. (26) then admits no ``T_t > 0``.

    Notes
    -----
    Eq. (25) ``e^{a + alpha^+ T_t} mu <= r_m`` is an *upper* bound on growth, so
    it bounds the exit time from below, not from above; see
    :func:`mode4_passage` and ``proofs/p07_exit_time.py``.
    """
    a_ = _num("a", a, allow_inf=True)
    ap = _pos("alpha_plus", alpha_plus)
    r = _pos("r_m", r_m)
    m = _pos("mu", mu)
    if m >= r:
        raise ParameterError(f"mu must satisfy 0 < mu < r_m (Eq. 26), got mu={m!r}, r_m={r!r}")
    if math.isinf(a_):
        return -math.inf
    return (math.log(r / m) - a_) / ap


def T_D1_bound(a: float, alpha_minus: float, rho: float) -> float:
    """Eq. (27): ``T_D1 >= (a + rho) / alpha^-``."""
    a_ = _num("a", a, allow_inf=True)
    am = _num("alpha_minus", alpha_minus)
    r = _pos("rho", rho)
    return _over(a_ + r, am)


def T_D2_theorem(
    a: float, alpha_minus: float, alpha_plus: float, T_t: float, rho: float
) -> float:
    """Eq. (28), Theorem 1: ``T_D2 >= (2a + alpha^+ T_t + rho) / alpha^-``."""
    a_ = _num("a", a, allow_inf=True)
    am = _num("alpha_minus", alpha_minus)
    ap = _num("alpha_plus", alpha_plus)
    tt = _num("T_t", T_t, allow_inf=True)
    r = _pos("rho", rho)
    return _over(2 * a_ + ap * tt + r, am)


def T_D2_corollary(
    a: float, alpha_minus: float, alpha_plus: float, T_t: float, rho: float
) -> float:
    """Eq. (37), Corollary 1: ``T_D2 >= (3a + alpha^+ T_t + rho) / alpha^-``.

    The corollary also asks ``0 < rho < a``; that side condition is reported by
    :func:`dwell_report`, not enforced here.
    """
    a_ = _num("a", a, allow_inf=True)
    am = _num("alpha_minus", alpha_minus)
    ap = _num("alpha_plus", alpha_plus)
    tt = _num("T_t", T_t, allow_inf=True)
    r = _pos("rho", rho)
    return _over(3 * a_ + ap * tt + r, am)


def T_in_bound(a: float, alpha_minus: float, d_in: float, dist_pin_g1: float) -> float:
    """Eq. (43): ``T_in <= (a - ln(1 - d_in / ||p_in - g_1*||)) / alpha^-``.

    Parameters
    ----------
    a, alpha_minus : float
    d_in : float
        Distance to cover to leave the repulsion zone, ``0 < d_in``, m.
    dist_pin_g1 : float
        ``||p_in - g_1*||``, m; Eq. (43) needs ``d_in < ||p_in - g_1*||``.
    """
    a_ = _num("a", a, allow_inf=True)
    am = _num("alpha_minus", alpha_minus)
    d = _pos("d_in", d_in)
    L = _pos("dist_pin_g1", dist_pin_g1)
    if d >= L:
        raise ParameterError(
            f"Eq. (43) needs d_in < ||p_in - g_1*||, got d_in={d!r} >= {L!r}"
        )
    return _over(a_ - math.log(1.0 - d / L), am)


@dataclass(frozen=True)
class DwellValues:
    """The constants and dwell times under one reading of Eq. (20)-(24).

    Attributes
    ----------
    label, method : str
        Which constants (see :data:`mapof_hybrid.expbounds.CONSTANT_LABELS`).
    a, alpha_minus, alpha_plus : float
        Eq. (24).
    T_t : float
        The T_t used: the one passed to :func:`dwell_report`, else Eq. (26).
    T_D1 : float
        Eq. (27).
    T_D2_theorem : float
        Eq. (28).
    T_D2_corollary : float
        Eq. (37).
    notes : tuple of str
        Side conditions that fail (``T_t <= 0``, ``rho >= a``, no decay ...).
    """

    label: str
    method: str
    a: float
    alpha_minus: float
    alpha_plus: float
    T_t: float
    T_D1: float
    T_D2_theorem: float
    T_D2_corollary: float
    notes: tuple[str, ...] = ()


@dataclass(frozen=True)
class DwellReport:
    """Dwell times for one set of gains under each reading of the constants.

    Attributes
    ----------
    gains : Gains
    geometry : Geometry
    rho, mu : float
    T_t_given : float or None
    by_label : dict of str -> DwellValues
        Keys ``"paper"``, ``"tight"``, ``"eigvec"``, ``"lognorm"``, ``"lyapunov"``
        (the last omitted, with a note, if its SDP fails).
    notes : tuple of str
    """

    gains: Gains
    geometry: Geometry
    rho: float
    mu: float
    T_t_given: float | None
    by_label: dict[str, DwellValues] = field(hash=False)
    notes: tuple[str, ...] = ()


def dwell_values(
    label: str,
    method: str,
    a: float,
    alpha_minus: float,
    alpha_plus: float,
    *,
    rho: float,
    r_m: float,
    mu: float,
    T_t: float | None = None,
) -> DwellValues:
    """Evaluate Eq. (26)-(28), (37) for given constants (pure, no matrices)."""
    notes: list[str] = []
    if T_t is None:
        if alpha_plus > 0:
            tt = T_t_bound(a, alpha_plus, r_m, mu)
            if tt <= 0:
                notes.append(
                    f"Eq. (26) gives T_t <= {tt:.4g} <= 0: no admissible T_t > 0"
                )
        else:
            tt = math.inf
            notes.append("alpha^+ <= 0: Eq. (26) undefined")
    else:
        tt = _pos("T_t", T_t)
    if alpha_minus <= 0:
        notes.append(f"alpha^- = {alpha_minus:.4g} <= 0: no decay certified, dwell = inf")
    if not rho < a:
        notes.append(f"Corollary 1 asks 0 < rho < a; here rho={rho:g}, a={a:.4g}")
    return DwellValues(
        label=label,
        method=method,
        a=a,
        alpha_minus=alpha_minus,
        alpha_plus=alpha_plus,
        T_t=tt,
        T_D1=T_D1_bound(a, alpha_minus, rho),
        T_D2_theorem=T_D2_theorem(a, alpha_minus, alpha_plus, tt, rho),
        T_D2_corollary=T_D2_corollary(a, alpha_minus, alpha_plus, tt, rho),
        notes=tuple(notes),
    )


def dwell_report(
    gains: Gains,
    geometry: Geometry,
    rho: float,
    mu: float,
    T_t: float | None = None,
    *,
    labels: tuple[str, ...] = ("paper", "tight", "eigvec", "lognorm", "lyapunov"),
) -> DwellReport:
    """T_t, T_D1, T_D2 (Theorem 1 and Corollary 1) under each reading of the constants.

    Parameters
    ----------
    gains : Gains
    geometry : Geometry
        Only ``r_m`` is used (Eq. 26).
    rho : float
        The margin rho > 0 of Eq. (27), (28), (37).
    mu : float
        Minimum distance of Eq. (25)-(26), m (Section V: 0.05).
    T_t : float, optional
        If given (Section V: 0.5 s), used in Eq. (28), (37) for every label;
        otherwise each label's own Eq. (26) value.
    labels : tuple of str
        Readings to compute; see :data:`mapof_hybrid.expbounds.CONSTANT_LABELS`.

    Returns
    -------
    DwellReport

    Raises
    ------
    ParameterError
        Non-positive ``rho`` or ``mu``, ``mu >= r_m``, non-positive ``T_t``.

    Examples
    --------
    >>> from mapof_hybrid import paper
    >>> r = dwell_report(paper.GAINS, paper.GEOMETRY, 0.1, 0.05, labels=("tight",))
    >>> sorted(r.by_label)
    ['tight']
    """
    from .errors import CertificateError
    from .expbounds import mode_constants

    rho_ = _pos("rho", rho)
    mu_ = _pos("mu", mu)
    if mu_ >= geometry.r_m:
        raise ParameterError(
            f"mu must satisfy 0 < mu < r_m (Eq. 26), got mu={mu_!r}, r_m={geometry.r_m!r}"
        )
    tt = None if T_t is None else _pos("T_t", T_t)
    out: dict[str, DwellValues] = {}
    notes: list[str] = []
    for lab in labels:
        try:
            mc = mode_constants(gains, lab)
        except CertificateError as exc:
            notes.append(f"{lab}: {exc}")
            continue
        out[lab] = dwell_values(
            lab, mc.method, mc.a, mc.alpha_minus, mc.alpha_plus,
            rho=rho_, r_m=geometry.r_m, mu=mu_, T_t=tt,
        )
    return DwellReport(gains, geometry, rho_, mu_, tt, out, tuple(notes))
