"""Switching graphs, clock automata and destabilising periodic switching signals.

A *switching graph* says which mode may follow which. A *clock automaton* adds
dwell rules: each location (a mode, possibly split by how it was entered) runs
a clock ``tau`` that restarts at every switch; an edge ``l -> m`` may be taken
once ``tau >= after``; a location without ``tail`` must be left by
``tau = horizon`` (a maximum dwell, as mode 4's ``T_t``, Eq. 26).

The same automaton drives the LMI certificates (:mod:`mapof_hybrid.certify.lmi`) and
the lower bounds of this module: a periodic signal that respects the rules and
whose monodromy matrix ``prod exp(A_i t_i)`` has spectral radius > 1 proves
that the rules do not imply stability.

Times are in seconds. Needs numpy and scipy only.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (11) and Table I (switching rules),
Theorem 1 and Corollary 1 (the two rule sets). Geromel & Colaneri (2006),
Allerhand & Shaked (2011), Briat (2015), Xiang & Xiao (2014).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np
from numpy.typing import NDArray

from ..errors import ParameterError

__all__ = [
    "MAPOF_AUTOMATON_RULES",
    "ClockAutomaton",
    "Edge",
    "Location",
    "SwitchingGraph",
    "Witness",
    "closed_walks",
    "critical_dwell",
    "destabilizing_witness",
    "dwell_automaton",
    "mapof_automaton",
    "mapof_graph",
    "unstable_dwell_automaton",
]

Array = NDArray[np.float64]

#: Rules names :func:`mapof_automaton` builds (``docs/certificates.md``, ``docs/design.md``).
MAPOF_AUTOMATON_RULES = ("corollary1", "theorem1", "eq11", "prompt", "prompt_eq11")


def _frac(name: str, value: float | Fraction) -> Fraction:
    if isinstance(value, Fraction):
        return value
    v = float(value)
    if not math.isfinite(v) or v < 0.0:
        raise ParameterError(f"{name} must be a finite time >= 0 s, got {value!r}")
    return Fraction(v)


@dataclass(frozen=True)
class SwitchingGraph:
    """Which switches ``i -> j`` are allowed (a directed graph without self-loops).

    Parameters
    ----------
    modes : tuple of int
    edges : frozenset of (int, int)

    Raises
    ------
    ParameterError
        An edge naming an unknown mode, or a self-loop.
    """

    modes: tuple[int, ...]
    edges: frozenset[tuple[int, int]]

    def __post_init__(self) -> None:
        ms = tuple(int(m) for m in self.modes)
        object.__setattr__(self, "modes", ms)
        es = frozenset((int(i), int(j)) for i, j in self.edges)
        for i, j in es:
            if i not in ms or j not in ms:
                raise ParameterError(f"edge {i}->{j} names a mode not in {ms}")
            if i == j:
                raise ParameterError(f"self-loop {i}->{i} is not a switch")
        object.__setattr__(self, "edges", es)

    @classmethod
    def complete(cls, modes: Iterable[int]) -> SwitchingGraph:
        """Every switch between distinct modes allowed (arbitrary switching)."""
        ms = tuple(modes)
        return cls(ms, frozenset((i, j) for i in ms for j in ms if i != j))

    def successors(self, i: int) -> tuple[int, ...]:
        """Modes reachable from ``i`` in one switch, sorted."""
        return tuple(sorted(j for (a, j) in self.edges if a == i))


def mapof_graph(*, unstable: bool = True, restricted: bool = False) -> SwitchingGraph:
    """The MAPOF switching graph of Eq. (11) / Table I.

    Parameters
    ----------
    unstable : bool, default True
        Include mode 4. Without it: modes 1, 2, 3, all switches among them.
    restricted : bool, default False
        Drop ``1 -> 4`` and ``4 -> 1``. Eq. (11) allows them, and geometrically
        the half of the security disk facing the target borders zone 1, so the
        full graph is the default; the restricted one models a UAV that only
        meets the disk from the avoidance zones 2, 3.
    """
    stable = (1, 2, 3)
    edges = {(i, j) for i in stable for j in stable if i != j}
    if unstable:
        edges |= {(i, 4) for i in stable} | {(4, i) for i in stable}
        if restricted:
            edges -= {(1, 4), (4, 1)}
        return SwitchingGraph((1, 2, 3, 4), frozenset(edges))
    return SwitchingGraph(stable, frozenset(edges))


@dataclass(frozen=True)
class Location:
    """A location of a clock automaton.

    Parameters
    ----------
    name : str
    mode : int
        The mode whose matrix ``A`` flows here.
    horizon : Fraction
        Clock range ``[0, horizon]`` over which a clock-dependent Lyapunov
        matrix may vary (s). For the exponential (Geromel-Colaneri) method it is
        the dwell time of the location.
    tail : bool
        True if the location may be kept beyond ``horizon`` (stable modes);
        False if it must be left by then (maximum dwell, unstable mode).
    """

    name: str
    mode: int
    horizon: Fraction
    tail: bool = True


@dataclass(frozen=True)
class Edge:
    """A switch ``src -> dst`` allowed once the clock of ``src`` is ``>= after`` (s)."""

    src: str
    dst: str
    after: Fraction


@dataclass(frozen=True)
class ClockAutomaton:
    """Locations and guarded edges; see the module docstring for the semantics.

    Raises
    ------
    ParameterError
        Duplicate names, edges naming unknown locations, a guard beyond the
        horizon, or a location without tail and without out-edges.
    """

    locations: tuple[Location, ...]
    edges: tuple[Edge, ...]
    description: str = field(default="")

    def __post_init__(self) -> None:
        names = [loc.name for loc in self.locations]
        if len(set(names)) != len(names):
            raise ParameterError(f"location names must be unique, got {names}")
        by = {loc.name: loc for loc in self.locations}
        for e in self.edges:
            if e.src not in by or e.dst not in by:
                raise ParameterError(f"edge {e.src}->{e.dst} names an unknown location")
            if e.after > by[e.src].horizon:
                raise ParameterError(
                    f"edge {e.src}->{e.dst}: guard {float(e.after)} s exceeds the horizon "
                    f"{float(by[e.src].horizon)} s of {e.src}"
                )
        for loc in self.locations:
            if not loc.tail and not any(e.src == loc.name for e in self.edges):
                raise ParameterError(f"location {loc.name} has a maximum dwell but no exit")

    def location(self, name: str) -> Location:
        """The location called ``name``."""
        for loc in self.locations:
            if loc.name == name:
                return loc
        raise ParameterError(f"no location {name!r}")

    def out_edges(self, name: str) -> tuple[Edge, ...]:
        """Edges leaving ``name``."""
        return tuple(e for e in self.edges if e.src == name)

    def breakpoints(self, name: str, segments: int) -> tuple[Fraction, ...]:
        """Clock values of the vertices of a piecewise-linear ``P(tau)``.

        ``segments`` equal pieces of ``[0, horizon]`` plus every guard value of
        the location's out-edges, so each guard sits on a vertex.
        """
        loc = self.location(name)
        H = loc.horizon
        if H == 0:
            return (Fraction(0),)
        pts = {H * k / segments for k in range(segments + 1)}
        pts |= {e.after for e in self.out_edges(name)}
        return tuple(sorted(pts))

    def lifted(self, mapping: Callable[[Location], Location]) -> ClockAutomaton:
        """A copy with every location transformed by ``mapping`` (names kept)."""
        return ClockAutomaton(
            tuple(mapping(loc) for loc in self.locations), self.edges, self.description
        )


def dwell_automaton(
    graph: SwitchingGraph, T: float | Fraction | Mapping[int, float | Fraction]
) -> ClockAutomaton:
    """Stable modes with (mode-dependent) minimum dwell ``T``: each switch out of mode i
    waits ``T_i`` (the rule of Theorem 1 among modes 1, 2, 3, Eq. 11)."""
    Ts = T if isinstance(T, Mapping) else {m: T for m in graph.modes}
    locs = tuple(Location(str(m), m, _frac(f"T_{m}", Ts[m]), True) for m in graph.modes)
    edges = tuple(
        Edge(str(i), str(j), _frac(f"T_{i}", Ts[i])) for (i, j) in sorted(graph.edges)
    )
    return ClockAutomaton(locs, edges, f"minimum dwell {dict(Ts)} s on graph {graph.modes}")


def unstable_dwell_automaton(
    n_stable: int, n_unstable: int, *, T_min: float | Fraction, T_u: float | Fraction
) -> ClockAutomaton:
    """Stable modes ``s1..`` (dwell >= ``T_min`` before any switch) and unstable modes
    ``u1..`` (dwell <= ``T_u``, left at any time); every stable mode may switch to any
    other mode, an unstable one only to a stable one. Mode numbers: stable 1..n_s,
    unstable n_s+1..n_s+n_u."""
    Tm, Tu = _frac("T_min", T_min), _frac("T_u", T_u)
    S = [Location(f"s{k}", k, Tm, True) for k in range(1, n_stable + 1)]
    U = [Location(f"u{k}", n_stable + k, Tu, False) for k in range(1, n_unstable + 1)]
    edges = [Edge(a.name, b.name, Tm) for a in S for b in S + U if a is not b]
    edges += [Edge(u.name, s.name, Fraction(0)) for u in U for s in S]
    return ClockAutomaton(
        tuple(S + U), tuple(edges), f"stable dwell >= {float(Tm)} s, unstable <= {float(Tu)} s"
    )


def mapof_automaton(
    *,
    T_D1: float | Fraction,
    T_D2: float | Fraction,
    T_t: float | Fraction,
    rules: str = "corollary1",
    graph: SwitchingGraph | None = None,
) -> ClockAutomaton:
    """The MAPOF dwell rules as a clock automaton.

    Location ``"p"`` is stable mode p entered from a stable mode, ``"p*"`` stable
    mode p entered from mode 4, ``"4"`` mode 4 (left by ``T_t``, Eq. 26).

    ``rules="theorem1"``: every switch out of ``p`` after ``T_D1``, out of ``p*`` after
    ``T_D2`` (what the proof of Theorem 1 uses: each visit to 4 is followed by a
    ``T_D2`` dwell). ``rules="corollary1"``: as ``theorem1`` but ``p -> 4`` at any
    time. In both, the stable mode entered after 4 is held ``T_D2`` even if the UAV
    re-enters the security disk, as the text after Corollary 1 says.
    ``rules="eq11"``: Eq. (11) read literally, mode 4 is entered as soon as
    ``sigma_s = 4`` from ``p`` and from ``p*``; then 4, p*, 4, ... with vanishing
    stable visits is allowed and no ``T_D2`` stabilises (``rho(exp(A_4 T_t)) > 1``).
    (The bullets before Eq. 11 would give ``p* -> 4`` after ``T_D1``; for the paper's
    gains 4 (0.5 s), 2 (1.6 s), ... then diverges: see ``docs/certificates.md``.)

    ``rules="prompt"`` (the PROMPT remedy of :mod:`mapof_hybrid.model.supervisor`, not
    in the paper): as ``corollary1``, but the attraction location ``1`` (entered from a
    stable mode) may switch to 2, 3 or 4 at once; every location entered from mode 4,
    ``1*`` included, is still held ``T_D2`` (the hold after the unstable mode the text
    after Corollary 1 prescribes). ``rules="prompt_eq11"``: the supervisor's
    ``Rules.PROMPT`` exactly (edge for edge, tested by enumerating its steps): ``1`` and
    ``1*`` are left at once for any mode, every stable location enters 4 at once;
    like ``eq11`` it allows 4, 1*, 4, ... and no ``T_D2`` stabilises it.
    ``docs/design.md`` compares the readings.
    """
    g = mapof_graph() if graph is None else graph
    if rules not in MAPOF_AUTOMATON_RULES:
        raise ParameterError(
            f"rules must be one of {', '.join(map(repr, MAPOF_AUTOMATON_RULES))}, "
            f"got {rules!r}"
        )
    prompt = rules in ("prompt", "prompt_eq11")
    d1, d2, tt = _frac("T_D1", T_D1), _frac("T_D2", T_D2), _frac("T_t", T_t)
    if d2 < d1:
        raise ParameterError(f"T_D2 must be >= T_D1 (Section III-C), got {d2} < {d1}")
    stable = [m for m in g.modes if m != 4]
    locs = [Location(str(p), p, d1, True) for p in stable]
    locs += [Location(f"{p}*", p, d2, True) for p in stable if (4, p) in g.edges]
    if 4 in g.modes:
        locs.append(Location("4", 4, tt, False))
    names = {loc.name for loc in locs}
    edges: list[Edge] = []
    for p in stable:
        for src, start in ((str(p), d1), (f"{p}*", d2)):
            if src not in names:
                continue
            for q in g.successors(p):
                if prompt and p == 1 and (src == "1" or rules == "prompt_eq11"):
                    # PROMPT: attraction is left for any other mode at once
                    edges.append(Edge(src, str(q), Fraction(0)))
                elif q != 4:
                    edges.append(Edge(src, str(q), start))
                elif rules in ("eq11", "prompt_eq11") or (
                        rules in ("corollary1", "prompt") and src == str(p)):
                    edges.append(Edge(src, "4", Fraction(0)))
                else:
                    edges.append(Edge(src, "4", start))
    if "4" in names:
        edges += [Edge("4", f"{p}*", Fraction(0)) for p in g.successors(4)]
    return ClockAutomaton(
        tuple(locs),
        tuple(edges),
        f"MAPOF {rules}: T_D1={float(d1)} s, T_D2={float(d2)} s, T_t={float(tt)} s",
    )


# --------------------------------------------------------------------------- lower bounds
def closed_walks(automaton: ClockAutomaton, max_len: int) -> list[tuple[Edge, ...]]:
    """Closed walks of at most ``max_len`` edges, one per rotation class."""
    out: list[tuple[Edge, ...]] = []
    seen: set[tuple[tuple[str, str, Fraction], ...]] = set()
    names = [loc.name for loc in automaton.locations]

    def key(w: tuple[Edge, ...]) -> tuple[tuple[str, str, Fraction], ...]:
        t = [(e.src, e.dst, e.after) for e in w]
        return min(tuple(t[k:] + t[:k]) for k in range(len(t)))

    def dfs(start: str, walk: tuple[Edge, ...]) -> None:
        here = walk[-1].dst if walk else start
        for e in automaton.out_edges(here):
            w = walk + (e,)
            if e.dst == start:
                k = key(w)
                if k not in seen:
                    seen.add(k)
                    out.append(w)
            if len(w) < max_len:
                dfs(start, w)

    for s in names:
        dfs(s, ())
    return out


@dataclass(frozen=True)
class Witness:
    """A periodic switching signal: visit ``locations[k]`` for ``dwells[k]`` seconds.

    ``spectral_radius`` is that of ``exp(A_K t_K) ... exp(A_1 t_1)`` (floating point);
    above 1, the signal makes the linear part diverge.
    """

    locations: tuple[str, ...]
    dwells: tuple[float, ...]
    spectral_radius: float


def _expm_batch(A: Array, ts: Array) -> Array:
    """exp(A t) for every t: eigendecomposition when well conditioned, else scipy."""
    from scipy.linalg import expm

    ts = np.asarray(ts, dtype=float)
    lam, V = np.linalg.eig(A)
    if np.linalg.cond(V) < 1e6:
        Vi = np.linalg.inv(V)
        out = np.einsum("ij,tj,jk->tik", V, np.exp(np.outer(ts, lam)), Vi)
        return np.ascontiguousarray(out.real)
    return np.asarray(expm(A[None, :, :] * ts[:, None, None]))


def _spectral_radius(M: Array) -> Array:
    """Spectral radius of each matrix of a stack (..., n, n); closed form for 2x2
    (``|tr/2 +- sqrt(tr^2/4 - det)|``, ~10x faster than ``eigvals`` on a batch)."""
    if M.shape[-1] != 2:
        return np.asarray(np.max(np.abs(np.linalg.eigvals(M)), axis=-1))
    h = 0.5 * (M[..., 0, 0] + M[..., 1, 1])
    det = M[..., 0, 0] * M[..., 1, 1] - M[..., 0, 1] * M[..., 1, 0]
    sq = np.sqrt((h * h - det).astype(complex))
    return np.maximum(np.abs(h + sq), np.abs(h - sq))


def _window(A_list: Sequence[Array]) -> float:
    """One rotation period of the fastest oscillating mode, or 1 s: the span over which
    the monodromy matrix's direction changes most."""
    im = max(float(np.max(np.abs(np.linalg.eigvals(A).imag))) for A in A_list)
    return 2.0 * math.pi / im if im > 1e-9 else 1.0


