"""Subcommands about the model and its bounds: ``modes`` (Eq. 17), ``bounds`` (Eq. 20-28, 37)."""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from ._common import (
    add_gain_arguments,
    fmt_eig,
    fmt_num,
    gains_from_args,
    output_file,
    write_json,
)


def _add_modes(sub: Any) -> None:
    p = sub.add_parser(
        "modes", help="mode matrices A_1..A_4 (Eq. 17), eigenvalues, Hurwitz flags"
    )
    add_gain_arguments(p)
    p.add_argument("--json", metavar="FILE", type=output_file,
                   help="also write the result as JSON")


def _cmd_modes(args: argparse.Namespace) -> int:
    from ..model.modes import is_hurwitz, mode_matrices

    gains = gains_from_args(args)
    As = mode_matrices(gains)
    eig = {str(int(m)): np.linalg.eigvals(A) for m, A in As.items()}
    hurwitz = {str(int(m)): is_hurwitz(A) for m, A in As.items()}
    print(
        f"gains: k_eta={gains.k_eta:g} k_zeta={gains.k_zeta:g} "
        f"k_d={gains.k_d:g} k_g={gains.k_g:g}"
    )
    print("state x = [eta - xi; -xi'] (Eq. 14); A_p = block (x) I_2 (Eq. 17)")
    for m, A in As.items():
        k = str(int(m))
        ev = sorted(set(np.round(eig[k], 12)), key=lambda z: (z.real, z.imag))
        print(f"\nmode {k} ({m.name.lower()}): Hurwitz={hurwitz[k]}")
        for row in A:
            print("  [" + " ".join(f"{v:9.4f}" for v in row) + " ]")
        print("  eigenvalues (each twice): " + ", ".join(fmt_eig(complex(z)) for z in ev))
    if args.json:
        write_json(
            args.json,
            {
                "gains": gains,
                "A": {str(int(m)): A for m, A in As.items()},
                "eigenvalues": eig,
                "hurwitz": hurwitz,
            },
        )
    return 0


def _add_bounds(sub: Any) -> None:
    p = sub.add_parser(
        "bounds",
        help="constants a, alpha^-, alpha^+ (Eq. 20-24) and dwell times (Eq. 26-28, 37) "
        "under the paper's, the tight and the classical readings",
    )
    add_gain_arguments(p)
    p.add_argument("--rho", type=float, default=None, help="rho of Eq. (27) (default 0.1)")
    p.add_argument("--mu", type=float, default=None, help="mu of Eq. (26), m (default 0.05)")
    p.add_argument("--T-t", dest="T_t", type=float, default=None,
                   help="T_t for Eq. (28), (37); default: each reading's Eq. (26)")
    p.add_argument("--json", metavar="FILE", type=output_file,
                   help="also write the result as JSON")


def _cmd_bounds(args: argparse.Namespace) -> int:
    from ..bounds.dwell import dwell_report
    from ..bounds.expbounds import CONSTANT_LABELS, mode_constants
    from ..model import paper

    gains = gains_from_args(args)
    rho = paper.RHO if args.rho is None else args.rho
    mu = paper.MU_MIN if args.mu is None else args.mu
    rep = dwell_report(gains, paper.GEOMETRY, rho, mu, T_t=args.T_t)
    print(
        f"gains: k_eta={gains.k_eta:g} k_zeta={gains.k_zeta:g} k_d={gains.k_d:g} "
        f"k_g={gains.k_g:g}; rho={rho:g}, mu={mu:g} m, r_m={paper.GEOMETRY.r_m:g} m, "
        f"T_t={'Eq. (26)' if args.T_t is None else args.T_t}"
    )
    print("\nper-mode bounds ||e^{A_p t}|| <= e^{a_p + c_p t}:")
    consts = {}
    for lab in rep.by_label:
        mc = mode_constants(gains, lab)
        consts[lab] = mc
        row = "  ".join(
            f"p{int(m)}: a={fmt_num(b.a, 7)} c={fmt_num(b.c, 8)}" for m, b in mc.bounds.items()
        )
        print(f"  {lab:9s} {row}")
    hdr = ("label", "a", "alpha^-", "alpha^+", "T_t", "T_D1", "T_D2(28)", "T_D2(37)")
    print("\n" + f"{hdr[0]:9s}" + "".join(f"{h:>10s}" for h in hdr[1:]))
    for lab, v in rep.by_label.items():
        vals = (v.a, v.alpha_minus, v.alpha_plus, v.T_t, v.T_D1, v.T_D2_theorem,
                v.T_D2_corollary)
        print(f"{lab:9s}" + "".join(" " + fmt_num(x) for x in vals))
    print("\npaper (Section V): T_t = 0.5, T_D1 = 1.60, T_D2 = 6.25")
    for lab in rep.by_label:
        print(f"  {lab}: {CONSTANT_LABELS[lab]}")
        for n in rep.by_label[lab].notes:
            print(f"    note: {n}")
    for n in rep.notes:
        print(f"note: {n}")
    if args.json:
        write_json(args.json, {"gains": gains, "rho": rho, "mu": mu, "T_t": args.T_t,
                               "by_label": rep.by_label,
                               "per_mode": {lab: {str(int(m)): b for m, b in mc.bounds.items()}
                                            for lab, mc in consts.items()}})
    return 0


COMMANDS = {
    "modes": (_add_modes, _cmd_modes),
    "bounds": (_add_bounds, _cmd_bounds),
}
