"""Closed-form flow of one affine mode and certified location of sign changes on it.

Every mode of Eq. (16) is ``x' = A_p x + b_p`` with ``A_p = B_p (x) I_2`` (Eq. 17), so
``e^{A_p t} = e^{B_p t} (x) I_2`` and each coordinate axis evolves with the same 2x2
companion block. In positions (Eq. 13, 14), with ``q_p`` the position of the
equilibrium ``x_p*`` of Eq. (19) (target, virtual goal or obstacle) and
``e = xi - q_p``,

    e'' + k_d e' + s_p e = 0,     s_1 = k_eta, s_2 = s_3 = k_g, s_4 = -k_zeta,

whose solution from ``(e_0, e_0')`` is, with ``d = k_d / 2`` and ``D = d^2 - s_p``,

    e(t) = e^{-d t} [ C(t) e_0 + S(t) (d e_0 + e_0') ],

``C = cosh(sqrt(D) t)``, ``S = sinh(sqrt(D) t) / sqrt(D)`` (``cos``/``sin`` with
``sqrt(-D)`` when ``D < 0``, ``1`` and ``t`` when ``D = 0``). Every derivative of
``e`` obeys the same equation, so velocity, acceleration, jerk and snap follow from
the same two scalar functions. This is ``x(t) = x_p* + e^{A_p t}(x(0) - x_p*)`` written
out (real distinct, complex or repeated eigenvalues alike).

Event location
--------------
The switching surfaces are circles and lines in the position (and the target test a
quadric in position and velocity), so along an arc every event function ``g(t)`` is
smooth and its second derivative is bounded on ``[t_a, t_a + h]`` by a bound ``M``
computed from the state at ``t_a`` (:meth:`Arc.bounds`, no sampling). Then

* if ``g(t_a)`` and ``g(t_a + h)`` have the same sign and
  ``min(|g(t_a)|, |g(t_a + h)|) > M h^2 / 8`` (the interpolation error bound of a
  chord), or ``|g'(t_a)| > M h`` (``g`` is monotone), ``g`` has no zero in the step;
* if the signs differ and ``|g'(t_a)| > M h``, the zero is unique: Brent's method
  finds it to ``xtol`` (1e-13 s by default);
* otherwise the step is split in eight and the test repeats, in time order.

So a zero is missed only if ``g`` dips past zero by less than ``M h_min^2 / 8`` over
a step shorter than ``h_min`` (1e-12 s): a graze of depth about 1e-22 m^2, which is
no crossing at floating-point resolution. Crossings twice within one coarse step,
and tangential touches, are handled by construction; ``tests/sim/test_flow.py`` checks
both against an mpmath solution.

Units: m, s.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (13), (14), (16), (17), (19).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import brentq

from ..errors import ParameterError, SimulationError
from ..model.modes import AffineMode, block_matrix, closed_loop_modes
from ..model.params import Gains, Mode

__all__ = [
    "Arc",
    "EventFunctions",
    "ModeFlow",
    "first_crossing",
    "flow_from_affine",
    "leaving_time",
    "mode_flow",
]

Array = NDArray[np.float64]
Bools = NDArray[np.bool_]

#: |D| t^2 below which C and S use their Taylor series (error < 1e-24 relative).
_SERIES = 1e-6


@dataclass(frozen=True, eq=False)
class ModeFlow:
    """One affine mode in position form: ``xi'' = -s (xi - q) - k_d xi'`` (Eq. 13).

    Parameters
    ----------
    s : float
        Stiffness ``-B_p[1, 0]`` of Eq. (17): ``k_eta``, ``k_g`` or ``-k_zeta`` (s^-2).
    k_d : float
        Damping ``-B_p[1, 1]`` (s^-1), > 0.
    q : (2,) array_like
        Position of the mode's equilibrium (Eq. 19), m.
    mode : Mode
    obstacle : int
        Index of the obstacle whose geometry the mode uses (-1 for mode 1).
    """

    s: float
    k_d: float
    q: Array
    mode: Mode = Mode.ATTRACTION
    obstacle: int = -1
    d: float = field(init=False)
    D: float = field(init=False)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.s) and math.isfinite(self.k_d) and self.k_d > 0):
            raise ParameterError(
                f"ModeFlow needs finite s and k_d > 0, got s={self.s!r}, k_d={self.k_d!r}"
            )
        q = np.asarray(self.q, dtype=float)
        if q.shape != (2,) or not np.all(np.isfinite(q)):
            raise ParameterError(f"q must be a finite point of shape (2,), got {self.q!r}")
        object.__setattr__(self, "q", q)
        object.__setattr__(self, "d", 0.5 * self.k_d)
        object.__setattr__(self, "D", 0.25 * self.k_d**2 - self.s)

    def cs(self, tau: ArrayLike) -> tuple[Array, Array]:
        """``(e^{-d t} C(t), e^{-d t} S(t))`` for ``t = tau >= 0`` (module docstring)."""
        t = np.asarray(tau, dtype=float)
        D, d = self.D, self.d
        u = D * t * t
        small = np.abs(u) < _SERIES
        damp = np.exp(-d * t)
        if D > 0:
            b = math.sqrt(D)
            bt = b * t
            with np.errstate(over="ignore", invalid="ignore"):
                big = bt >= 1.0
                e1 = np.exp((b - d) * t)
                e2 = np.exp(-(b + d) * t)
                C = np.where(big, 0.5 * (e1 + e2), damp * np.cosh(np.where(big, 0.0, bt)))
                S = np.where(
                    big,
                    (e1 - e2) / (2.0 * b),
                    damp * np.sinh(np.where(big, 0.0, bt)) / b,
                )
        elif D < 0:
            w = math.sqrt(-D)
            C = damp * np.cos(w * t)
            S = damp * np.sin(w * t) / w
        else:
            C = damp
            S = damp * t
        if np.any(small):
            Cs = damp * (1.0 + u / 2.0 + u * u / 24.0)
            Ss = damp * t * (1.0 + u / 6.0 + u * u / 120.0)
            C = np.where(small, Cs, C)
            S = np.where(small, Ss, S)
        return np.asarray(C, dtype=float), np.asarray(S, dtype=float)

    def cs_scalar(self, tau: float) -> tuple[float, float]:
        """:meth:`cs` for one time, in plain floats (the root finder's inner loop)."""
        D, d, t = self.D, self.d, tau
        u = D * t * t
        damp = math.exp(-d * t)
        if abs(u) < _SERIES:
            return damp * (1.0 + u / 2.0 + u * u / 24.0), damp * t * (1.0 + u / 6.0 + u * u / 120.0)
        if D > 0:
            b = math.sqrt(D)
            if b * t >= 1.0:
                e1, e2 = math.exp((b - d) * t), math.exp(-(b + d) * t)
                return 0.5 * (e1 + e2), (e1 - e2) / (2.0 * b)
            return damp * math.cosh(b * t), damp * math.sinh(b * t) / b
        w = math.sqrt(-D)
        return damp * math.cos(w * t), damp * math.sin(w * t) / w

    def growth(self, h: ArrayLike) -> tuple[Array, Array]:
        """Bounds on ``max_{0<=t<=h} e^{-d t}|C(t)|`` and ``e^{-d t}|S(t)|``.

        Notes
        -----
        ``cosh x <= e^x`` and ``sinh x <= min(x, 1/2) e^x``, ``|cos| <= 1``,
        ``|sin(w t)/w| <= min(t, 1/w)``, so with ``beta = sqrt(max(D, 0))`` and
        ``g = max(1, e^{(beta - d) h})``: ``|C| <= g`` and
        ``|S| <= g min(h, 1/(2 beta))`` (``1/w`` when ``D < 0``).
        """
        hh = np.asarray(h, dtype=float)
        if self.D > 0:
            b = math.sqrt(self.D)
            g = np.maximum(1.0, np.exp((b - self.d) * hh))
            return g, g * np.minimum(hh, 0.5 / b)
        if self.D < 0:
            return np.ones_like(hh), np.minimum(hh, 1.0 / math.sqrt(-self.D))
        return np.ones_like(hh), hh


def mode_flow(
    gains: Gains,
    mode: Mode | int,
    eta: ArrayLike,
    zeta: ArrayLike | None = None,
    g_1: ArrayLike | None = None,
    g_2: ArrayLike | None = None,
    *,
    obstacle: int = -1,
) -> ModeFlow:
    """The position-form flow of mode ``p`` from its ``A_p``, ``b_p`` (Eq. 17-19).

    ``s`` and ``k_d`` are read off the companion block ``B_p`` and ``q`` from the
    equilibrium ``x_p* = -A_p^{-1} b_p`` as ``q = eta - x_p*[:2]``.

    Examples
    --------
    >>> from mapof_hybrid.model.paper import GAINS
    >>> f = mode_flow(GAINS, 4, [18.0, -1.0], [6.0, 0.0], [6.0, 4.5], [6.0, -4.5])
    >>> f.s, f.q.tolist()
    (-20.0, [6.0, 0.0])
    """
    m = Mode(int(mode))
    eta_ = np.asarray(eta, dtype=float)
    far = eta_ + 1.0  # mode 1 does not depend on the obstacle; any point will do
    z = far if zeta is None else zeta
    am = closed_loop_modes(
        gains, eta_, z, far if g_1 is None else g_1, far if g_2 is None else g_2
    )[m]
    return flow_from_affine(gains, am, eta_, obstacle=obstacle)


def flow_from_affine(
    gains: Gains, am: AffineMode, eta: ArrayLike, *, obstacle: int = -1
) -> ModeFlow:
    """:class:`ModeFlow` of an :class:`~mapof_hybrid.model.modes.AffineMode` (Eq. 16-19)."""
    m = am.mode
    eta_ = np.asarray(eta, dtype=float)
    B = block_matrix(gains, m)
    return ModeFlow(
        s=-float(B[1, 0]),
        k_d=-float(B[1, 1]),
        q=eta_ - am.x_eq[:2],
        mode=m,
        obstacle=obstacle if m is not Mode.ATTRACTION else -1,
    )


@dataclass(frozen=True, eq=False)
class Arc:
    """The exact flow of one mode from the state ``(xi_0, xi_0')`` at time ``t0``.

    Attributes
    ----------
    flow : ModeFlow
    t0 : float
    xi0, v0 : (2,) ndarray
        Position (m) and velocity (m/s) at ``t0``.
    """

    flow: ModeFlow
    t0: float
    xi0: Array
    v0: Array
    _Y: Array = field(init=False, repr=False)
    _Z: Array = field(init=False, repr=False)

    def __post_init__(self) -> None:
        f = self.flow
        e0 = np.asarray(self.xi0, dtype=float) - f.q
        v0 = np.asarray(self.v0, dtype=float)
        derivs = [e0, v0]
        for _ in range(4):  # acceleration, jerk, snap, crackle
            derivs.append(-f.s * derivs[-2] - f.k_d * derivs[-1])
        Y = np.array(derivs[:5])  # (5, 2): e, v, a, j, snap at t0
        Z = f.d * Y + np.array(derivs[1:6])
        object.__setattr__(self, "xi0", np.asarray(self.xi0, dtype=float))
        object.__setattr__(self, "v0", v0)
        object.__setattr__(self, "_Y", Y)
        object.__setattr__(self, "_Z", Z)

    def derivatives(self, t: ArrayLike, order: int = 5) -> Array:
        """``(order, N, 2)`` array: ``e = xi - q``, ``xi'``, ``xi''``, ... at times ``t``.

        Meant for ``t >= t0``; times a little before ``t0`` (rounding) are fine.
        """
        tau = np.atleast_1d(np.asarray(t, dtype=float)) - self.t0
        C, S = self.flow.cs(tau)
        return C[None, :, None] * self._Y[:order, None, :] + S[None, :, None] * self._Z[
            :order, None, :
        ]

    def state(self, t: ArrayLike) -> tuple[Array, Array]:
        """Position and velocity at times ``t``: two ``(N, 2)`` arrays."""
        dv = self.derivatives(t, 2)
        return dv[0] + self.flow.q, dv[1]

    def bounds(self, t: Array, h: Array) -> tuple[Array, Array, Array, Array]:
        """Bounds on ``|e|, |xi'|, |xi''|, |xi'''|`` over ``[t_i, t_i + h_i]``.

        Parameters
        ----------
        t, h : (N,) ndarray
            Left ends and widths of the steps.

        Returns
        -------
        E, V, A, J : (N,) ndarray
        """
        dv = self.derivatives(t, 5)
        n = np.hypot(dv[..., 0], dv[..., 1])  # (5, N)
        z = self.flow.d * dv[:4] + dv[1:5]
        nz = np.hypot(z[..., 0], z[..., 1])
        gC, gS = self.flow.growth(h)
        out = gC * n[:4] + gS * nz
        return out[0], out[1], out[2], out[3]


@dataclass(frozen=True, eq=False)
class EventFunctions:
    """``K`` event functions ``g_k = w_p |xi - c_k|^2 + n_k . xi + w_v |xi'|^2 - k_k``.

    Circles ``||xi - c||^2 - r^2`` (``w_p = 1``), lines ``n . xi - c`` (``w_p = 0``,
    ``||n|| = 1``) and the target test ``|xi - eta|^2 / tol_p^2 + |xi'|^2 / tol_v^2 - 1``
    all have this form.

    Attributes
    ----------
    w_p, w_v, k : (K,) ndarray
    c, n : (K, 2) ndarray
    labels : tuple of str
    """

    w_p: Array
    c: Array
    n: Array
    w_v: Array
    k: Array
    labels: tuple[str, ...]

    @classmethod
    def build(cls, rows: list[tuple[float, ArrayLike, ArrayLike, float, float, str]]) -> (
        EventFunctions
    ):
        """From rows ``(w_p, c, n, w_v, k, label)``."""
        if not rows:
            raise ParameterError("EventFunctions needs at least one function")
        return cls(
            w_p=np.array([r[0] for r in rows], dtype=float),
            c=np.array([np.asarray(r[1], dtype=float) for r in rows]).reshape(-1, 2),
            n=np.array([np.asarray(r[2], dtype=float) for r in rows]).reshape(-1, 2),
            w_v=np.array([r[3] for r in rows], dtype=float),
            k=np.array([r[4] for r in rows], dtype=float),
            labels=tuple(r[5] for r in rows),
        )

    def __len__(self) -> int:
        return len(self.k)

    def values(self, xi: Array, v: Array, a: Array | None = None) -> tuple[Array, Array]:
        """``g`` and ``g'`` at positions ``xi``, velocities ``v`` (``(N, 2)``): ``(N, K)``."""
        dx = xi[:, None, :] - self.c[None, :, :]
        vv = np.einsum("ni,ni->n", v, v)[:, None]
        g = (
            self.w_p * np.einsum("nki,nki->nk", dx, dx)
            + xi @ self.n.T
            + self.w_v * vv
            - self.k
        )
        if a is None:
            return g, np.empty_like(g)
        dg = (
            2.0 * self.w_p * np.einsum("nki,ni->nk", dx, v)
            + v @ self.n.T
            + 2.0 * self.w_v * np.einsum("ni,ni->n", v, a)[:, None]
        )
        return g, dg

    def curvature_bound(
        self, q: Array, E: Array, V: Array, A: Array, J: Array
    ) -> Array:
        """Bound ``M`` on ``|g''|`` over steps whose state bounds are ``E, V, A, J``.

        ``g'' = 2 w_p (|xi'|^2 + (xi - c) . xi'') + n . xi'' + 2 w_v (|xi''|^2 + xi' . xi''')``
        with ``|xi - c| <= |q - c| + E``. Returns ``(N, K)``, inflated by 1e-9 relative
        to cover rounding.
        """
        qc = np.hypot(*(q[None, :] - self.c).T)  # (K,)
        nn = np.hypot(*self.n.T)
        M = (
            2.0 * np.abs(self.w_p) * ((V * V)[:, None] + (qc[None, :] + E[:, None]) * A[:, None])
            + nn * A[:, None]
            + 2.0 * np.abs(self.w_v) * ((A * A)[:, None] + (V * J)[:, None])
        )
        return M * (1.0 + 1e-9) + 1e-300


def _classify(g: Array, dg: Array, M: Array, h: Array) -> tuple[Bools, Bools, Bools]:
    """Per step and function: sign flip, certified unique root, unresolved."""
    flip = (g[:-1] >= 0.0) != (g[1:] >= 0.0)
    hM = M * h[:, None]
    mono = np.abs(dg[:-1]) > hM
    # ">=": a dip from g >= m to below zero needs M h^2 / 8 > m (also covers g = 0 = M)
    excluded = mono | (np.minimum(np.abs(g[:-1]), np.abs(g[1:])) >= hM * h[:, None] / 8.0)
    clean = flip & mono
    unresolved = ~mono & (flip | ~excluded)
    return flip, clean, unresolved


class _Scan:
    """Event functions evaluated along one arc, with curvature bounds per step.

    Circles and the target quadric use the vector state. A line ``n . xi - c`` is the
    scalar solution ``(n . q - c) + e^{-d t}[C y_0 + S (d y_0 + y_0')]`` of the mode's
    equation with ``y_0 = n . e_0``: it is evaluated from these projected scalars, so
    a trajectory running *along* a line (``y ~ 0``) gives a smooth tiny ``g`` and a
    tiny curvature bound instead of rounding noise on a coarse bound.
    """

    def __init__(self, arc: Arc, funcs: EventFunctions) -> None:
        self.arc, self.f = arc, funcs
        self.line = (funcs.w_p == 0.0) & (funcs.w_v == 0.0)
        self.quad = ~self.line
        nl = funcs.n[self.line]
        self.PY = arc._Y @ nl.T  # (5, L): n . (e, v, a, j, snap) at t0
        self.PZ = arc._Z @ nl.T
        self.g_inf = nl @ arc.flow.q - funcs.k[self.line]
        fq = funcs.w_p[self.quad]
        self.fq = EventFunctions(fq, funcs.c[self.quad], funcs.n[self.quad],
                                 funcs.w_v[self.quad], funcs.k[self.quad], ())

    def eval(self, t: Array, cols: Array | None = None) -> tuple[Array, Array, Array]:
        """``g``, ``g'`` at times ``t`` and bounds ``M >= |g''|`` on the steps between."""
        arc, f = self.arc, self.f
        tau = t - arc.t0
        C, S = arc.flow.cs(tau)
        K = len(f)
        g = np.empty((len(t), K))
        dg = np.empty((len(t), K))
        M = np.empty((len(t) - 1, K))
        h = np.diff(t)
        gC, gS = arc.flow.growth(h)
        d = arc.flow.d
        if self.line.any():
            P = C[None, :, None] * self.PY[:4, None, :] + S[None, :, None] * self.PZ[:4, None, :]
            g[:, self.line] = self.g_inf + P[0]
            dg[:, self.line] = P[1]
            M[:, self.line] = (gC[:, None] * np.abs(P[2, :-1])
                               + gS[:, None] * np.abs(d * P[2, :-1] + P[3, :-1])) * (1 + 1e-9)
        if self.quad.any():
            dv = C[None, :, None] * arc._Y[:, None, :] + S[None, :, None] * arc._Z[:, None, :]
            xi = dv[0] + arc.flow.q
            gq, dgq = self.fq.values(xi, dv[1], dv[2])
            g[:, self.quad], dg[:, self.quad] = gq, dgq
            n = np.hypot(dv[:, :-1, 0], dv[:, :-1, 1])  # (5, N-1)
            z = d * dv[:4, :-1] + dv[1:5, :-1]
            bnd = gC * n[:4] + gS * np.hypot(z[..., 0], z[..., 1])
            M[:, self.quad] = self.fq.curvature_bound(arc.flow.q, bnd[0], bnd[1], bnd[2], bnd[3])
        if cols is not None:
            return g[:, cols], dg[:, cols], M[:, cols]
        return g, dg, M

    def scalar(self, k: int) -> Callable[[float], float]:
        """``g_k`` as a scalar function of time in plain floats (for Brent)."""
        arc, f = self.arc, self.f
        cs, t0 = arc.flow.cs_scalar, arc.t0
        if self.line[k]:
            j = int(np.count_nonzero(self.line[:k]))
            g_inf, y0, z0 = float(self.g_inf[j]), float(self.PY[0, j]), float(self.PZ[0, j])

            def gl(t: float) -> float:
                C, S = cs(t - t0)
                return g_inf + C * y0 + S * z0

            return gl
        (ex, ey), (vx, vy) = arc._Y[0].tolist(), arc._Y[1].tolist()
        (zx, zy), (wx, wy) = arc._Z[0].tolist(), arc._Z[1].tolist()
        qx, qy = (arc.flow.q - f.c[k]).tolist()
        w_p, w_v, kk = float(f.w_p[k]), float(f.w_v[k]), float(f.k[k])

        def gq(t: float) -> float:
            C, S = cs(t - t0)
            px, py = qx + C * ex + S * zx, qy + C * ey + S * zy
            ux, uy = C * vx + S * wx, C * vy + S * wy
            return w_p * (px * px + py * py) + w_v * (ux * ux + uy * uy) - kk

        return gq


def _first_root(
    sc: _Scan, k: int, a: float, b: float, clean: bool, h_min: float, xtol: float,
) -> float | None:
    """First zero of ``g_k`` in ``(a, b]``, or None (see module docstring)."""
    if clean or b - a <= h_min:
        gk = sc.scalar(k)
        if (gk(a) >= 0.0) == (gk(b) >= 0.0):
            return None  # an unresolved graze shallower than M h_min^2 / 8
        return float(brentq(gk, a, b, xtol=xtol, rtol=1e-15))
    t = np.linspace(a, b, 9)
    g, dg, M = sc.eval(t, np.array([k]))
    flip, cl, un = _classify(g, dg, M, np.diff(t))
    for i in np.flatnonzero(flip[:, 0] | un[:, 0]):
        r = _first_root(sc, k, float(t[i]), float(t[i + 1]), bool(cl[i, 0]), h_min, xtol)
        if r is not None:
            return r
    return None


def _grid(t_start: float, t_end: float, h0: float, n: int, lo: int, hi: int) -> Array:
    """Points ``lo .. hi - 1`` of the scan grid ``t_start + i h0`` (``i < n``), ``t_n = t_end``.

    Generated chunk by chunk, so the cost of a scan grows with the time actually
    scanned (a search that stops at the first crossing never allocates the grid of a
    long horizon), and anchored at ``t_start`` with the fixed step ``h0``, so the
    points before ``t_end`` do not depend on ``t_end``: a run gives the same events
    whatever horizon lies beyond them.
    """
    t = np.arange(lo, hi, dtype=float) * h0 + t_start
    if hi == n + 1:
        t[-1] = t_end
    return t


def first_crossing(
    arc: Arc,
    funcs: EventFunctions,
    t_start: float,
    t_end: float,
    *,
    h0: float = 0.02,
    chunk: int = 32,
    h_min: float = 1e-12,
    xtol: float = 1e-13,
) -> tuple[float, int] | None:
    """Earliest sign change of any event function on the arc in ``(t_start, t_end]``.

    The sign convention is ``g >= 0`` versus ``g < 0``.

    Parameters
    ----------
    arc : Arc
    funcs : EventFunctions
    t_start, t_end : float
        Search window, s.
    h0 : float, default 0.02
        Coarse step, s. Correctness does not depend on it (steps that cannot be
        certified are subdivided); only speed does.
    chunk : int
        Coarse steps evaluated per vectorised batch.
    h_min : float, default 1e-12
        Subdivision stops below this step (module docstring: the missed-graze bound).
    xtol : float, default 1e-13
        Brent tolerance on the crossing time, s.

    Returns
    -------
    (t, k) or None
        Crossing time and index of the function; None if no sign change.
    """
    if not (math.isfinite(t_start) and math.isfinite(t_end)):
        raise ParameterError(f"search window must be finite, got [{t_start!r}, {t_end!r}]")
    if t_end <= t_start:
        return None
    n_steps = max(1, math.ceil((t_end - t_start) / h0 - 1e-9))
    sc = _Scan(arc, funcs)
    for lo in range(0, n_steps, chunk):
        t = _grid(t_start, t_end, h0, n_steps, lo, min(lo + chunk, n_steps) + 1)
        g, dg, M = sc.eval(t)
        if not np.all(np.isfinite(g)):
            raise SimulationError(
                f"non-finite state on the arc of mode {int(arc.flow.mode)} near t = {t[0]:.6g} s"
            )
        flip, clean, un = _classify(g, dg, M, np.diff(t))
        cand = flip | un
        for i in np.flatnonzero(cand.any(axis=1)):
            roots = []
            for k in np.flatnonzero(cand[i]):
                r = _first_root(sc, int(k), float(t[i]), float(t[i + 1]),
                                bool(clean[i, k]), h_min, xtol)
                if r is not None:
                    roots.append((r, int(k)))
            if roots:
                return min(roots)
    return None


#: Distance (in units of ``eps * scale``) the state must be off a boundary it sits on
#: before its side of that boundary is read: 2^10 ulps, far above the few ulps of
#: rounding in the zone tests of :mod:`mapof_hybrid.model.geometry`.
RESOLUTION_ULPS = 1024.0


def leaving_time(
    arc: Arc,
    funcs: EventFunctions,
    t: float,
    peek: float,
    *,
    scale: float = 1.0,
    h_max: float = 1e-3,
) -> float:
    """The time after ``t`` at which to read the zone the arc enters at ``t``.

    The zone of Eq. (10) is decided from positions. On a boundary (a start at rest
    on a circle, the instant of a crossing) the position at ``t + peek`` may not
    have moved in floating point, and the zone read there is that of the boundary
    point, not the one the flow enters. This returns ``t + h`` with ``h`` the
    first of ``peek, 2 peek, 4 peek, ... <= h_max`` at which the exact arc is
    more than ``delta = RESOLUTION_ULPS * eps * max(scale, |xi(t)|)`` (distance,
    m) away from every zone boundary it is within ``delta`` of at ``t``: the
    side it leaves to is then decided by the flow, not by rounding. Boundaries
    the arc stays within ``delta`` of up to ``h_max`` (motion *along* a line) are
    not waited for; the zone rule's convention on the line decides.

    Parameters
    ----------
    arc : Arc
        The flow applied from ``t`` on.
    funcs : EventFunctions
        Event functions; those with a velocity term (the target test) are not
        zone boundaries and are ignored.
    t : float
        Instant of the crossing or switch, s.
    peek : float
        Shortest wait, s (``simulate``'s ``peek``); a transversal crossing at
        normal speed above ``delta / peek`` is resolved at ``t + peek``, as before.
    scale : float, default 1
        Size of the scene (m): positions carry rounding ``eps * scale``.
    h_max : float, default 1e-3
        Longest wait, s.

    Returns
    -------
    float
        ``t + h``, the time at which to read the zone; the scan for the next
        crossing resumes there (crossings closer together than ``h`` count as one).
    """
    zone_rows = funcs.w_v == 0.0
    if not zone_rows.any():
        return t + peek

    def distances(ts: Array) -> tuple[Array, Array]:
        # distance to each boundary to first order: |g| / |grad g|, grad = 2 w_p (xi - c) + n
        xi, v = arc.state(ts)
        g, _ = funcs.values(xi, v)
        grad = (2.0 * funcs.w_p[None, :, None] * (xi[:, None, :] - funcs.c[None, :, :])
                + funcs.n[None, :, :])
        with np.errstate(divide="ignore", invalid="ignore"):
            dist = np.abs(g) / np.hypot(grad[..., 0], grad[..., 1])
        return np.where(np.isnan(dist), np.inf, dist)[:, zone_rows], xi

    d, xi = distances(np.array([t, t + peek]))
    delta = RESOLUTION_ULPS * np.finfo(float).eps * max(scale, float(np.max(np.abs(xi[0]))))
    on = d[0] < delta
    if t + peek > t and (not on.any() or bool(np.all(d[1, on] >= delta))):
        return t + peek  # the usual case: resolved at once
    n_grid = max(1, math.ceil(math.log2(max(h_max / peek, 1.0)))) + 1
    ts = t + np.minimum(peek * 2.0 ** np.arange(n_grid), max(h_max, peek))
    off = distances(ts)[0][:, on] >= delta  # (n_grid, K_on)
    first = int(np.where(off.any(axis=0), np.argmax(off, axis=0), 0).max(initial=0))
    # at late times t + peek may round to t: never return t itself
    moved = np.flatnonzero(ts > t)
    first = max(first, int(moved[0]) if moved.size else first)
    out = float(ts[first])
    return out if out > t else float(np.nextafter(t, math.inf))
