"""The reference route: the dwell-time LMIs as a parametrised cvxpy model (Clarabel).

Maximise ``t <= 1`` subject to ``I <= P <= gamma I`` and every strict LMI ``<= -t I``;
``cp.Parameter`` for ``1/h`` and for ``exp(A T)' (x) exp(A T)'``, built once per
automaton structure and re-solved. The fast route
(:mod:`~mapof_hybrid.certify.conic`) solves the same program without cvxpy; this one
stays as the modelling reference that the benchmark and the tests compare it with.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import CertificateError
from .switching_graph import ClockAutomaton

Array = NDArray[np.float64]


def _cvxpy() -> Any:
    try:
        import cvxpy as cp
    except ImportError:  # pragma: no cover - cvxpy is a dependency
        raise CertificateError(
            "cvxpy is not installed: LMI certificates need cvxpy and clarabel "
            "(verification of saved certificates does not)",
            status="not installed",
        ) from None
    if "CLARABEL" not in cp.installed_solvers():
        raise CertificateError(
            "the Clarabel solver is not available to cvxpy (pip install clarabel)",
            status="not installed",
        )
    return cp


def _solve_problem(prob: Any) -> None:
    """One Clarabel solve (a seam for tests that inject solver failures)."""
    import warnings

    cp = _cvxpy()
    with warnings.catch_warnings():
        # "optimal_inaccurate" answers are re-verified, so the warning adds nothing
        warnings.simplefilter("ignore", UserWarning)
        prob.solve(solver=cp.CLARABEL)


class _Program:
    """Parametrised SDP for one automaton structure (see the module docstring)."""

    def __init__(
        self, aut: ClockAutomaton, As: Mapping[int, Array], method: str, segments: int,
        gamma: float,
    ) -> None:
        cp = _cvxpy()
        self.method, self.segments, self.As = method, segments, As
        n = next(iter(As.values())).shape[0]
        eye = np.eye(n)
        self.t = cp.Variable()
        self.P: dict[str, list[Any]] = {}
        self.inv_h: dict[str, list[Any]] = {}
        self.K: dict[str, Any] = {}
        cons: list[Any] = [self.t <= 1.0]

        def sym(M: Any) -> Any:
            return (M + M.T) / 2

        for loc in aut.locations:
            A = As[loc.mode]
            nb = 1 if method == "expm" else len(aut.breakpoints(loc.name, segments))
            Ps = [cp.Variable((n, n), symmetric=True) for _ in range(nb)]
            self.P[loc.name] = Ps
            for Pk in Ps:
                cons += [Pk >> eye, Pk << gamma * eye]
            ih = [cp.Parameter(nonneg=True) for _ in range(nb - 1)]
            self.inv_h[loc.name] = ih
            for k in range(nb - 1):
                D = ih[k] * (Ps[k + 1] - Ps[k])
                for end in (k, k + 1):
                    cons.append(sym(A.T @ Ps[end] + Ps[end] @ A + D) << -self.t * eye)
            if loc.tail:
                cons.append(sym(A.T @ Ps[-1] + Ps[-1] @ A) << -self.t * eye)
            if method == "expm":
                self.K[loc.name] = cp.Parameter((n * n, n * n))
        for e in aut.edges:
            Pd = self.P[e.dst][0]
            if method == "expm":
                # vec(E' P E) = (E' (x) E') vec(P), column-major vec
                X = cp.reshape(self.K[e.src] @ cp.vec(Pd, order="F"), (n, n), order="F")
                cons.append(sym(X) - self.P[e.src][0] << -self.t * eye)
                continue
            bp = aut.breakpoints(e.src, segments)
            for k, tk in enumerate(bp):
                if tk >= e.after:
                    cons.append(Pd - self.P[e.src][k] << -self.t * eye)
        self.prob = cp.Problem(cp.Maximize(self.t), cons)

    def solve(self, aut: ClockAutomaton) -> tuple[str, float, dict[str, list[Array]]]:
        from scipy.linalg import expm

        cp = _cvxpy()
        for loc in aut.locations:
            if self.method == "expm":
                E = expm(self.As[loc.mode] * float(loc.horizon))
                self.K[loc.name].value = np.kron(E.T, E.T)
            else:
                bp = aut.breakpoints(loc.name, self.segments)
                for k, p in enumerate(self.inv_h[loc.name]):
                    p.value = float(1 / (bp[k + 1] - bp[k]))
        try:
            _solve_problem(self.prob)
        except cp.error.SolverError as exc:
            raise CertificateError(
                f"solver failure: {exc}", status="solver_error", condition="solve"
            ) from None
        except Exception as exc:  # noqa: BLE001 - any solver fault is reported, never raw
            raise CertificateError(
                f"solver failure: {type(exc).__name__}: {exc}", status="solver_error",
                condition="solve",
            ) from None
        status = str(self.prob.status)
        t = float(self.t.value) if self.t.value is not None else -math.inf
        Ps = {k: [np.asarray(v.value) for v in vs] for k, vs in self.P.items()}
        return status, t, Ps


def _structure(aut: ClockAutomaton, method: str, segments: int) -> tuple[Any, ...]:
    if method == "expm":
        return tuple((e.src, e.dst) for e in aut.edges)
    key: list[tuple[Any, ...]] = []
    for loc in aut.locations:
        bp = aut.breakpoints(loc.name, segments)
        key.append((loc.name, len(bp)))
    for e in aut.edges:
        bp = aut.breakpoints(e.src, segments)
        key.append((e.src, e.dst, sum(1 for t in bp if t >= e.after)))
    return tuple(key)


