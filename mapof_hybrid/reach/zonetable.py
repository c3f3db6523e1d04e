"""The zone of Eq. (10) as a function of the signs of the zone-boundary functions.

Every test in :func:`mapof_hybrid.model.geometry.zones_multi` is the sign of one row of
:func:`mapof_hybrid.sim.exact.boundary_rows` (the circles ``r_m``, ``r_d``, the lines
carrying the wedge edges, the bisectors where detection disks overlap), so the zone and
the active obstacle are a function ``F`` of the sign vector. A set of positions on which
some rows have a certified sign and others not can only be in the zones
``F(s)`` for the completions ``s`` of its partial sign vector.

:meth:`Rows.possible` reads ``zones_multi`` three-valued: the active obstacle is the
nearest one within its ``r_d`` (bisector signs), zone 4 inside its ``r_m``, else the
wedge test of Eq. (9) on its own lines, which is tabulated per obstacle by evaluating
:func:`~mapof_hybrid.model.geometry.zones` on a 2 cm grid of its annulus
``r_m < |xi - zeta| < r_d``; a line-sign vector met with two different zones or never
met allows every zone 1..3. Outside every detection disk the zone is 1.

A wedge line tangent to an obstacle's security circle (the edges through the target's
tangent points, CORRECTED reading) leaves the whole disk on one side: a set certified on
the other side is outside ``r_m`` (not zone 4) whatever the circle's own row says. That
is what decides runs that follow such a line past the circle (:mod:`.frozen`). A line is
taken as tangent within :data:`TANGENT` m (its points on the far side may then be inside
the disk by that much: no position the simulator resolves).

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (10).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from itertools import product

import numpy as np
from numpy.typing import NDArray

from ..model.geometry import Reading, zones
from ..model.params import Geometry, Scenario
from ..model.partition import Partition
from ..sim.exact import ROW_BISECTOR, ROW_RD, ROW_RM, ROW_WEDGE, boundary_rows

__all__ = ["ALL", "TANGENT", "Rows", "rows_of"]

Array = NDArray[np.float64]

#: Every (zone, active obstacle) pair is possible (unknown sign vector).
ALL: frozenset[tuple[int, int]] = frozenset()

#: Largest number of uncertain rows whose completions are enumerated.
_MAX_FREE = 6
#: Tolerance on a wedge line's distance from the obstacle to count as tangent to r_m, m.
TANGENT = 1e-12


@dataclass(frozen=True, eq=False)
class Rows:
    """Zone-boundary rows of one scene, split into lines and circles, with ``F``."""

    is_line: NDArray[np.bool_]
    n: Array  # (K, 2): line normals (0 for circles)
    k: Array  # (K,): line offsets
    c: Array  # (K, 2): circle centres
    r: Array  # (K,): circle radii
    kind: tuple[int, ...]
    labels: tuple[str, ...]
    owner: tuple[tuple[int, int], ...]
    #: per obstacle: its r_m row, its r_d row, its wedge-line rows, and the table
    #: (signs of the wedge lines -> zone 1..3, None if the samples disagree)
    obstacles: tuple[tuple[int, int, tuple[int, ...], dict[tuple[int, ...], int | None]], ...]
    #: bisector rows: (row, i, j); sign > 0 on the side of obstacle j
    bisectors: tuple[tuple[int, int, int], ...]
    #: per obstacle: its wedge lines tangent to its r_m circle, with the sign of the side
    #: away from the disk
    tangent: tuple[tuple[tuple[int, int], ...], ...] = ()
    _memo: dict[tuple[int, ...], frozenset[tuple[int, int]]] = field(default_factory=dict,
                                                                      repr=False)

    def signs_at(self, xi: Array) -> NDArray[np.int8]:
        """Sign vectors ``(N, K)`` of points ``xi`` (N, 2); 0 within 1e-9 of a row."""
        lin = xi @ self.n.T - self.k
        circ = np.hypot(xi[:, None, 0] - self.c[None, :, 0],
                        xi[:, None, 1] - self.c[None, :, 1]) - self.r
        g = np.where(self.is_line, lin, circ)
        s = np.sign(g).astype(np.int8)
        s[np.abs(g) < 1e-9] = 0
        return s

    def possible(self, sv: tuple[int, ...]) -> frozenset[tuple[int, int]]:
        """The (zone, active obstacle) pairs a partial sign vector allows (:data:`ALL`: any).

        Sound three-valued reading of :func:`~mapof_hybrid.model.geometry.zones_multi`:
        obstacle ``j`` can be active only if it is not certified outside its ``r_d`` and no
        bisector certifies another obstacle nearer; none is active (zone 1) unless some
        obstacle is certified inside its ``r_d`` (the nearest is then within its own);
        for an active ``j``: zone 4 if possibly inside
        ``r_m``, and the zones of the completions of its wedge-line signs otherwise.
        """
        got = self._memo.get(sv)
        if got is not None:
            return got
        out: set[tuple[int, int]] = set()
        # no obstacle is active iff the nearest one is outside its r_d: impossible once
        # some obstacle is certified inside its own r_d
        if not any(sv[rd] < 0 for _, rd, _, _ in self.obstacles):
            out.add((1, -1))
        for j, (rm, rd, lines, table) in enumerate(self.obstacles):
            if sv[rd] > 0:
                continue
            if any((a == j and sv[row] > 0) or (b == j and sv[row] < 0)
                   for row, a, b in self.bisectors):
                continue  # certified nearer to another obstacle
            outside = sv[rm] > 0 or (sv[rm] == 0 and self.tangent and any(
                sv[row] == away for row, away in self.tangent[j]))
            if not outside:
                out.add((4, j))
            if sv[rm] < 0:
                continue
            free = [i for i in lines if sv[i] == 0]
            if len(free) > _MAX_FREE:
                out.update({(1, j), (2, j), (3, j)})
                continue
            base = {i: sv[i] for i in lines}
            for comb in product((-1, 1), repeat=len(free)):
                for i, v in zip(free, comb, strict=True):
                    base[i] = v
                z = table.get(tuple(base[i] for i in lines))
                if z is None:
                    out.update({(1, j), (2, j), (3, j)})
                    break
                out.add((z, j))
        res = frozenset(out)
        self._memo[sv] = res
        return res


def rows_of(scenario: Scenario, geometry: Geometry,
            reading: Reading | Partition) -> Rows:
    """The :class:`Rows` of a scene (cached on target, obstacles, geometry, reading)."""
    key = (tuple(map(float, scenario.eta)), tuple(map(tuple, np.asarray(scenario.zetas,
                                                                          dtype=float))))
    return _rows(key, geometry, reading)


@lru_cache(maxsize=16)
def _rows(key: tuple, geometry: Geometry, reading: Reading | Partition) -> Rows:
    eta, zetas = key
    sc = Scenario(start=(eta[0] - 2 * geometry.r_d - 100.0, eta[1]), target=eta,
                  obstacles=zetas)
    rows, kind, owner = boundary_rows(sc, geometry, reading)
    K = len(rows)
    is_line = np.array([r[0] == 0.0 for r in rows])
    n = np.array([np.asarray(r[2], dtype=float) if r[0] == 0.0 else np.zeros(2)
                  for r in rows]).reshape(K, 2)
    k = np.array([r[4] if r[0] == 0.0 else 0.0 for r in rows])
    c = np.array([np.asarray(r[1], dtype=float) for r in rows]).reshape(K, 2)
    rad = np.array([np.sqrt(r[4]) if r[0] != 0.0 else 0.0 for r in rows])
    zs = np.asarray(zetas, dtype=float).reshape(-1, 2)
    obstacles = []
    tangent = []
    h = 0.02
    for j, zeta in enumerate(zs):
        rm = next(i for i in range(K) if kind[i] == ROW_RM and owner[i][0] == j)
        rd = next(i for i in range(K) if kind[i] == ROW_RD and owner[i][0] == j)
        lines = tuple(i for i in range(K) if kind[i] == ROW_WEDGE and owner[i][0] == j)
        ax = np.arange(-geometry.r_d - h, geometry.r_d + 2 * h, h)
        gx, gy = np.meshgrid(zeta[0] + ax, zeta[1] + ax + 0.37 * h)
        pts = np.column_stack([gx.ravel(), gy.ravel()])
        dd = np.hypot(*(pts - zeta).T)
        pts = pts[(dd > geometry.r_m + 1e-6) & (dd < geometry.r_d - 1e-6)]
        L = np.array(lines, dtype=np.intp)
        g = pts @ n[L].T - k[L]
        ok = np.all(np.abs(g) > 1e-9, axis=1)
        pts, g = pts[ok], g[ok]
        zone = zones(pts, zeta, np.asarray(eta), geometry, reading)
        bits = ((g > 0).astype(np.int64) << np.arange(len(L), dtype=np.int64)).sum(axis=1)
        table: dict[tuple[int, ...], int | None] = {}
        uniq, inv = np.unique(bits, return_inverse=True)
        inv = inv.ravel()
        zlo = np.full(len(uniq), 99)
        zhi = np.full(len(uniq), -1)
        np.minimum.at(zlo, inv, zone)
        np.maximum.at(zhi, inv, zone)
        for u, a, b in zip(uniq, zlo, zhi, strict=True):
            keyv = tuple(1 if (int(u) >> i) & 1 else -1 for i in range(len(L)))
            table[keyv] = int(a) if a == b else None
        obstacles.append((rm, rd, lines, table))
        tg = []
        for i in lines:
            nn = float(np.hypot(*n[i]))
            g_z = float(n[i] @ zeta - k[i])
            if nn > 0.0 and abs(abs(g_z) / nn - geometry.r_m) <= TANGENT:
                tg.append((int(i), -1 if g_z > 0 else 1))
        tangent.append(tuple(tg))
    bis = tuple((i, owner[i][0], owner[i][1]) for i in range(K) if kind[i] == ROW_BISECTOR)
    return Rows(is_line, n, k, c, rad, tuple(kind), tuple(r[5] for r in rows),
                tuple(owner), tuple(obstacles), bis, tuple(tangent))
