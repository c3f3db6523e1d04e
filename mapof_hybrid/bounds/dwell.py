"""Dwell times of Theorem 1 and Corollary 1, the exit time T_t and T_in (Eq. 26-28, 37, 43).

Every formula is a pure function of the constants ``a``, ``alpha^-``, ``alpha^+``
(Eq. 24), typed from the paper; :func:`dwell_report` evaluates them for one set of
gains under several readings of the constants (:mod:`mapof_hybrid.bounds.expbounds`).

The second half checks T_t itself: the exact mode-4 passage through the security
disk (:func:`mode4_passage`: exit time and minimum distance as functions of the
entry speed and angle), the critical entry speed on the stable manifold
(:func:`critical_speed`), and speed bounds from energy functions of modes 1-3.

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

from ..errors import ParameterError
from ..model.params import Gains, Geometry

__all__ = [
    "DwellReport",
    "Passage",
    "critical_speed",
    "energy_speed_bound",
    "entry_speed_for_exit_time",
    "radial_speed_for_min_distance",
    "mode1_max_speed_from_rest",
    "mode4_passage",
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


def _a(a: float) -> float:
    x = _num("a", a, allow_inf=True)
    if x == -math.inf:
        raise ParameterError("a must be finite or +inf (no finite transient constant), got -inf")
    return x


def _tt(T_t: float) -> float:
    x = _num("T_t", T_t, allow_inf=True)
    if not x > 0:
        raise ParameterError(f"T_t must be > 0 (Eq. 26 asks 0 < T_t), got {x!r}")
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
    a_ = _a(a)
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
    a_ = _a(a)
    am = _num("alpha_minus", alpha_minus)
    r = _pos("rho", rho)
    return _over(a_ + r, am)


def _T_D2(
    n_a: int, a: float, alpha_minus: float, alpha_plus: float, T_t: float, rho: float
) -> float:
    """``(n_a a + alpha^+ T_t + rho) / alpha^-``: Eq. (28) with n_a = 2, Eq. (37) with 3."""
    return _over(n_a * _a(a) + _num("alpha_plus", alpha_plus) * _tt(T_t) + _pos("rho", rho),
                 _num("alpha_minus", alpha_minus))


def T_D2_theorem(
    a: float, alpha_minus: float, alpha_plus: float, T_t: float, rho: float
) -> float:
    """Eq. (28), Theorem 1: ``T_D2 >= (2a + alpha^+ T_t + rho) / alpha^-``."""
    return _T_D2(2, a, alpha_minus, alpha_plus, T_t, rho)


def T_D2_corollary(
    a: float, alpha_minus: float, alpha_plus: float, T_t: float, rho: float
) -> float:
    """Eq. (37), Corollary 1: ``T_D2 >= (3a + alpha^+ T_t + rho) / alpha^-``.

    The corollary also asks ``0 < rho < a``; that side condition is reported by
    :func:`dwell_report`, not enforced here.
    """
    return _T_D2(3, a, alpha_minus, alpha_plus, T_t, rho)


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
    a_ = _a(a)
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
        Which constants (see :data:`mapof_hybrid.bounds.expbounds.CONSTANT_LABELS`).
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
    if tt > 0:
        td2 = T_D2_theorem(a, alpha_minus, alpha_plus, tt, rho)
        td2c = T_D2_corollary(a, alpha_minus, alpha_plus, tt, rho)
    else:
        td2 = td2c = math.inf
        notes.append("no admissible T_t > 0: T_D2 (Eq. 28, 37) not certified, set to inf")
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
        T_D2_theorem=td2,
        T_D2_corollary=td2c,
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
        Readings to compute; see :data:`mapof_hybrid.bounds.expbounds.CONSTANT_LABELS`.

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
    from ..errors import CertificateError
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


# ----------------------------------------------------------------- T_t itself (mode 4)
@dataclass(frozen=True)
class Passage:
    """One passage through the security disk under mode 4 alone (Eq. 8, F_4).

    Relative position ``z = xi - zeta`` obeys ``z'' = k_zeta z - k_d z'``; the UAV
    enters at ``|z| = r_m`` with speed ``speed`` at ``angle`` from the inward
    normal (0 = straight at the obstacle).

    Attributes
    ----------
    speed, angle : float
        Entry speed (m/s) and angle (rad).
    exit_time : float
        First ``t > 0`` with ``|z(t)| = r_m`` (``inf``: never, the entry is on the
        stable manifold and the UAV converges to the obstacle).
    min_distance : float
        ``min_t |z(t)|`` over the passage, m (0: it reaches the obstacle).
    t_min : float
        When the minimum is reached, s (``inf`` on the stable manifold).
    reaches_obstacle : bool
        Whether ``z(t) = 0`` for some finite ``t`` (a collision with the point
        obstacle) or asymptotically.
    """

    speed: float
    angle: float
    exit_time: float
    min_distance: float
    t_min: float
    reaches_obstacle: bool


def _mode4_eigs(gains: Gains) -> tuple[float, float]:
    h = 0.5 * gains.k_d
    s = math.sqrt(h * h + gains.k_zeta)
    return -h + s, -h - s


def critical_speed(gains: Gains, r_m: float) -> float:
    """Radial entry speed on the stable manifold of mode 4: ``r_m |lambda_-|``, m/s.

    ``lambda_- = -k_d/2 - sqrt(k_d^2/4 + k_zeta)`` is the stable eigenvalue of
    A_4, i.e. the paper's printed alpha_4 (Eq. 23). Entering straight at this
    speed the UAV converges to the obstacle and never leaves zone 4; faster, it
    reaches the obstacle in finite time.
    """
    r = _pos("r_m", r_m)
    return r * abs(_mode4_eigs(gains)[1])


def mode4_passage(gains: Gains, r_m: float, speed: float, angle: float = 0.0) -> Passage:
    """Exact exit time and minimum distance of one mode-4 passage (closed form + brentq).

    Parameters
    ----------
    gains : Gains
    r_m : float
        Security radius, m.
    speed : float
        Entry speed > 0, m/s.
    angle : float, default 0
        Angle between the entry velocity and the inward normal, ``0 <= angle < pi/2``.

    Returns
    -------
    Passage

    Notes
    -----
    ``z(t) = e^{l1 t} u + e^{l2 t} w`` with ``u = (v0 - l2 z0)/(l1 - l2)``,
    ``w = (l1 z0 - v0)/(l1 - l2)``. With ``X = e^{(l1 - l2) t}``,
    ``d|z|^2/dt`` has the sign of ``l1 |u|^2 X^2 + (l1 + l2) u.w X + l2 |w|^2``,
    a quadratic with exactly one positive root (``l2 < 0 < l1``): ``|z|`` falls
    to its minimum once and then grows, so the exit time is the unique root of
    ``|z(t)| = r_m`` after ``t_min``.

    Raises
    ------
    ParameterError
        Non-positive speed or radius, angle outside ``[0, pi/2)``.
    """
    from scipy.optimize import brentq

    r = _pos("r_m", r_m)
    v = _pos("speed", speed)
    th = _num("angle", angle)
    if not 0.0 <= th < 0.5 * math.pi:
        raise ParameterError(f"angle must be in [0, pi/2) (inward entry), got {th!r}")
    l1, l2 = _mode4_eigs(gains)
    z0 = (r, 0.0)
    v0 = (-v * math.cos(th), v * math.sin(th))
    den = l1 - l2
    u = ((v0[0] - l2 * z0[0]) / den, (v0[1] - l2 * z0[1]) / den)
    w = ((l1 * z0[0] - v0[0]) / den, (l1 * z0[1] - v0[1]) / den)
    uu = u[0] ** 2 + u[1] ** 2
    ww = w[0] ** 2 + w[1] ** 2
    uw = u[0] * w[0] + u[1] * w[1]
    if uu <= (1e-15 * r) ** 2:  # on the stable manifold
        return Passage(v, th, math.inf, 0.0, math.inf, True)
    qa, qb, qc = l1 * uu, (l1 + l2) * uw, l2 * ww
    X = (-qb + math.sqrt(qb * qb - 4 * qa * qc)) / (2 * qa)
    t_min = max(math.log(X) / den, 0.0) if X > 0 else 0.0

    def dist2(t: float) -> float:
        e1, e2 = math.exp(l1 * t), math.exp(l2 * t)
        return (e1 * u[0] + e2 * w[0]) ** 2 + (e1 * u[1] + e2 * w[1]) ** 2

    dmin = math.sqrt(max(dist2(t_min), 0.0))
    # collinear, opposite u and w with |w| > |u|: z passes through 0 at t_min
    cross = u[0] * w[1] - u[1] * w[0]
    hits = abs(cross) <= 1e-12 * math.sqrt(uu * ww) and uw < 0 and ww > uu
    if hits:
        dmin = 0.0
    hi = t_min + 1.0 / l1
    while dist2(hi) < r * r:
        hi = t_min + 2.0 * (hi - t_min)
    t_exit = brentq(lambda t: dist2(t) - r * r, t_min, hi, xtol=1e-14, rtol=1e-15)
    return Passage(v, th, float(t_exit), dmin, t_min, hits)


def mode1_max_speed_from_rest(gains: Gains, distance: float) -> float:
    """Exact maximum speed under mode 1 alone starting at rest ``distance`` from eta.

    From rest the motion stays on the line to the target: ``v(t) = k_eta d g(t)``
    with ``g`` the impulse response of ``s^2 + k_d s + k_eta``; its maximum is at
    ``g'(t) = 0`` (overdamped: ``t = ln(l2/l1)/(l1 - l2)``), computed here from
    the closed form, m/s.
    """
    d = _pos("distance", distance)
    h = 0.5 * gains.k_d
    disc = h * h - gains.k_eta
    if disc > 0:
        s = math.sqrt(disc)
        l1, l2 = -h + s, -h - s
        t = math.log(l2 / l1) / (l1 - l2)
        g = (math.exp(l1 * t) - math.exp(l2 * t)) / (l1 - l2)
    elif disc < 0:
        w = math.sqrt(-disc)
        t = math.atan2(w, h) / w
        g = math.exp(-h * t) * math.sin(w * t) / w
    else:
        t = 1.0 / h
        g = t * math.exp(-h * t)
    return gains.k_eta * d * g


def energy_speed_bound(
    gains: Gains, geometry: Geometry, distance_to_target: float, speed0: float = 0.0
) -> float:
    """Speed bound at the first entry into zone 4 from energy functions of modes 1-3, m/s.

    Assumes the route of a first approach: mode 1 from the start, then one
    avoidance mode (2 or 3) entered inside the detection disk, then zone 4.
    ``E_1 = |xi'|^2/2 + k_eta |xi - eta|^2/2`` and
    ``E_g = |xi'|^2/2 + k_g |xi - g|^2/2`` are non-increasing along their modes
    (``E' = -k_d |xi'|^2``), and ``|xi - g| <= r_d + goal_offset`` inside the
    detection disk, so
    ``v^2 <= speed0^2 + k_eta d_0^2 + k_g (r_d + goal_offset)^2``.
    """
    d0 = _num("distance_to_target", distance_to_target)
    v0 = _num("speed0", speed0)
    if d0 < 0 or v0 < 0:
        raise ParameterError(
            f"distance_to_target and speed0 must be >= 0, got {d0!r}, {v0!r}"
        )
    R = geometry.r_d + geometry.goal_offset
    return math.sqrt(v0 * v0 + gains.k_eta * d0 * d0 + gains.k_g * R * R)


def radial_speed_for_min_distance(gains: Gains, r_m: float, mu: float) -> float:
    """Radial entry speed whose mode-4 passage comes exactly within ``mu`` of the obstacle.

    The radial minimum distance decreases from ``r_m`` (speed 0) to 0 (critical
    speed, :func:`critical_speed`); the root is found by brentq, m/s.
    """
    from scipy.optimize import brentq

    r = _pos("r_m", r_m)
    m = _pos("mu", mu)
    if m >= r:
        raise ParameterError(f"mu must satisfy 0 < mu < r_m, got mu={m!r}, r_m={r!r}")
    vc = critical_speed(gains, r)
    # the root is searched below (1 - 1e-12) vc, where the passage still keeps z_floor
    z_floor = mode4_passage(gains, r, vc * (1 - 1e-12)).min_distance
    if m <= z_floor:
        raise ParameterError(
            f"mu = {m!r} m is below the smallest clearance resolvable for these gains "
            f"({z_floor:.3g} m, entry at (1 - 1e-12) x the stable-manifold speed)"
        )
    return float(brentq(lambda v: mode4_passage(gains, r, v).min_distance - m,
                        1e-9 * vc, vc * (1 - 1e-12), xtol=1e-13, rtol=1e-15))


def entry_speed_for_exit_time(
    gains: Gains, r_m: float, T: float, angle: float = 0.0
) -> float:
    """Entry speed below the critical one whose mode-4 passage lasts exactly ``T`` s.

    Along a fixed angle the passage time grows with the entry speed (without
    bound as the speed approaches the stable manifold for ``angle = 0``); the
    root is found by brentq on ``(0, critical_speed)``, m/s.

    Raises
    ------
    ParameterError
        If no speed below the critical one gives a passage of ``T`` s.
    """
    from scipy.optimize import brentq

    r = _pos("r_m", r_m)
    T_ = _pos("T", T)
    vc = critical_speed(gains, r)
    lo, hi = 1e-9 * vc, vc * (1 - 1e-12)

    def g(v: float) -> float:
        return mode4_passage(gains, r, v, angle).exit_time - T_

    if g(lo) > 0 or g(hi) < 0:
        raise ParameterError(
            f"no entry speed below the critical {vc:.6g} m/s gives a passage of T={T_!r} s "
            f"at angle={angle!r}"
        )
    return float(brentq(g, lo, hi, xtol=1e-13, rtol=1e-15))
