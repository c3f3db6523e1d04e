"""What a dwell-time certificate says about the *affine* MAPOF system (Eq. 16, 29).

The modes of Eq. (16) have different equilibria ``x_p = -A_p^{-1} b_p`` (Eq. 19),
so in the coordinates ``z = x - x_sigma`` of Eq. (29) every switch is a jump
``z+ = z- + delta_k``, ``delta_k = x_{sigma(t_k^-)} - x_{sigma(t_k)}``. A certificate
for the linear part cannot give convergence to the origin; two honest statements:

* :func:`ultimate_bound` (practical stability): for every switching signal that
  obeys the certified rules, ``limsup ||x(t)||_2`` is at most a computed number.
  With ``w = sqrt(V)``: at a switch ``w+ <= w- + ||delta||_{P_dst(0)}`` (the jump
  LMI and the triangle inequality); during a visit of length ``>= c`` ``w`` shrinks
  by at least ``gamma = exp(-r c / 2)``, ``r`` the certified decay rate of ``V``
  (``r`` the largest with ``A'P + P A + dP/dtau <= -r P`` at every vertex; for
  ``"expm"`` certificates also ``gamma^2 <= lambda_max(P_i^{-1} E' P_j E)``). The
  worst case over the rules is the fixed point of ``W_m = max_e gamma_e W_src + d_e``.
  The numbers are computed in floating point from a verified certificate.
* :func:`target_basin` (convergence): an invariant sublevel set of mode 1's
  Lyapunov function whose positions stay at least ``r_d`` from every obstacle.
  A UAV in mode 1 inside it never detects an obstacle, so (Eq. 10, 11: zones 2-4
  lie within ``r_d`` of an obstacle) no switch happens and ``x -> 0``
  exponentially: it reaches the target. Checked in exact rational arithmetic.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (10), (11), (16)-(19), (29), (36), Lemma 1.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import CertificateError, ParameterError
from ..model.params import Gains
from .verify import DwellCertificate, FMat, is_positive_definite, to_fractions

__all__ = ["TargetBasin", "UltimateBound", "target_basin", "ultimate_bound"]

Array = NDArray[np.float64]


def _f(M: FMat) -> Array:
    return np.array([[float(v) for v in r] for r in M])


@dataclass(frozen=True)
class UltimateBound:
    """Result of :func:`ultimate_bound`.

    Attributes
    ----------
    state_bound : float
        ``limsup ||x(t)||_2`` over every signal obeying the rules (m, m/s mixed, as
        the state of Eq. 14).
    sqrtV_bound : dict of str -> float
        Worst-case ``sqrt(V)`` just after entering each location.
    contraction : dict of str -> float
        ``gamma_e`` per edge ``"src->dst"``.
    claim : str
    """

    state_bound: float
    sqrtV_bound: dict[str, float]
    contraction: dict[str, float]
    claim: str


def _max_affine_fixed_point(
    edges: Sequence[Any], names: list[str], gam: Mapping[str, float], d: Mapping[str, float],
    max_iter: int,
) -> dict[str, float]:
    """Least fixed point of ``W_m = max_{e: l -> m} gamma_e W_l + d_e`` by policy iteration.

    For a fixed choice of one in-edge per location the equation is linear,
    ``W = G W + d``; the choice is improved until no edge gives more. ``inf`` if a
    chosen cycle has gain ``>= 1`` (no contraction guaranteed on it).
    """
    idx = {m: i for i, m in enumerate(names)}
    into: dict[str, list[Any]] = {m: [e for e in edges if e.dst == m] for m in names}
    policy = {m: into[m][0] if into[m] else None for m in names}
    inf = {m: math.inf for m in names}
    for _ in range(max_iter):
        G = np.zeros((len(names), len(names)))
        b = np.zeros(len(names))
        for m, e in policy.items():
            if e is not None:
                k = f"{e.src}->{e.dst}"
                G[idx[m], idx[e.src]] = gam[k]
                b[idx[m]] = d[k]
        if float(np.max(np.abs(np.linalg.eigvals(G)))) >= 1.0 - 1e-15:
            return inf
        W = np.asarray(np.linalg.solve(np.eye(len(names)) - G, b), dtype=float)
        changed = False
        for m in names:
            for e in into[m]:
                k = f"{e.src}->{e.dst}"
                cur = policy[m]
                cur_v = -math.inf if cur is None else (
                    gam[f"{cur.src}->{m}"] * W[idx[cur.src]] + d[f"{cur.src}->{m}"]
                )
                if gam[k] * W[idx[e.src]] + d[k] > cur_v * (1 + 1e-12) + 1e-12:
                    policy[m], changed = e, True
        if not changed:
            return {m: float(W[idx[m]]) for m in names}
    return inf


def ultimate_bound(
    cert: DwellCertificate, equilibria: Mapping[int, ArrayLike], *, max_iter: int = 1000
) -> UltimateBound:
    """Ultimate bound on the state of the affine switched system under ``cert``'s rules.

    Parameters
    ----------
    cert : DwellCertificate
        Re-verified here first.
    equilibria : mapping mode -> (n,) array_like
        ``x_p`` of each mode (Eq. 19), in the certificate's coordinates (use
        ``cert.kron(2)`` for the 4-dimensional state of Eq. 14).

    Returns
    -------
    UltimateBound
        ``state_bound`` is ``inf`` when some cycle of the rules has no guaranteed
        contraction (every visit on it may be arbitrarily short).

    Raises
    ------
    ParameterError
        Missing mode or wrong dimension.
    CertificateError
        The certificate does not verify.
    """
    cert.verify()
    aut = cert.automaton
    n = len(next(iter(cert.A.values())))
    xs: dict[int, Array] = {}
    for loc in aut.locations:
        if loc.mode not in equilibria:
            raise ParameterError(f"equilibria lack mode {loc.mode}")
        x = np.asarray(equilibria[loc.mode], dtype=float)
        if x.shape != (n,) or not np.all(np.isfinite(x)):
            raise ParameterError(
                f"equilibrium of mode {loc.mode} must be finite of shape ({n},), got {x.shape}"
            )
        xs[loc.mode] = x
    from scipy.linalg import eigh

    rate: dict[str, float] = {}
    lam_min: dict[str, float] = {}
    Ps = {loc.name: [_f(P) for P in cert.P[loc.name]] for loc in aut.locations}
    # decay rate: the largest r with A'P + PA + dP/dtau <= -r P at every vertex; both
    # sides are affine in tau on a segment, so it holds on the whole segment
    rate = {loc.name: math.inf for loc in aut.locations}
    for label, kind, M in cert.conditions():
        if kind == "nd" and label.startswith("flow "):
            name = label.split()[1]
            k = -1 if label.endswith("tau >= H") else int(label.rsplit("tau_", 1)[1])
            r = float(eigh(-_f(M), Ps[name][k], eigvals_only=True)[0])
            rate[name] = min(rate[name], r)
    for loc in aut.locations:
        lam_min[loc.name] = min(float(np.linalg.eigvalsh(P)[0]) for P in Ps[loc.name])
        rate[loc.name] = max(rate[loc.name], 0.0) if math.isfinite(rate[loc.name]) else 0.0
    gam: dict[str, float] = {}
    d: dict[str, float] = {}
    for e in aut.edges:
        src = aut.location(e.src)
        dst = aut.location(e.dst)
        Pd = _f(cert.P[e.dst][0])
        delta = xs[src.mode] - xs[dst.mode]
        d[f"{e.src}->{e.dst}"] = math.sqrt(max(float(delta @ Pd @ delta), 0.0))
        g = math.exp(-0.5 * rate[e.src] * float(e.after))
        if cert.method == "expm":
            from scipy.linalg import expm

            E = expm(_f(cert.A[src.mode]) * float(src.horizon))
            g2 = float(eigh(E.T @ Pd @ E, _f(cert.P[e.src][0]), eigvals_only=True)[-1])
            g = min(g, math.sqrt(max(g2, 0.0)))
        gam[f"{e.src}->{e.dst}"] = g
    W = _max_affine_fixed_point(aut.edges, [loc.name for loc in aut.locations], gam, d, max_iter)
    bound = max(
        W[loc.name] / math.sqrt(lam_min[loc.name]) + float(np.linalg.norm(xs[loc.mode]))
        for loc in aut.locations
    )
    claim = (
        "for every switching signal obeying the certified rules, limsup ||x(t)||_2 <= "
        f"{bound:.6g} (practical stability; says nothing about convergence to the target)"
    )
    return UltimateBound(bound, W, gam, claim)


@dataclass(frozen=True)
class TargetBasin:
    """Result of :func:`target_basin`.

    Attributes
    ----------
    P : tuple of tuple of Fraction
        2x2 Lyapunov matrix of mode 1's block; the 4x4 one is ``P (x) I_2``.
    level : Fraction
        The set is ``{x : x' (P (x) I_2) x <= level}``.
    clearance : float
        ``min_j ||eta - zeta_j|| - r_d`` (m), the room the set's positions may use.
    claim : str
    """

    P: FMat
    level: Fraction
    clearance: float
    claim: str

    def contains(self, x: ArrayLike) -> bool:
        """Whether the 4-dimensional error state ``x`` (Eq. 14) lies in the set (exact)."""
        xs = [Fraction(float(t)) for t in np.asarray(x, dtype=float).ravel()]
        if len(xs) != 4:
            raise ParameterError(f"x must have 4 entries (Eq. 14), got {len(xs)}")
        P = self.P
        q = sum(
            (P[i][j] * xs[2 * i + a] * xs[2 * j + a] for i in range(2) for j in range(2)
             for a in range(2)),
            Fraction(0),
        )
        return q <= self.level


def _sqrt_lower(q: Fraction) -> Fraction:
    """A rational s with s >= 0 and s^2 <= q."""
    s = Fraction(math.sqrt(float(q)))
    while s * s > q:
        s *= Fraction(10**12 - 1, 10**12)
    return s


def target_basin(
    gains: Gains,
    eta: ArrayLike,
    zetas: Sequence[ArrayLike] | ArrayLike,
    r_d: float,
    *,
    P: ArrayLike | None = None,
) -> TargetBasin:
    """An invariant set of mode 1 whose positions never come within ``r_d`` of an obstacle.

    Parameters
    ----------
    gains : Gains
    eta : (2,) array_like
        Target (m).
    zetas : (M, 2) array_like
        Obstacles (m).
    r_d : float
        Detection radius (m).
    P : (2, 2) array_like, optional
        Lyapunov matrix of mode 1's block ``[[0, 1], [-k_eta, -k_d]]``; default the
        solution of ``A'P + P A = -I``.

    Notes
    -----
    ``V(x) = x' (P (x) I_2) x`` decreases along mode 1, so ``{V <= c}`` is invariant.
    On it ``||x_1||_2 <= sqrt(c (P^{-1})_{11})``; with ``c = clearance^2 / (P^{-1})_{11}``
    every position ``xi = eta - x_1`` satisfies ``||xi - zeta_j|| >= r_d``. Mode 1
    is therefore never left (Eq. 11 switches only when an obstacle is detected)
    and ``x -> 0``. ``P > 0`` and ``A'P + P A < 0`` are checked exactly.

    Raises
    ------
    ParameterError
        Target within ``r_d`` of an obstacle (Lemma 1 assumes it is not), bad shapes.
    CertificateError
        ``P`` is not a Lyapunov matrix of mode 1 (exact check).
    """
    from ..model.modes import block_matrix

    e = np.asarray(eta, dtype=float)
    Z = np.asarray(zetas, dtype=float).reshape(-1, 2)
    if e.shape != (2,) or not np.all(np.isfinite(e)) or not np.all(np.isfinite(Z)) or not len(Z):
        raise ParameterError(
            "eta must be a finite (2,) point and zetas a finite (M >= 1, 2) array"
        )
    r = float(r_d)
    if not math.isfinite(r) or r <= 0.0:
        raise ParameterError(f"r_d must be a finite radius > 0 m, got {r_d!r}")
    A = block_matrix(gains, 1)
    if P is None:
        from scipy.linalg import solve_continuous_lyapunov

        P = solve_continuous_lyapunov(A.T, -np.eye(2))
    Pq = to_fractions(np.asarray(P, dtype=float), "P", symmetric=True)
    Aq = to_fractions(A, "A_1")
    lyap = tuple(
        tuple(-sum((Aq[k][i] * Pq[k][j] + Pq[i][k] * Aq[k][j] for k in range(2)), Fraction(0))
              for j in range(2))
        for i in range(2)
    )
    if not is_positive_definite(Pq) or not is_positive_definite(lyap):
        raise CertificateError(
            "P is not a Lyapunov matrix of mode 1 (need P > 0 and A_1'P + P A_1 < 0)",
            condition="A_1'P + P A_1 < 0",
        )
    d2 = min(
        (Fraction(float(e[0])) - Fraction(float(z[0]))) ** 2
        + (Fraction(float(e[1])) - Fraction(float(z[1]))) ** 2
        for z in Z
    )
    clearance = _sqrt_lower(d2) - Fraction(r)
    if clearance <= 0:
        raise ParameterError(
            f"the target is within r_d = {r:g} m of an obstacle (min distance "
            f"{math.sqrt(float(d2)):.6g} m); Lemma 1 assumes ||eta - zeta|| > r_d"
        )
    det = Pq[0][0] * Pq[1][1] - Pq[0][1] * Pq[1][0]
    inv11 = Pq[1][1] / det
    level = clearance * clearance / inv11
    claim = (
        f"x' (P (x) I_2) x <= {float(level):.6g} in mode 1 implies: mode 1 is never left "
        f"(positions stay >= r_d = {r:g} m from every obstacle) and x -> 0"
    )
    return TargetBasin(Pq, level, float(clearance), claim)
