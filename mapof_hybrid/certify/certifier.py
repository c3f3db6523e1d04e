"""Solve, round to rationals, verify: one step of every dwell-time search.

:class:`_Certifier` runs one solver route (:data:`ROUTES`) on the rules of one step,
rounds the Lyapunov matrices to exact rationals, builds the
:class:`~mapof_hybrid.certify.verify.DwellCertificate` with its claim and returns it
only if :meth:`~mapof_hybrid.certify.verify.DwellCertificate.verify` passes; also the
input checks shared by the searches of :mod:`mapof_hybrid.certify.lmi`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from fractions import Fraction
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import CertificateError, ParameterError
from .switching_graph import ClockAutomaton, SwitchingGraph
from .verify import DwellCertificate, to_fractions

Array = NDArray[np.float64]


#: Margin below which a solver answer is treated as infeasible.
T_MIN_MARGIN = 1e-9


# --------------------------------------------------------------------------- input checks
def _matrices(As: Sequence[ArrayLike] | Mapping[int, ArrayLike], name: str) -> dict[int, Array]:
    if isinstance(As, (str, bytes)) or not isinstance(As, (Mapping, Sequence, np.ndarray)):
        raise ParameterError(f"{name} must be a sequence or mapping of matrices, got {As!r}")
    items = As.items() if isinstance(As, Mapping) else enumerate(As, start=1)
    out: dict[int, Array] = {}
    shape = None
    for k, A in items:
        try:
            raw = np.asarray(A)
            if np.iscomplexobj(raw):
                raise ParameterError(
                    f"{name}[{k}] must be a real matrix, got complex entries {raw.tolist()!r}"
                )
            a = np.asarray(raw, dtype=float)
        except (TypeError, ValueError) as exc:
            if isinstance(exc, ParameterError):
                raise
            raise ParameterError(
                f"{name}[{k}] must be a real square matrix of numbers, got {A!r}"
            ) from None
        if a.ndim != 2 or a.shape[0] != a.shape[1] or a.shape[0] == 0:
            raise ParameterError(f"{name}[{k}] must be a square matrix, got shape {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ParameterError(f"{name}[{k}] must be finite, got {a.tolist()!r}")
        if shape is not None and a.shape != shape:
            raise ParameterError(
                f"{name}: all matrices must have the same shape, got {shape} and {a.shape}"
            )
        shape = a.shape
        out[int(k)] = a
    if not out:
        raise ParameterError(f"{name} must contain at least one matrix")
    return out


def _require_hurwitz(As: Mapping[int, Array], name: str) -> None:
    for k, A in As.items():
        re = float(np.max(np.linalg.eigvals(A).real))
        if re >= 0.0:
            raise ParameterError(
                f"{name}[{k}] must be Hurwitz (all eigenvalues with Re < 0), "
                f"got max Re = {re:.6g}"
            )


def _positive_time(name: str, v: float) -> float:
    try:
        f = float(v)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a finite time > 0 s, got {v!r}") from None
    if isinstance(v, bool) or not math.isfinite(f) or f <= 0.0:
        raise ParameterError(f"{name} must be a finite time > 0 s, got {v!r}")
    return f


#: The two solver routes: ``"fast"`` (conic program for Clarabel's own API, second-order
#: cones for 2x2 blocks, python-flint verification, a first probe at the low end of a
#: minimum-dwell search) and ``"reference"`` (the cvxpy model, plain bisection,
#: Fraction / mpmath verification). Both return only re-verified certificates.
ROUTES = ("fast", "reference")


#: Supported number of pieces of the piecewise-linear ``P(tau)`` (each piece adds a
#: block of LMIs; beyond 512 the programs outgrow memory and time on a laptop).
SEGMENTS_RANGE = (1, 512)


def check_segments(segments: object) -> int:
    """``segments`` as an int in :data:`SEGMENTS_RANGE`, or :class:`ParameterError`."""
    lo, hi = SEGMENTS_RANGE
    if isinstance(segments, bool) or not isinstance(segments, (int, np.integer)) \
            or not lo <= int(segments) <= hi:
        raise ParameterError(f"segments must be an integer in [{lo}, {hi}], got {segments!r}")
    return int(segments)


class _Certifier:
    """Solve + round + verify, caching one parametrised program per structure."""

    def __init__(self, As: Mapping[int, Array], method: str, segments: int, gamma: float,
                 route: str = "fast", progress: Callable[[str], None] | None = None):
        if method not in ("expm", "pwl"):
            raise ParameterError(f"method must be 'expm' or 'pwl', got {method!r}")
        check_segments(segments)
        g = float(gamma)
        if not math.isfinite(g) or g <= 1.0:
            raise ParameterError(f"gamma must be a finite number > 1, got {gamma!r}")
        if route not in ROUTES:
            raise ParameterError(f"route must be one of {ROUTES}, got {route!r}")
        self.As, self.method, self.segments, self.gamma = As, method, int(segments), g
        self.route, self.progress, self.steps = route, progress, 0
        self.single = False  # one solve, not a search (see conic._clarabel_solve)
        self.cache: dict[tuple[Any, ...], Any] = {}
        self.last_failure: CertificateError | None = None

    def _solve(self, aut: ClockAutomaton) -> tuple[str, float, dict[str, list[Array]]]:
        if self.route == "fast":
            from .conic import solve_conic

            return solve_conic(aut, self.As, self.method, self.segments, self.gamma,
                               equilibrate=self.single)
        from .cvx_model import _Program, _structure

        key = _structure(aut, self.method, self.segments)
        if key not in self.cache:
            self.cache[key] = _Program(aut, self.As, self.method, self.segments, self.gamma)
        return self.cache[key].solve(aut)

    def __call__(self, aut: ClockAutomaton, value: float, quantity: str,
                 claim: Mapping[str, Any] | None = None) -> DwellCertificate | None:
        if self.method == "expm" and any(not loc.tail for loc in aut.locations):
            raise ParameterError("method 'expm' handles stable modes only; use 'pwl'")
        self.steps += 1
        status, t, Ps = self._solve(aut)
        self.last_failure = None
        out = self._certificate(aut, value, quantity, claim, status, t, Ps)
        if self.progress is not None:
            verdict = ("certified" if out is not None else
                       f"not certified ({self.last_failure.condition})"
                       if self.last_failure is not None else "not certified")
            self.progress(f"{quantity} = {value:.6g} s: step {self.steps}, solver {status}, "
                          f"{verdict}")
        return out

    def _certificate(self, aut: ClockAutomaton, value: float, quantity: str,
                     claim: Mapping[str, Any] | None, status: str, t: float,
                     Ps: dict[str, list[Array]]) -> DwellCertificate | None:
        if status not in ("optimal", "optimal_inaccurate") or not t >= T_MIN_MARGIN:
            self.last_failure = CertificateError(
                f"no certificate at {quantity} = {value:.6g} s: solver status {status}, "
                f"margin {t:.3g}",
                status=status,
                condition="feasibility",
            )
            return None
        if not all(np.all(np.isfinite(M)) for v in Ps.values() for M in v):
            raise CertificateError(
                f"solver failure: status {status} but non-finite Lyapunov matrices",
                status=status, condition="solve",
            )
        bps = {
            loc.name: (aut.breakpoints(loc.name, self.segments) if self.method == "pwl"
                       else (Fraction(0),))
            for loc in aut.locations
        }
        cert = DwellCertificate(
            method=self.method,
            automaton=aut,
            A={k: to_fractions(A, f"A_{k}") for k, A in self.As.items()},
            P={k: tuple(to_fractions(M, f"P_{k}", symmetric=True) for M in v)
               for k, v in Ps.items()},
            breakpoints=bps,
            value=value,
            quantity=quantity,
            solver_status=status,
            margin=t,
            notes=f"{self.method}, segments={self.segments}, gamma={self.gamma:g}",
            **({"rules": "fixed"} if claim is None else dict(claim)),
        )
        try:
            cert.verify(arithmetic="flint" if self.route == "fast" else "fractions")
        except CertificateError as exc:
            self.last_failure = exc
            return None
        return cert


def _graph_claim(g: SwitchingGraph, default: SwitchingGraph, rules: str) -> dict[str, Any]:
    """The claim fields of rules on graph ``g`` (``"+graph"`` unless it is the default)."""
    same = (g.modes, g.edges) == (default.modes, default.edges)
    return {"rules": rules if same else rules + "+graph", "graph": g}


