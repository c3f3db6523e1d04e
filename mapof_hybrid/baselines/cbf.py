"""Control barrier function safety filters on the attraction controller (Eq. 1, 8, 12).

Nominal control: MAPOF's attraction mode, ``u_nom = k_eta (eta - xi) - k_d xi'``.
Per obstacle the barrier ``h = ||xi - zeta||^2 - r^2`` has relative degree two on
``xi'' = u``. With ``p = xi - zeta``::

    h' = 2 p.xi',     h'' = 2 ||xi'||^2 + 2 p.u

and the exponential (high-order) CBF condition ``h'' + (a_1 + a_2) h' + a_1 a_2 h >= 0``
is the affine constraint on ``u``::

    p.u >= -||xi'||^2 - (a_1 + a_2) p.xi' - (a_1 a_2 / 2) h

(divided by ``||p||`` below, so that each row is a unit normal and its slack is in
m/s^2). If ``h(0) >= 0`` and ``h'(0) + a_1 h(0) >= 0``, keeping it for all ``t`` keeps
``h >= 0`` (Nguyen & Sreenath 2016, Xiao & Belta 2019). The filter is the QP::

    min ||u - u_nom||^2   s.t.  the rows above for every obstacle within r_d

Two solvers of that QP:

:func:`cbf_filter` (``"cbf"``, closed form)
    no input bound. One active constraint: the projection of ``u_nom`` onto a
    half-plane. In the plane at most two constraints are active at the optimum, so
    the projections onto every single row and every pair of rows, the best feasible
    one, are the exact QP solution for any number of obstacles.
:class:`CbfQp` (``"cbf-qp"``, cvxpy + Clarabel)
    adds the box ``|u_x|, |u_y| <= u_max`` (an actuator bound) and slacks ``s >= 0``
    with the exact (L1) penalty ``W sum_i s_i``: ``A u + s >= b``; for ``W`` above the
    multipliers the slacks are zero whenever the hard problem is feasible. The cvxpy
    problem is built once per number of obstacles with :class:`cvxpy.Parameter` s and
    re-solved at each step.

Infeasibility (the policy, never a silent wrong control). With the box, or with
two obstacles pushing in opposite directions, the hard constraints can have no
common point. The solvers then return a slack solution and FLAG the step (the runs
count flagged steps): the closed form the exact minimiser of
``||u - u_nom||^2 + W sum_i max(0, b_i - a_i.u)^2`` (enumeration of the violated
rows), the QP the L1-penalised solution (flagged when a slack exceeds 1e-6 m/s^2).
A solver that does not report ``optimal`` or whose answer violates the box or the
slack constraints by more than ``1e-6`` raises :class:`~mapof_hybrid.errors.SimulationError`.

Units: m, s; ``a_1, a_2`` in s^-1.

References
----------
A. D. Ames et al., "Control barrier functions: theory and applications", ECC 2019;
Q. Nguyen, K. Sreenath, "Exponential control barrier functions", ACC 2016.
Archila, Vande Wouwer, Schiffer, Eq. (1), (8), (12).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import ParameterError, SimulationError
from ..model.params import Gains, Geometry, _positive

__all__ = [
    "Cbf",
    "CbfQp",
    "cbf_constraints",
    "cbf_filter",
    "project_halfplane",
    "qp_solve_cvxpy",
]

Array = NDArray[np.float64]

#: Slack penalty W of the infeasible case (rows have unit normals, so s is in m/s^2).
#: Closed form: weight of the squared violation; QP: weight of the L1 penalty, far
#: above the multipliers (~2 ||u - u_nom|| <= ~1e3 m/s^2 here) so the penalty is exact.
SLACK_WEIGHT = 1e6
QP_SLACK_WEIGHT = 1e5
#: Feasibility tolerance on a row, m/s^2 (relative to 1 + |b_i|).
FEAS_TOL = 1e-9


def _pos_or_inf(name: str, value: float) -> float:
    if isinstance(value, int | float) and value == math.inf:
        return math.inf
    return _positive(name, value)


def cbf_constraints(xi: ArrayLike, v: ArrayLike, zetas: ArrayLike, r: float, a_1: float,
                    a_2: float, sense: float = math.inf) -> tuple[Array, Array]:
    """Rows ``A u >= b`` of the exponential CBF condition for each obstacle (module doc).

    Parameters
    ----------
    xi, v : (2,) array_like
        Position and velocity (as measured).
    zetas : (M, 2) array_like
        Obstacles (as measured).
    r : float
        Protected radius, m.
    a_1, a_2 : float
        Coefficients of ``h'' + (a_1 + a_2) h' + a_1 a_2 h >= 0``, s^-1.
    sense : float, default inf
        Only obstacles closer than ``sense`` give a row (the sensing radius).

    Returns
    -------
    A : (K, 2) ndarray
        Unit normals ``p / ||p||``.
    b : (K,) ndarray
        ``(-||v||^2 - (a_1 + a_2) p.v - a_1 a_2 h / 2) / ||p||``.

    Examples
    --------
    At rest on the circle ``h = 0`` the condition is ``p.u >= 0``:

    >>> A, b = cbf_constraints([3, 0], [0, 0], [[0, 0]], 3.0, 1.0, 2.0)
    >>> A.tolist(), (b + 0.0).tolist()
    ([[1.0, 0.0]], [0.0])
    """
    x, vel = np.asarray(xi, dtype=float), np.asarray(v, dtype=float)
    obs = np.asarray(zetas, dtype=float).reshape(-1, 2)
    p = x[None, :] - obs
    d = np.hypot(p[:, 0], p[:, 1])
    keep = d < sense
    p, d = p[keep], d[keep]
    if np.any(d == 0.0):
        raise ParameterError(f"xi = {x.tolist()} is on an obstacle: the CBF row is undefined")
    h = d * d - r * r
    b = -(vel @ vel) - (a_1 + a_2) * (p @ vel) - 0.5 * a_1 * a_2 * h
    return p / d[:, None], b / d


def project_halfplane(u_nom: ArrayLike, a: ArrayLike, b: float) -> Array:
    """The closest point to ``u_nom`` of ``{u : a.u >= b}`` (one active constraint).

    ``u = u_nom + max(0, b - a.u_nom) a / ||a||^2``.

    Examples
    --------
    >>> project_halfplane([0.0, -2.0], [0.0, 1.0], -1.0).tolist()
    [0.0, -1.0]
    """
    un, av = np.asarray(u_nom, dtype=float), np.asarray(a, dtype=float)
    n2 = float(av @ av)
    if n2 == 0.0:
        raise ParameterError("the constraint normal a must be non-zero")
    return un + max(0.0, float(b) - float(av @ un)) / n2 * av


def _feasible(A: Array, b: Array, u: Array) -> bool:
    if len(b) == 0:
        return True
    return bool((A @ u - b + FEAS_TOL * (1.0 + np.abs(b))).min() >= 0.0)


def _penalised(u_nom: Array, A: Array, b: Array, W: float) -> tuple[Array, tuple[int, ...]]:
    """Exact minimiser of ``||u - u_nom||^2 + W sum max(0, b_i - a_i.u)^2`` (convex).

    On each set S of violated rows the objective is quadratic; its stationary point
    solves ``(I + W A_S' A_S) u = u_nom + W A_S' b_S``. The minimiser is the stationary
    point whose violated set is S itself (enumerated; the best one kept, which is
    robust to ties on a boundary).
    """
    best: tuple[float, Array, tuple[int, ...]] | None = None
    idx = range(len(b))
    for k in range(len(b) + 1):
        for S in itertools.combinations(idx, k):
            As, bs = A[list(S)], b[list(S)]
            u = np.linalg.solve(np.eye(2) + W * As.T @ As, u_nom + W * As.T @ bs)
            viol = b - A @ u
            tol = 1e-9 * (1.0 + np.abs(b))
            inS = np.zeros(len(b), dtype=bool)
            inS[list(S)] = True
            if np.any((viol < -tol) & inS) or np.any((viol > tol) & ~inS):
                continue
            f = float((u - u_nom) @ (u - u_nom) + W * np.sum(np.maximum(viol, 0.0) ** 2))
            if best is None or f < best[0]:
                best = (f, u, tuple(i for i in S if viol[i] > tol[i]))
    if best is None:  # pragma: no cover - the objective is strictly convex
        raise SimulationError("penalised CBF problem: no consistent violated set")
    return best[1], best[2]


def cbf_filter(u_nom: ArrayLike, A: ArrayLike, b: ArrayLike, *,
               W: float = SLACK_WEIGHT) -> tuple[Array, tuple[int, ...], bool]:
    """Exact solution of ``min ||u - u_nom||^2 s.t. A u >= b`` in the plane (closed form).

    Parameters
    ----------
    u_nom : (2,) array_like
    A : (K, 2) array_like
        Non-zero rows.
    b : (K,) array_like
    W : float
        Slack penalty used when the rows have no common point.

    Returns
    -------
    u : (2,) ndarray
    active : tuple of int
        Rows active at the solution (the filter's intervention); in the
        infeasible case the violated rows.
    flagged : bool
        True if the hard constraints were infeasible and the slack solution was
        returned (module docstring).

    Notes
    -----
    Candidates: ``u_nom``; its projection onto each line ``a_i.u = b_i``; the
    intersection of each pair of non-parallel lines. The optimum is one of them
    (at most two independent constraints are active in the plane and KKT
    stationarity involves only the active rows), so the feasible candidate of
    least cost is the solution.

    Examples
    --------
    >>> u, act, flag = cbf_filter([1.0, 1.0], [[-1.0, 0.0], [0.0, -1.0]], [0.0, 0.0])
    >>> (u + 0.0).tolist(), act, flag
    ([0.0, 0.0], (0, 1), False)
    """
    un = np.asarray(u_nom, dtype=float)
    Am = np.asarray(A, dtype=float).reshape(-1, 2)
    bm = np.asarray(b, dtype=float).reshape(-1)
    if len(Am) != len(bm):
        raise ParameterError(f"A has {len(Am)} rows but b has {len(bm)} entries")
    if _feasible(Am, bm, un):
        return un.copy(), (), False
    best: tuple[float, Array, tuple[int, ...]] | None = None
    n2 = np.einsum("ij,ij->i", Am, Am)
    for i in range(len(bm)):
        u = un + (bm[i] - Am[i] @ un) / n2[i] * Am[i]
        if _feasible(Am, bm, u):
            c = float((u - un) @ (u - un))
            if best is None or c < best[0]:
                best = (c, u, (i,))
    for i, j in itertools.combinations(range(len(bm)), 2):
        M = Am[[i, j]]
        det = M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0]
        if abs(det) < 1e-12 * math.sqrt(n2[i] * n2[j]):
            continue
        u = np.linalg.solve(M, bm[[i, j]])
        if _feasible(Am, bm, u):
            c = float((u - un) @ (u - un))
            if best is None or c < best[0] - 1e-15:
                best = (c, u, (i, j))
    if best is not None:
        return best[1], best[2], False
    u, viol = _penalised(un, Am, bm, W)
    return u, viol, True


@dataclass(frozen=True)
class Cbf:
    """Exponential-CBF safety filter on the attraction controller, closed form.

    Parameters
    ----------
    k_eta, k_d : float
        Gains of the nominal control ``k_eta (eta - xi) - k_d xi'``.
    r : float
        Protected radius, m.
    a_1, a_2 : float
        CBF coefficients, s^-1.
    sense : float
        Sensing radius: obstacles farther away give no constraint, m.
    """

    k_eta: float
    k_d: float
    r: float
    a_1: float
    a_2: float
    sense: float = math.inf
    name: str = "cbf"
    #: Whether ``step`` ignores its memory (runs in continuous time).
    memoryless: ClassVar[bool] = True

    def __post_init__(self) -> None:
        for n in ("k_eta", "k_d", "r", "a_1", "a_2"):
            object.__setattr__(self, n, _positive(n, getattr(self, n)))
        object.__setattr__(self, "sense", _pos_or_inf("sense", self.sense))

    @classmethod
    def matched(cls, gains: Gains, geometry: Geometry) -> Cbf:
        """Parameters by the stated rule of ``docs/baselines.md`` (nothing tuned).

        Nominal gains from MAPOF's attraction mode; ``r = r_m`` (MAPOF's security
        radius); ``sense = inf`` (every obstacle constrains from ``t = 0``, as the
        textbook filter does; ``sense = r_d`` breaks the ECBF premise
        ``h' + a_1 h >= 0`` at detection, see ``docs/baselines.md``); ``a_1, a_2`` the
        poles of the attraction mode,
        ``s^2 + k_d s + k_eta``, i.e. ``a_1 + a_2 = k_d`` and ``a_1 a_2 = k_eta``
        (real for the paper's gains; complex poles are rejected): the barrier may
        decay as fast as the attraction mode's own error does.

        Examples
        --------
        >>> from mapof_hybrid.model import paper
        >>> c = Cbf.matched(paper.GAINS, paper.GEOMETRY)
        >>> round(c.a_1 + c.a_2, 12), round(c.a_1 * c.a_2, 12)
        (4.37, 3.77)
        """
        disc = gains.k_d**2 - 4.0 * gains.k_eta
        if disc < 0:
            raise ParameterError(f"k_d^2 - 4 k_eta = {disc:.6g} < 0: the attraction poles are "
                                 "complex; pass a_1, a_2 explicitly")
        s = math.sqrt(disc)
        return cls(k_eta=gains.k_eta, k_d=gains.k_d, r=geometry.r_m,
                   a_1=0.5 * (gains.k_d - s), a_2=0.5 * (gains.k_d + s))

    def nominal(self, xi: Array, v: Array, eta: Array) -> Array:
        """``u_nom = k_eta (eta - xi) - k_d xi'``."""
        return self.k_eta * (eta - xi) - self.k_d * v

    def initial_memory(self) -> Any:
        return None

    def step(self, memory: Any, t: float, xi: Array, v: Array, eta: Array,
             zetas: Array) -> tuple[Array, Any, bool, Any]:
        """One filter step: ``(u, active rows (by obstacle index), flagged, memory)``."""
        A, b, idx = _rows(self, xi, v, zetas)
        u, act, flag = cbf_filter(self.nominal(xi, v, eta), A, b)
        return u, tuple(int(idx[i]) for i in act), flag, None


def _rows(c: Cbf | CbfQp, xi: Array, v: Array,
          zetas: Array) -> tuple[Array, Array, NDArray[np.int64]]:
    """CBF rows of the sensed obstacles, and the obstacle index of each row.

    The arithmetic of :func:`cbf_constraints` without its input conversions (hot loop).
    """
    p = xi[None, :] - zetas
    d = np.sqrt(p[:, 0] ** 2 + p[:, 1] ** 2)
    idx = np.arange(len(d)) if c.sense == math.inf else np.flatnonzero(d < c.sense)
    if len(idx) < len(d):
        p, d = p[idx], d[idx]
    if len(d) and d.min() == 0.0:
        raise ParameterError(f"xi = {xi.tolist()} is on an obstacle: the CBF row is undefined")
    b = (-(v @ v) - (c.a_1 + c.a_2) * (p @ v) - 0.5 * c.a_1 * c.a_2 * (d * d - c.r * c.r)) / d
    return p / d[:, None], b, idx


# --------------------------------------------------------------------------- cvxpy QP
_PROBLEMS: dict[tuple[int, float, float], Any] = {}
#: Tight interior-point tolerances: the L1 penalty puts W ~ 1e5 in the objective, and
#: Clarabel's defaults then leave ~2e-4 m/s^2 of error in u (measured).
_CLARABEL_OPTS = {"tol_gap_abs": 1e-12, "tol_gap_rel": 1e-12, "tol_feas": 1e-12,
                  "tol_ktratio": 1e-10}


def _problem(m: int, u_max: float, W: float) -> Any:
    """The parametrised QP for ``m`` rows (built once per process and reused)."""
    key = (m, u_max, W)
    if key not in _PROBLEMS:
        import cvxpy as cp

        u = cp.Variable(2)
        s = cp.Variable(m, nonneg=True)
        un, A, b = cp.Parameter(2), cp.Parameter((m, 2)), cp.Parameter(m)
        cons = [A @ u + s >= b]
        if math.isfinite(u_max):
            cons += [u <= u_max, u >= -u_max]
        prob = cp.Problem(cp.Minimize(cp.sum_squares(u - un) + W * cp.sum(s)), cons)
        _PROBLEMS[key] = (prob, u, s, un, A, b)
    return _PROBLEMS[key]


def qp_solve_cvxpy(u_nom: ArrayLike, A: ArrayLike, b: ArrayLike, *, u_max: float = math.inf,
                   W: float = QP_SLACK_WEIGHT) -> tuple[Array, Array]:
    """The slack QP of the module docstring through cvxpy + Clarabel: ``(u, s)``.

    Raises
    ------
    SimulationError
        Status other than ``optimal``, or a solution that violates the box or
        ``A u + s >= b``, ``s >= 0`` by more than 1e-6 (re-checked here).
    """
    Am = np.asarray(A, dtype=float).reshape(-1, 2)
    bm = np.asarray(b, dtype=float).reshape(-1)
    prob, u, s, un, Ap, bp = _problem(len(bm), float(u_max), float(W))
    un.value, Ap.value, bp.value = np.asarray(u_nom, dtype=float), Am, bm
    prob.solve(solver="CLARABEL", **_CLARABEL_OPTS)
    if prob.status != "optimal" or u.value is None:
        raise SimulationError(f"CBF QP: solver status {prob.status!r}")
    uv, sv = np.asarray(u.value, dtype=float), np.asarray(s.value, dtype=float)
    res = min(float(np.min(Am @ uv + sv - bm, initial=0.0)), float(np.min(sv, initial=0.0)),
              float(np.min(u_max - np.abs(uv))))
    if res < -1e-6 * (1.0 + float(np.max(np.abs(bm), initial=0.0))):
        raise SimulationError(f"CBF QP: solution violates its constraints by {-res:.3g}")
    return uv, sv


@dataclass(frozen=True)
class CbfQp:
    """Exponential-CBF filter with an input box, solved as a QP (cvxpy + Clarabel).

    Parameters as :class:`Cbf`, plus ``u_max`` (box ``|u_x|, |u_y| <= u_max``, m/s^2)
    and the slack weight ``W``.

    Notes
    -----
    Exact shortcuts (``shortcut=True``), by the KKT conditions: a solution of a
    relaxation that is feasible for the full problem solves it. So if
    ``clip(u_nom, -u_max, u_max)`` meets every row (box-only relaxation), or the
    closed-form solution without the box (:func:`cbf_filter`) lies in the box and
    is feasible, that is returned and cvxpy is not called; cvxpy solves the steps
    where the box and a row are both binding, or the hard problem is infeasible.
    ``shortcut=False`` solves every step with cvxpy (same answers to the solver's
    tolerance, tested). The step is flagged when a slack exceeds ``1e-6`` m/s^2.
    """

    k_eta: float
    k_d: float
    r: float
    a_1: float
    a_2: float
    sense: float = math.inf
    u_max: float = math.inf
    W: float = QP_SLACK_WEIGHT
    shortcut: bool = True
    name: str = "cbf-qp"
    #: Whether ``step`` ignores its memory (runs in continuous time).
    memoryless: ClassVar[bool] = True

    def __post_init__(self) -> None:
        for n in ("k_eta", "k_d", "r", "a_1", "a_2", "W"):
            object.__setattr__(self, n, _positive(n, getattr(self, n)))
        for n in ("sense", "u_max"):
            object.__setattr__(self, n, _pos_or_inf(n, getattr(self, n)))

    @classmethod
    def matched(cls, gains: Gains, geometry: Geometry) -> CbfQp:
        """As :meth:`Cbf.matched`, with ``u_max = k_zeta r_m`` per axis: the magnitude
        of MAPOF's ``F_4`` at the security circle (Eq. 8), a bound MAPOF's own design
        reaches near an obstacle."""
        c = Cbf.matched(gains, geometry)
        return cls(k_eta=c.k_eta, k_d=c.k_d, r=c.r, a_1=c.a_1, a_2=c.a_2, sense=c.sense,
                   u_max=gains.k_zeta * geometry.r_m)

    def nominal(self, xi: Array, v: Array, eta: Array) -> Array:
        return self.k_eta * (eta - xi) - self.k_d * v

    def initial_memory(self) -> Any:
        return None

    def step(self, memory: Any, t: float, xi: Array, v: Array, eta: Array,
             zetas: Array) -> tuple[Array, Any, bool, Any]:
        """One QP step: ``(u, active rows (obstacle indices), flagged, memory)``."""
        A, b, idx = _rows(self, xi, v, zetas)
        if self.shortcut:
            un = self.nominal(xi, v, eta)
            uc = np.clip(un, -self.u_max, self.u_max)
            if _feasible(A, b, uc):
                return uc, (), False, None
            uf, act0, flag0 = cbf_filter(un, A, b)
            if not flag0 and np.all(np.abs(uf) <= self.u_max):
                return uf, tuple(int(idx[i]) for i in act0), False, None
        u, s = qp_solve_cvxpy(self.nominal(xi, v, eta), A, b, u_max=self.u_max, W=self.W)
        flag = bool(np.max(s, initial=0.0) > 1e-6)
        act = np.flatnonzero(A @ u + s - b <= 1e-6 * (1.0 + np.abs(b)))
        return u, tuple(int(idx[i]) for i in act), flag, None
