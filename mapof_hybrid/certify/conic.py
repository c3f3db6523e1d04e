"""The dwell-time LMIs as a conic program for Clarabel's own API (the fast route).

The same problem as the cvxpy model of :mod:`mapof_hybrid.certify.lmi` (the
reference route): maximise ``t <= 1`` subject to ``I <= P <= gamma I`` and every
strict LMI ``<= -t I``. Each constraint is a symmetric matrix ``S(x) = S_0 + sum_v
x_v S_v >= 0`` affine in the variables ``x = (t, entries of every P)``; it becomes
rows ``s = b - A x`` of one cone:

* ``n = 2``: ``[[a, b], [b, c]] >= 0`` iff ``(a + c, a - c, 2 b)`` lies in the
  second-order cone (``a + c >= sqrt((a - c)^2 + 4 b^2)`` is ``a, c >= 0, a c >= b^2``),
  the same set as the PSD cone and about 5x cheaper per solve;
* ``n >= 3``: Clarabel's PSD triangle cone (upper triangle by columns, off-diagonal
  entries scaled by ``sqrt 2``);
* ``n = 1``: the nonnegative cone.

No cvxpy canonicalisation: the coefficients are assembled with numpy and Clarabel
is called directly. The answer is only a candidate: :mod:`~mapof_hybrid.certify.lmi`
rounds it to rationals and re-verifies it exactly.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import CertificateError
from .switching_graph import ClockAutomaton

__all__ = ["solve_conic"]

Array = NDArray[np.float64]


def _basis(n: int) -> Array:
    """Symmetric basis ``E_ii``, ``E_ij + E_ji`` (i < j): shape (n(n+1)/2, n, n)."""
    out = []
    for i in range(n):
        for j in range(i, n):
            B = np.zeros((n, n))
            B[i, j] = B[j, i] = 1.0
            out.append(B)
    return np.array(out)


def _cone_map(n: int) -> Array:
    """Rows ``W_r`` with cone entry ``s_r = <W_r, S>`` for symmetric ``S``."""
    if n == 1:
        return np.ones((1, 1, 1))
    if n == 2:
        return np.array([[[1.0, 0.0], [0.0, 1.0]], [[1.0, 0.0], [0.0, -1.0]],
                         [[0.0, 1.0], [1.0, 0.0]]])
    rows = []
    for j in range(n):
        for i in range(j + 1):
            W = np.zeros((n, n))
            if i == j:
                W[i, i] = 1.0
            else:
                W[i, j] = W[j, i] = 1.0 / math.sqrt(2.0)
            rows.append(W)
    return np.array(rows)


def _clarabel_solve(P: Any, q: Array, A: Any, b: Array, cones: list[Any]) -> tuple[str, Array]:
    """One Clarabel solve: (status name, primal x). A seam for tests that inject faults."""
    import clarabel

    settings = clarabel.DefaultSettings()
    settings.verbose = False
    sol = clarabel.DefaultSolver(P, q, A, b, cones, settings).solve()
    return str(sol.status), np.asarray(sol.x, dtype=float)


#: Clarabel statuses accepted as a candidate (as cvxpy's "optimal", "optimal_inaccurate").
STATUS = {"Solved": "optimal", "AlmostSolved": "optimal_inaccurate"}


def solve_conic(
    aut: ClockAutomaton, As: Mapping[int, Array], method: str, segments: int, gamma: float
) -> tuple[str, float, dict[str, list[Array]]]:
    """Solve the LMIs of ``aut`` (see the module docstring).

    Returns
    -------
    (status, t, P)
        ``status`` as cvxpy names it (``"optimal"``, ``"optimal_inaccurate"``) or
        Clarabel's own name; ``t`` the margin; ``P[location]`` one matrix per breakpoint.

    Raises
    ------
    CertificateError
        The solver raised, or returned non-finite numbers (``condition="solve"``).
    """
    import scipy.sparse as sp
    from scipy.linalg import expm

    try:
        import clarabel
    except ImportError:  # pragma: no cover - clarabel is a dependency
        raise CertificateError("the Clarabel solver is not installed (pip install clarabel)",
                               status="not installed") from None

    n = next(iter(As.values())).shape[0]
    Bs = _basis(n)
    nb = len(Bs)
    W = _cone_map(n)
    WB = np.einsum("rij,bij->rb", W, Bs)  # cone rows of P itself, per basis entry
    wI = np.einsum("rij,ij->r", W, np.eye(n))  # cone rows of the identity
    # variable layout: t, then nb entries per (location, breakpoint)
    offset: dict[tuple[str, int], int] = {}
    nvar = 1
    bps: dict[str, list[Any]] = {}
    for loc in aut.locations:
        bp = [0] if method == "expm" else list(aut.breakpoints(loc.name, segments))
        bps[loc.name] = bp
        for k in range(len(bp)):
            offset[(loc.name, k)] = nvar
            nvar += nb
    # each term: (first cone row, first variable, (m, nb) cone-row coefficients of S);
    # one vectorised assembly at the end (Clarabel: s = b - A x, so A = -coefficients)
    t_rows: list[int] = []
    t_offs: list[int] = []
    t_coefs: list[Array] = []
    tt_rows: list[int] = []
    tt_coefs: list[float] = []
    bvec: list[Array] = []
    m = len(W)
    r0 = 0

    def con(terms: list[tuple[int, Array]], const: Array, t_coef: float) -> None:
        """Rows of ``S = S_0 + sum x_block C_block + t_coef t I >= 0`` (cone rows of
        ``S_0`` in ``const``)."""
        nonlocal r0
        for off, C in terms:
            t_rows.append(r0)
            t_offs.append(off)
            t_coefs.append(C)
        if t_coef:
            tt_rows.append(r0)
            tt_coefs.append(t_coef)
        bvec.append(const)
        r0 += m

    lyap = {k: np.einsum("rij,bij->rb", W, np.einsum("ji,bjk->bik", A, Bs)
                         + np.einsum("bij,jk->bik", Bs, A)) for k, A in As.items()}
    for loc in aut.locations:
        bp = bps[loc.name]
        L = lyap[loc.mode]
        for k in range(len(bp)):
            off = offset[(loc.name, k)]
            con([(off, WB)], -wI, 0.0)  # P - I >= 0
            con([(off, -WB)], gamma * wI, 0.0)  # gamma I - P >= 0
        for k in range(len(bp) - 1):
            ih = float(1 / (bp[k + 1] - bp[k]))
            o0, o1 = offset[(loc.name, k)], offset[(loc.name, k + 1)]
            for end in (o0, o1):
                # -(A'P_end + P_end A + ih (P_{k+1} - P_k)) - t I >= 0
                terms = [(end, -L), (o1, -ih * WB), (o0, ih * WB)]
                con(terms, np.zeros(m), -1.0)
        if loc.tail:
            con([(offset[(loc.name, len(bp) - 1)], -L)], np.zeros(m), -1.0)
    for e in aut.edges:
        src = aut.location(e.src)
        od = offset[(e.dst, 0)]
        if method == "expm":
            E = expm(As[src.mode] * float(src.horizon))
            G = np.einsum("rij,bij->rb", W, np.einsum("ji,bjk,kl->bil", E, Bs, E))
            con([(offset[(e.src, 0)], WB), (od, -G)], np.zeros(m), -1.0)
            continue
        for k, tk in enumerate(bps[e.src]):
            if tk >= e.after:  # P_src(tau_k) - P_dst(0) - t I >= 0
                con([(offset[(e.src, k)], WB), (od, -WB)], np.zeros(m), -1.0)
    # t <= 1
    n_lmi = r0
    R_pat = np.repeat(np.arange(m), nb)
    C_pat = np.tile(np.arange(nb), m)
    rows = (np.array(t_rows)[:, None] + R_pat[None, :]).ravel()
    cols = (np.array(t_offs)[:, None] + C_pat[None, :]).ravel()
    data = -np.stack(t_coefs).reshape(-1)
    rows_t = (np.array(tt_rows)[:, None] + np.arange(m)[None, :]).ravel()
    data_t = -(np.array(tt_coefs)[:, None] * wI[None, :]).ravel()
    Amat = sp.csc_matrix(
        (np.concatenate([data, data_t, np.ones(1)]),
         (np.concatenate([rows, rows_t, [n_lmi]]),
          np.concatenate([cols, np.zeros(len(rows_t) + 1, dtype=int)]))),
        shape=(n_lmi + 1, nvar),
    )
    b = np.concatenate(bvec + [np.ones(1)])
    cone = (clarabel.SecondOrderConeT(3) if n == 2 else clarabel.PSDTriangleConeT(n)
            if n > 2 else clarabel.NonnegativeConeT(1))
    cones = [cone] * (n_lmi // m) + [clarabel.NonnegativeConeT(1)]
    q = np.zeros(nvar)
    q[0] = -1.0
    try:
        status, x = _clarabel_solve(sp.csc_matrix((nvar, nvar)), q, Amat, b, cones)
    except Exception as exc:  # noqa: BLE001 - any solver fault is reported, never raw
        raise CertificateError(
            f"solver failure: Clarabel raised {type(exc).__name__}: {exc}",
            status="solver_error", condition="solve",
        ) from None
    status = STATUS.get(status, status)
    if status not in ("optimal", "optimal_inaccurate"):
        return status, -math.inf, {}
    if x.shape != (nvar,) or not np.all(np.isfinite(x)):
        raise CertificateError(
            f"solver failure: Clarabel reported {status} but returned non-finite or "
            f"mis-shaped values", status=status, condition="solve",
        )
    iu = np.triu_indices(n)
    Ps: dict[str, list[Array]] = {}
    for loc in aut.locations:
        mats = []
        for k in range(len(bps[loc.name])):
            off = offset[(loc.name, k)]
            M = np.zeros((n, n))
            M[iu] = x[off:off + nb]
            mats.append(M + np.triu(M, 1).T)
        Ps[loc.name] = mats
    return status, float(x[0]), Ps
