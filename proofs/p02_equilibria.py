"""p02: the equilibria of the four modes and Lemma 1's admissibility argument (Eq. 19).

Claim (Lemma 1, Eq. 19): ``x^{p*} = [0_2^T, (eta - c_p)^T]^T`` with ``c_p`` = eta,
g_1*, g_2*, zeta; and the origin is the only *admissible* equilibrium.

Method: exact ``-A_p^{-1} b_p`` with symbolic gains and points (Eq. 17-18);
substitution of the printed vectors into ``A_p x + b_p``; the stable manifold of
mode 4 at the obstacle.

Verdict: Eq. (19) prints the blocks in the wrong order: the equilibria are
``[eta - c_p; 0_2]`` (zero velocity); the printed vectors are not equilibria
(residual ``k_d (eta - c_p) != 0``). The obstacle equilibrium x^{4*} is a saddle
whose stable manifold enters zone 4 (radial speed ``r_m |lambda_-|``): it is
dismissed by the paper ("the UAV cannot start in the obstacle") but trajectories
can converge to it. That g_1*, g_2* lie in zone 1 is checked numerically for
Scenario 1 in ``claims.lemma1_goals_in_zone1`` (needs the partition).
"""

from __future__ import annotations

import sympy as sp

from mapof_hybrid.model.params import Mode
from mapof_hybrid.model.symbolic import (
    k_d,
    k_zeta,
    point,
    symbolic_blocks,
    symbolic_mode_matrices,
    symbolic_offsets,
)

ETA, ZETA, G1, G2 = point("eta"), point("zeta"), point("g1"), point("g2")
CENTER = {Mode.ATTRACTION: ETA, Mode.AVOID_1: G1, Mode.AVOID_2: G2, Mode.REPULSION: ZETA}
Z2 = sp.zeros(2, 1)


def test_equilibria_are_position_error_with_zero_velocity():
    A, b = symbolic_mode_matrices(), symbolic_offsets(ETA, ZETA, G1, G2)
    for m, c in CENTER.items():
        x = -A[m].LUsolve(b[m])
        assert sp.simplify(x - sp.Matrix.vstack(ETA - c, Z2)) == sp.zeros(4, 1), m


def test_printed_eq19_vectors_are_not_equilibria():
    A, b = symbolic_mode_matrices(), symbolic_offsets(ETA, ZETA, G1, G2)
    for m in (Mode.AVOID_1, Mode.AVOID_2, Mode.REPULSION):
        printed = sp.Matrix.vstack(Z2, ETA - CENTER[m])
        resid = sp.simplify(A[m] * printed + b[m])
        # first block: x_1' = x_2 = eta - c_p, nonzero unless c_p = eta
        assert sp.simplify(resid[:2, 0] - (ETA - CENTER[m])) == Z2
        assert resid != sp.zeros(4, 1)


def test_obstacle_equilibrium_is_a_saddle_with_an_entering_stable_manifold():
    B4 = symbolic_blocks()[Mode.REPULSION]
    lam_minus = -k_d / 2 - sp.sqrt(k_d**2 / 4 + k_zeta)
    assert sp.simplify((B4 - lam_minus * sp.eye(2)).det()) == 0
    v = sp.Matrix([1, lam_minus])  # eigenvector: (relative position, its rate)
    assert sp.simplify(B4 * v - lam_minus * v) == sp.zeros(2, 1)
    # a radial entry at |z| = r_m with inward speed r_m |lambda_-| lies on it
    r_m = sp.Symbol("r_m", positive=True)
    assert sp.simplify(r_m * v[1] + r_m * (k_d / 2 + sp.sqrt(k_d**2 / 4 + k_zeta))) == 0