def destabilizing_witness(
    automaton: ClockAutomaton,
    As: Mapping[int, Array],
    *,
    max_len: int = 4,
    grid: Mapping[int, int] | None = None,
    starts: int = 3,
) -> Witness | None:
    """The periodic signal of largest monodromy spectral radius found, if it exceeds 1.

    Searches every closed walk of at most ``max_len`` switches; each visit of a
    location ``l`` left by edge ``e`` lasts ``t in [e.after, horizon_l]`` (no tail)
    or ``t in [e.after, e.after + W]`` (tail; ``W = max(2 pi / omega, 2 e.after, 1 s)``
    with ``omega`` the largest imaginary part of an eigenvalue), first on a grid
    (``grid[len(walk)]`` points per visit), then by a bounded local search (Powell)
    from the ``starts`` best grid points.

    Returns
    -------
    Witness or None
        None if no signal with spectral radius > 1 + 1e-7 was found (which proves
        nothing); a Witness proves the rules admit a divergent signal, up to the
        floating-point evaluation of the spectral radius.
    """
    from scipy.linalg import expm
    from scipy.optimize import minimize

    npts = {1: 81, 2: 41, 3: 13, 4: 7} if grid is None else dict(grid)
    W = _window(list(As.values()))
    best: Witness | None = None
    for walk in closed_walks(automaton, max_len):
        bounds = []
        for e in walk:
            loc = automaton.location(e.src)
            lo = float(e.after)
            hi = float(loc.horizon) if not loc.tail else lo + max(W, 2.0 * lo, 1.0)
            bounds.append((lo, hi))
        mats = [np.asarray(As[automaton.location(e.src).mode], dtype=float) for e in walk]
        g = npts.get(len(walk), 5)
        grids = [np.linspace(lo, hi, g) if hi > lo else np.array([lo]) for lo, hi in bounds]
        Es = [_expm_batch(A, gr) for A, gr in zip(mats, grids, strict=True)]
        prod = Es[0]
        for E in Es[1:]:
            prod = np.einsum("bij,ajk->abik", E, prod).reshape(-1, *E.shape[1:])
        rho = _spectral_radius(prod)
        shape = [len(gr) for gr in grids]  # first visit = slowest axis of prod

        def f(t: Array, mats: list[Array] = mats) -> float:
            M = np.eye(mats[0].shape[0])
            for A, ti in zip(mats, t, strict=True):
                M = expm(A * ti) @ M
            return -float(np.max(np.abs(np.linalg.eigvals(M))))

        lo_b = np.array([b[0] for b in bounds])
        hi_b = np.array([b[1] for b in bounds])
        cands = []
        for k in np.argsort(rho)[::-1][:starts]:
            idx = np.unravel_index(int(k), shape)
            t0 = np.array([gr[i] for gr, i in zip(grids, idx, strict=True)])
            cands.append((-f(t0), t0))
            if np.any(hi_b > lo_b):
                res = minimize(f, t0, method="Powell", bounds=bounds, options={"xtol": 1e-7})
                t1 = np.clip(res.x, lo_b, hi_b)
                cands.append((-f(t1), t1))
        r_best, t_best = max(cands, key=lambda c: c[0])
        if r_best > 1.0 + 1e-7 and (best is None or r_best > best.spectral_radius):
            best = Witness(
                tuple(e.src for e in walk), tuple(float(t) for t in t_best), float(r_best)
            )
    return best


