"""Subcommand ``certify``: LMI dwell-time certificates, and checking saved ones."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from ._common import (
    add_gain_arguments,
    gains_from_args,
    input_file,
    output_file,
    positive_int,
    write_json,
)
from ._progress import add_quiet_argument, step_printer

#: ``--rules`` choices: the automaton names, plus the supervisor's names (model.supervisor
#: Rules) mapped to the automaton each is certified under (docs/design.md).
_RULES = {"corollary1": "corollary1", "theorem1": "theorem1", "eq11": "eq11",
          "prompt": "prompt", "prompt_eq11": "prompt_eq11",
          "corollary": "corollary1", "theorem": "theorem1"}


def _add_certify(sub: Any) -> None:
    p = sub.add_parser(
        "certify",
        help="LMI dwell-time certificates for T_D1 and T_D2, verified without the solver, "
        "with lower bounds, beside the paper's formulas (Eq. 27, 28, 37); or --verify a "
        "saved certificate file",
    )
    add_gain_arguments(p)
    p.add_argument("--T-t", dest="T_t", type=float, default=None,
                   help="maximum time in mode 4, s (default: the paper's 0.5)")
    p.add_argument("--T-D1", dest="T_D1", type=float, default=None,
                   help="T_D1 used in the T_D2 certificate, s (default: the paper's 1.60)")
    p.add_argument("--segments", type=positive_int, default=16,
                   help="pieces of the piecewise-linear P(tau) (default 16)")
    p.add_argument("--rules", choices=list(_RULES), default="corollary1",
                   help="switching rules for T_D2 (see switching_graph.mapof_automaton): "
                   "corollary1, theorem1, eq11 (Eq. 11 literally), prompt (the PROMPT "
                   "remedy, T_D2 held after mode 4), prompt_eq11 (the supervisor's PROMPT "
                   "literally); also the supervisor's names corollary, theorem")
    p.add_argument("--json", metavar="FILE", type=output_file,
                   help="also write values and certificates as JSON")
    p.add_argument("--verify", metavar="FILE.json", type=input_file,
                   help="check a saved certificate (or the certificates of a certify --json "
                   "file) without the solver; with --gains/--k-* also check that its modes "
                   "are those of the gains")
    p.add_argument("--route", choices=["fast", "reference"], default="fast",
                   help="solver route: fast (Clarabel API, second-order cones, python-flint "
                   "verification; default) or reference (cvxpy model, Fraction/mpmath)")
    add_quiet_argument(p)


def _gains_given(args: argparse.Namespace) -> bool:
    return args.gains is not None or any(
        getattr(args, k) is not None for k in ("k_eta", "k_zeta", "k_d", "k_g")
    )


def _cmd_verify(args: argparse.Namespace) -> int:
    from ..certify.verify import DwellCertificate
    from ..errors import CertificateError, MapofError

    path = Path(args.verify)
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise MapofError(f"cannot read {path}: {exc}") from None
    try:
        d = json.loads(text)
    except (json.JSONDecodeError, RecursionError, ValueError) as exc:
        raise CertificateError(f"{path}: not JSON: {exc}", condition="format") from None
    if isinstance(d, dict) and isinstance(d.get("certificates"), dict):
        items = list(d["certificates"].items())
    else:
        items = [(path.name, d)]
    against = gains_from_args(args) if _gains_given(args) else None
    for name, c in items:
        try:
            cert = DwellCertificate.from_dict(c)
            rep = cert.verify(against=against)
        except CertificateError as exc:
            raise CertificateError(f"{path}: certificate {name!r} rejected: {exc}",
                                   status=exc.status, condition=exc.condition) from None
        kind = "exact" if rep.exact else "exact + interval"
        if against is None:
            modes = ("matrices not checked against any gains (pass --gains paper or "
                     "--k-eta/--k-zeta/--k-d/--k-g to check them)")
        else:
            modes = (f"matrices checked against the gains k_eta={against.k_eta!r} "
                     f"k_zeta={against.k_zeta!r} k_d={against.k_d!r} k_g={against.k_g!r}")
        print(f"{name}: verified ({rep.n_conditions} conditions, {kind}); {modes}")
        print(f"  claim: {cert.claim}"
              + ("" if against is not None else " (for the matrices stored in the file)"))
    return 0


def _cmd_certify(args: argparse.Namespace) -> int:
    if args.verify:
        return _cmd_verify(args)
    from ..studies.compare import compare_dwell_times

    gains = gains_from_args(args)
    args.rules = _RULES[args.rules]
    cmp = compare_dwell_times(
        gains, T_t=args.T_t, T_D1=args.T_D1, segments=args.segments, rules=args.rules,
        progress=step_printer(args), route=args.route,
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
    print("each certificate re-verified in exact rational / interval arithmetic, its claim "
          "(rules, graph, value) checked; check a saved file with certify --verify FILE")
    if args.json:
        write_json(args.json, out)
    return 0


COMMANDS = {
    "certify": (_add_certify, _cmd_certify),
}
