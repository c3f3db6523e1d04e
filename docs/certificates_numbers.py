"""Recompute every number in docs/certificates.md (17 s of CPU on 2 cores).

Run: ``python docs/certificates_numbers.py``
"""

from mapof_hybrid.model.geometry import virtual_goals
from mapof_hybrid.certify.lmi import certify, max_unstable_dwell, min_dwell_time, min_recovery_dwell
from mapof_hybrid.certify.affine import target_basin, ultimate_bound
from mapof_hybrid.model.modes import block_matrix, closed_loop_modes
from mapof_hybrid.model.paper import GAINS, GEOMETRY
from mapof_hybrid.model.paper import SCENARIO_1 as S
from mapof_hybrid.certify.switching_graph import dwell_automaton, mapof_automaton, mapof_graph

PAIRS = {
    "pair 1": [[[0, 1], [-2, -1]], [[0, 1], [-9, -1]]],
    "pair 2": [[[0, 1], [-10, -1]], [[0, 1], [-0.1, -0.5]]],
    "CQLF pair": [[[-1, 0], [0, -2]], [[-2, 1], [0, -1]]],
}


def main() -> None:
    for name, As in PAIRS.items():
        c = min_dwell_time(As, tol=1e-4)
        pwl = [min_dwell_time(As, method="pwl", segments=K, tol=1e-4, lower_bound=False).value
               for K in (1, 4, 16, 32)]
        print(f"{name}: [{c.lower_bound:.4f}, {c.value:.4f}] expm; pwl K=1,4,16,32:",
              " ".join(f"{v:.4f}" for v in pwl), c.witness)
    md = min_dwell_time(PAIRS["pair 1"], tol=1e-3, mode_dependent=True)
    print("pair 1 mode-dependent:", md.notes)
    for K in (4, 8, 16, 32):
        c = max_unstable_dwell([[[-2, 1], [5, -3]]], [[[0.1, 0], [0.1, 0.2]]], T_min=1.0,
                               segments=K)
        print(f"unstable K={K}: [{c.value:.4f}, {c.upper_bound:.4f}]", c.witness)
    for rules in ("corollary1", "theorem1"):
        for K in (8, 16, 32):
            c = min_recovery_dwell(GAINS, T_D1=1.6, T_t=0.5, segments=K, rules=rules)
            print(f"T_D2 {rules} K={K}: [{c.lower_bound:.4f}, {c.value:.4f}]", c.witness)
    g1, g2 = virtual_goals(S.zetas[0], S.eta, GEOMETRY)
    x_eq = {int(m): v.x_eq
            for m, v in closed_loop_modes(GAINS, S.eta, S.zetas[0], g1, g2).items()}
    A = {m: block_matrix(GAINS, m) for m in (1, 2, 3, 4)}
    c = certify({m: A[m] for m in (1, 2, 3)},
                dwell_automaton(mapof_graph(unstable=False), 1.6), method="expm")
    print("ultimate bound, stable modes, T_D1 = 1.6 s:",
          ultimate_bound(c.kron(2), x_eq).state_bound)
    c = certify(A, mapof_automaton(T_D1=1.6, T_D2=6.25, T_t=0.5), segments=16)
    print("ultimate bound, corollary1 (1.6, 6.25, 0.5) s:",
          ultimate_bound(c.kron(2), x_eq).state_bound)
    b = target_basin(GAINS, S.eta, S.zetas, GEOMETRY.r_d)
    print("target basin:", float(b.level), b.clearance, b.claim)


if __name__ == "__main__":
    main()
