"""Discrete-time robust semantics of STL on sampled runs (baselines, ZOH, dense samples).

A :class:`SampledTrace` holds the signals at sample times ``t_0 < ... < t_K``; the
robustness of every sub-formula is an array over the samples, and a temporal window
``[t_i + a, t_i + b]`` ranges over the samples inside it (the usual discrete-time
semantics of S-TaLiRo / rtamt's discrete mode; an empty window: ``G`` true, ``F`` and
``U`` false). Nothing is interpolated between samples. Used for the sampled-data
baselines (:class:`~mapof_hybrid.baselines.zoh.ZohRun`) and, on dense samples of exact
runs, as the independent check of :mod:`~mapof_hybrid.spec.exact`.

References
----------
Fainekos and Pappas, "Robustness of temporal logic specifications for continuous-time
signals", TCS 2009 (discrete-time robustness and its sampling error).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import ParameterError
from ..sim.trajectory import HybridTrajectory
from .formula import (
    Always,
    And,
    Atom,
    Const,
    Eventually,
    Formula,
    Implies,
    Not,
    Or,
    Prop,
    Until,
    parse,
)
from .signals import RunSignals

__all__ = ["SampledTrace", "sampled_robustness", "sampled_trace", "trace_from_arrays"]

Array = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class SampledTrace:
    """Signals at sample times.

    Attributes
    ----------
    t : (K,) ndarray
        Increasing sample times, s.
    real : dict
        ``name -> (K,)`` array for quantitative signals (``"dist_obstacle[j]"`` for one
        obstacle).
    discrete : dict
        ``name -> (K,)`` int array for discrete signals (``"mode"``, ...).
    """

    t: Array
    real: dict[str, Array] = field(repr=False)
    discrete: dict[str, NDArray[np.int64]] = field(repr=False)

    def __post_init__(self) -> None:
        t = np.asarray(self.t, dtype=float)
        if t.ndim != 1 or len(t) == 0 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
            raise ParameterError("sample times must be a non-empty, finite, strictly "
                                 "increasing 1-D array")
        for k, v in list(self.real.items()) + list(self.discrete.items()):
            if np.shape(v) != t.shape:
                raise ParameterError(f"signal {k!r} has shape {np.shape(v)}, the times "
                                     f"{t.shape}")
        object.__setattr__(self, "t", t)

    def signal(self, name: str, index: int | None = None) -> Array:
        key = name if index is None else f"{name}[{index}]"
        if key == "t":
            return self.t
        if key in self.real:
            return self.real[key]
        if key in self.discrete:
            return self.discrete[key].astype(float)
        raise ParameterError(f"the sampled trace has no signal {key!r}; it has "
                             f"{', '.join(sorted(['t', *self.real, *self.discrete]))}")


def trace_from_arrays(t: ArrayLike, xi: ArrayLike, v: ArrayLike, *,
                      obstacles: ArrayLike = (), target: ArrayLike | None = None,
                      discrete: dict[str, Any] | None = None) -> SampledTrace:
    """A :class:`SampledTrace` from positions and velocities at sample times.

    Parameters
    ----------
    t : (K,) array_like
        s.
    xi, v : (K, 2) array_like
        Position (m) and velocity (m/s).
    obstacles : (J, 2) array_like
        Obstacle positions (``dist_obstacle``), m.
    target : (2,) array_like, optional
        ``dist_target``, m.
    discrete : dict, optional
        Discrete signals (``"mode"``, ...), each ``(K,)`` ints.

    Examples
    --------
    >>> tr = trace_from_arrays([0, 1], [[0, 0], [1, 0]], [[1, 0], [1, 0]],
    ...                        obstacles=[[3, 0]])
    >>> float(sampled_robustness("G (dist_obstacle >= 1)", tr))
    1.0
    """
    tt = np.asarray(t, dtype=float)
    X, V = np.asarray(xi, dtype=float), np.asarray(v, dtype=float)
    if X.shape != (len(tt), 2) or V.shape != (len(tt), 2):
        raise ParameterError(f"xi and v must have shape ({len(tt)}, 2), got {X.shape} and "
                             f"{V.shape}")
    real = {"x": X[:, 0], "y": X[:, 1], "vx": V[:, 0], "vy": V[:, 1],
            "speed": np.hypot(V[:, 0], V[:, 1])}
    Z = np.asarray(obstacles, dtype=float).reshape(-1, 2)
    ds = [np.hypot(*(X - z).T) for z in Z]
    for j, d in enumerate(ds):
        real[f"dist_obstacle[{j}]"] = d
    real["dist_obstacle"] = np.min(ds, axis=0) if ds else np.full(len(tt), math.inf)
    if target is not None:
        real["dist_target"] = np.hypot(*(X - np.asarray(target, dtype=float)).T)
    disc = {k: np.asarray(val, dtype=np.int64) for k, val in (discrete or {}).items()}
    return SampledTrace(tt, real, disc)


def sampled_trace(tr: HybridTrajectory, dt: float = 1e-3,
                  extra: ArrayLike = ()) -> SampledTrace:
    """Samples of an exact run every ``dt`` plus its cell ends and ``extra`` times.

    Every signal of :mod:`~mapof_hybrid.spec.formula` is sampled (right-continuous at
    switches), so the discrete semantics on this trace is the dense-sampled robustness
    the exact semantics is tested against.
    """
    if not (math.isfinite(dt) and dt > 0):
        raise ParameterError(f"dt must be finite and > 0, got {dt!r}")
    sig = RunSignals(tr)
    ex = np.asarray(extra, dtype=float)
    ts = np.unique(np.concatenate([np.arange(0.0, sig.t_end, dt), sig.breaks,
                                   ex[(ex >= 0) & (ex <= sig.t_end)]]))
    xi, v = tr.state(ts)
    k = np.maximum(np.searchsorted(sig.stay_t, ts, side="right") - 1, 0)
    modes = np.array([0, 0] + sig.stay_mode, dtype=np.int64)  # index k + 2; 0: none
    disc = {"mode": modes[k + 2], "prev_mode": modes[k + 1], "prev_entry": modes[k],
            "switches": k.astype(np.int64)}
    if len(sig.zone_t):
        j = np.maximum(np.searchsorted(sig.zone_t, ts, side="right") - 1, 0)
        disc["zone"] = np.array(sig.zone_v, dtype=np.int64)[j]
    out = trace_from_arrays(ts, xi, v, obstacles=np.array(tr.scenario.obstacles, dtype=float),
                            target=tr.scenario.eta, discrete=disc)
    prev = np.concatenate([[-np.inf], sig.stay_t])[k]
    out.real["since_switch"] = ts - sig.stay_t[k]
    out.real["last_stay"] = np.where(k >= 1, sig.stay_t[k] - prev, np.inf)
    return out


def _window(t: Array, lo: float, hi: float) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    a = np.searchsorted(t, t + lo - 1e-12, side="left")
    b = np.searchsorted(t, t + hi + 1e-12, side="right")
    return a, b


def _range_op(x: Array, a: NDArray[np.intp], b: NDArray[np.intp], maximum: bool) -> Array:
    """``op(x[a_i:b_i])`` per ``i`` (sparse table; empty ranges give the identity)."""
    n = len(x)
    op = np.maximum if maximum else np.minimum
    ident = -math.inf if maximum else math.inf
    table = [x]
    k = 1
    while 2 * k <= n:
        prev = table[-1]
        table.append(op(prev[:-k], prev[k:]))
        k *= 2
    out = np.full(n, ident)
    length = b - a
    ok = length > 0
    lv = np.zeros(n, dtype=np.intp)
    lv[ok] = np.floor(np.log2(length[ok])).astype(np.intp)
    for i in np.flatnonzero(ok):
        L = lv[i]
        w = 1 << L
        out[i] = op(table[L][a[i]], table[L][b[i] - w])
    return out


def _rob(f: Formula, tr: SampledTrace) -> Array:
    n = len(tr.t)
    if isinstance(f, Atom):
        s = tr.signal(f.signal, f.index)
        return s - f.value if f.op in (">", ">=") else f.value - s
    if isinstance(f, Prop):
        s = tr.signal(f.signal).astype(np.int64)
        ok = np.array([f.holds(int(v)) for v in s], dtype=bool)
        return np.where(ok, math.inf, -math.inf)
    if isinstance(f, Const):
        return np.full(n, math.inf if f.value else -math.inf)
    if isinstance(f, Not):
        return -_rob(f.arg, tr)
    if isinstance(f, And):
        return np.min([_rob(a, tr) for a in f.args], axis=0)
    if isinstance(f, Or):
        return np.max([_rob(a, tr) for a in f.args], axis=0)
    if isinstance(f, Implies):
        return np.maximum(-_rob(f.lhs, tr), _rob(f.rhs, tr))
    if isinstance(f, Always | Eventually):
        a, b = _window(tr.t, f.lo, f.hi)
        return _range_op(_rob(f.arg, tr), a, b, isinstance(f, Eventually))
    if isinstance(f, Until):
        lhs, rhs = _rob(f.lhs, tr), _rob(f.rhs, tr)
        a, b = _window(tr.t, f.lo, f.hi)
        out = np.full(n, -math.inf)
        for i in range(n):
            if b[i] <= a[i]:
                continue
            run = np.minimum.accumulate(lhs[i:b[i]])
            j0 = a[i] - i
            out[i] = np.max(np.minimum(rhs[a[i]:b[i]], run[j0:]))
        return out
    raise ParameterError(f"unknown formula node {f!r}")


def sampled_robustness(formula: str | Formula, trace: SampledTrace, t: float = 0.0) -> float:
    """Discrete-time robustness of ``formula`` at the sample ``t`` (module docstring).

    Raises
    ------
    ParameterError
        A syntax error, a signal the trace lacks, ``t`` not a sample time.
    """
    f = parse(formula) if isinstance(formula, str) else formula
    i = int(np.searchsorted(trace.t, t))
    if i >= len(trace.t) or abs(trace.t[i] - t) > 1e-12:
        raise ParameterError(f"t = {t!r} is not a sample time of the trace")
    return float(_rob(f, trace)[i])