def critical_dwell(
    make: Callable[[float], ClockAutomaton],
    As: Mapping[int, Array],
    *,
    kind: str,
    theta_ref: float,
    max_len: int = 4,
    grid: Mapping[int, int] | None = None,
    zooms: int = 3,
) -> tuple[float | None, Witness | None]:
    """Bound a critical dwell parameter by destabilising periodic signals.

    ``make(theta)`` builds the rules for a parameter ``theta`` (s). The parts that
    depend on ``theta`` are found by comparing ``make(theta_ref)`` with
    ``make(2 theta_ref)``; visits are searched over ``[guard, guard + W]`` with
    ``W = max(2 pi / omega, 4 theta_ref, 1 s)``, so pass a ``theta_ref`` of the order
    of the expected answer (e.g. the certified value).

    ``kind="min"``: ``theta`` is a minimum dwell (guards ``tau >= theta``). Every
    signal found with spectral radius > 1 whose guarded visits all last at least
    ``d`` shows that ``theta = d`` does not imply stability; returns the largest such
    ``d``: a *lower* bound on the true minimum dwell time.

    ``kind="max"``: ``theta`` is a maximum dwell (locations left by ``tau = theta``).
    A divergent signal whose bounded visits last at most ``d`` shows that ``theta = d``
    does not imply stability; returns the smallest such ``d``: an *upper* bound on
    the true largest admissible maximum dwell.

    Returns
    -------
    (float or None, Witness or None)
        None, None if no divergent signal was found on the grid. A divergent
        signal that avoids every ``theta``-dependent visit gives ``inf``
        (``kind="min"``) or ``0`` (``kind="max"``): no ``theta`` helps.
    """
    from scipy.linalg import expm

    if kind not in ("min", "max"):
        raise ParameterError(f"kind must be 'min' or 'max', got {kind!r}")
    a1, a2 = make(theta_ref), make(2.0 * theta_ref)
    para_edges = {
        (e.src, e.dst) for e, f in zip(a1.edges, a2.edges, strict=True) if e.after != f.after
    }
    para_locs = {
        x.name for x, y in zip(a1.locations, a2.locations, strict=True)
        if x.horizon != y.horizon and not x.tail
    }
    npts = {1: 401, 2: 121, 3: 17, 4: 7} if grid is None else dict(grid)
    W = max(_window(list(As.values())), 4.0 * theta_ref, 1.0)
    best: tuple[float, Witness] | None = None
    for walk in closed_walks(a1, max_len):
        lo, hi, para = [], [], []
        for e in walk:
            loc = a1.location(e.src)
            p_edge = (e.src, e.dst) in para_edges and kind == "min"
            p_loc = e.src in para_locs and kind == "max"
            low = 0.0 if p_edge else float(e.after)
            if loc.tail:
                high = low + W
            else:
                high = float(loc.horizon) if not p_loc else low + W
            lo.append(low)
            hi.append(high)
            para.append(p_edge or p_loc)
        mats = [np.asarray(As[a1.location(e.src).mode], dtype=float) for e in walk]
        g = npts.get(len(walk), 5)
        L, H = np.array(lo), np.array(hi)
        P = np.array(para)
        found: tuple[float, Array, float] | None = None
        for _ in range(zooms + 1):
            grids = [
                np.linspace(a, b, g) if b > a else np.array([a])
                for a, b in zip(L, H, strict=True)
            ]
            prod = _expm_batch(mats[0], grids[0])
            for A, gr in zip(mats[1:], grids[1:], strict=True):
                E = _expm_batch(A, gr)
                prod = np.einsum("bij,ajk->abik", E, prod).reshape(-1, *E.shape[1:])
            rho = _spectral_radius(prod)
            # prod is flattened with the first visit's grid as the slowest axis
            mesh = np.stack(np.meshgrid(*grids, indexing="ij"), axis=-1)
            mesh = mesh.reshape(-1, len(walk))
            if not np.any(P):  # diverges whatever theta
                crit = np.full(len(mesh), math.inf if kind == "min" else 0.0)
            elif kind == "min":
                crit = mesh[:, P].min(axis=1)
            else:
                crit = mesh[:, P].max(axis=1)
            ok = rho > 1.0 + 1e-7
            if not np.any(ok):
                break
            # best critical value; among ties the most divergent signal
            score = np.where(ok, crit if kind == "min" else -crit, -np.inf)
            top = np.flatnonzero(score == score.max())
            k = int(top[np.argmax(rho[top])])
            found = (float(crit[k]), mesh[k], float(rho[k]))
            step = np.array(
                [(b - a) / (g - 1) if b > a else 0.0 for a, b in zip(L, H, strict=True)]
            )
            L = np.maximum(np.array(lo), mesh[k] - 2 * step)
            H = np.minimum(np.array(hi), mesh[k] + 2 * step)
        if found is None:
            continue
        d, t, _r = found
        M = np.eye(mats[0].shape[0])
        for A, ti in zip(mats, t, strict=True):
            M = expm(A * ti) @ M
        r = float(np.max(np.abs(np.linalg.eigvals(M))))
        if r <= 1.0 + 1e-7:
            continue
        wit = Witness(tuple(e.src for e in walk), tuple(float(x) for x in t), r)
        if best is None or (d > best[0] if kind == "min" else d < best[0]):
            best = (d, wit)
    if best is None:
        return None, None
    return best
