"""Subcommand ``certify``: LMI dwell-time certificates."""

from __future__ import annotations

import argparse
from typing import Any

from ._common import (
    add_gain_arguments,
    gains_from_args,
    output_file,
    positive_int,
    write_json,
)


def _add_certify(sub: Any) -> None:
    p = sub.add_parser(
        "certify",
        help="LMI dwell-time certificates for T_D1 and T_D2, verified without the solver, "
        "with lower bounds, beside the paper's formulas (Eq. 27, 28, 37)",
    )
    add_gain_arguments(p)
    p.add_argument("--T-t", dest="T_t", type=float, default=None,
                   help="maximum time in mode 4, s (default: the paper's 0.5)")
    p.add_argument("--T-D1", dest="T_D1", type=float, default=None,
                   help="T_D1 used in the T_D2 certificate, s (default: the paper's 1.60)")
    p.add_argument("--segments", type=positive_int, default=16,
                   help="pieces of the piecewise-linear P(tau) (default 16)")
    p.add_argument("--rules", choices=["corollary1", "theorem1", "eq11"], default="corollary1",
                   help="switching rules for T_D2 (see switching_graph.mapof_automaton)")
    p.add_argument("--json", metavar="FILE", type=output_file,
                   help="also write values and certificates as JSON")


def _cmd_certify(args: argparse.Namespace) -> int:
    from ..studies.compare import compare_dwell_times

    gains = gains_from_args(args)
    cmp = compare_dwell_times(
        gains, T_t=args.T_t, T_D1=args.T_D1, segments=args.segments, rules=args.rules
    )
    out = cmp.as_dict()
    T_t, K = cmp.T_t, cmp.segments
    c1_pwl_value = cmp.T_D1["certified_pwl"]
    witness = cmp.T_D2["witness"]
    print(
        f"gains: k_eta={gains.k_eta:g} k_zeta={gains.k_zeta:g} k_d={gains.k_d:g} "
        f"k_g={gains.k_g:g}; T_t={T_t:g} s; rules {args.rules}; {K} segments"
    )
    print(f"\n{'':6s}{'lower':>10s}{'certified':>11s}{'paper fmla':>12s}"
          f"{'tight fmla':>12s}{'printed':>9s}")
    for key in ("T_D1", "T_D2"):
        v: dict[str, Any] = out[key]
        cells = [v["lower_bound"], v["certified"], v["paper"], v["theorem_tight"]]
        print(f"{key:6s}" + "".join(f"{'-' if c is None else format(c, '.4f'):>11s} "
                                     for c in cells) + f"{v['paper_printed']:>8.2f}")
    print(f"\nT_D1: {out['T_D1']['method']}; PWL ({K} segments): {c1_pwl_value:.4f} s")
    print(f"T_D2: {out['T_D2']['method']}")
    print("bracket: the true minimum lies in [lower, certified]; lower from a periodic "
          "switching signal with spectral radius > 1")
    if witness:
        w = witness
        seq = ", ".join(f"{n} {t:.3f} s" for n, t in zip(w["locations"], w["dwells"],
                                                          strict=True))
        print(f"T_D2 witness: {seq} (rho = {w['spectral_radius']:.6f})")
    print("each certificate re-verified in exact rational / interval arithmetic")
    if args.json:
        write_json(args.json, out)
    return 0


COMMANDS = {
    "certify": (_add_certify, _cmd_certify),
}
