"""Subcommand ``design``: certified design search and its bundles; ``--verify`` a bundle.

``mapof-hybrid design --preset scenario2 --out DIR`` screens the design space, certifies
the survivors (LMI stability; reach-avoid through the region certifier) and writes one
bundle directory per design of the Pareto front under ``DIR`` (``docs/design.md``);
``DIR/search.*.jsonl`` and ``DIR/certified/`` make a rerun resume.
``mapof-hybrid design --verify DIR`` re-checks every bundle under ``DIR`` without the solver.
"""

from __future__ import annotations

import argparse
import hashlib
import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from ..errors import MapofError
from ._common import positive_int, write_json, write_text
from ._progress import add_quiet_argument, step_printer

__all__ = ["COMMANDS"]


def _add_design(sub: Any) -> None:
    p = sub.add_parser(
        "design",
        help="search gains, dwell times and rule for the fastest design certified "
        "reach-avoid (region certifier) and stable (LMI) over a start region; write "
        "bundles (--out DIR) or re-check them (--verify DIR)",
    )
    p.add_argument("--preset", default="scenario2",
                   help="scenario class: a falsifier preset with fixed target and obstacles "
                   "(default scenario2)")
    p.add_argument("--out", metavar="DIR", default=None,
                   help="write the bundles (one directory per front design) and the "
                   "resumable search state here")
    p.add_argument("--verify", metavar="DIR", default=None,
                   help="re-check every bundle under DIR (or DIR itself) without the solver")
    p.add_argument("--quick", action="store_true",
                   help="the small budget of CI and the notebook (9 starts, 4 candidates)")
    p.add_argument("--sample", type=positive_int, default=None, metavar="N",
                   help="starts in the fixed sample of the objective (default 64)")
    p.add_argument("--falsify-budget", type=int, default=None, metavar="N",
                   help="falsifier simulations per candidate in the screening (default 60)")
    p.add_argument("--max-certify", type=positive_int, default=None, metavar="N",
                   help="certify at most the N fastest survivors (default 4)")
    p.add_argument("--order", choices=("cheap", "fastest"), default=None,
                   help="certify first the designs that never enter a security disk "
                   "(cheap, the default: a front in minutes) or the fastest (designs "
                   "that visit mode 4 take minutes each)")
    p.add_argument("--max-boxes", type=positive_int, default=None, metavar="N",
                   help="box budget of the region certifier per design (default 6000)")
    p.add_argument("--certifier", default=None, metavar="MODULE:FUNCTION",
                   help="region certifier (default mapof_hybrid.safety.region:certify_region)")
    p.add_argument("--screen-only", action="store_true",
                   help="screening and LMI stability only, no region certificate (so no "
                   "front and no bundles); DIR/search_summary.json has the results")
    p.add_argument("--certify-leaf", default=None, metavar="MODULE:FUNCTION",
                   help="leaf method for --verify (default "
                   "mapof_hybrid.safety.region:certify_leaf)")
    g = p.add_argument_group("executor")
    g.add_argument("--workers", type=positive_int, default=1, metavar="N",
                   help="worker processes of the screening (default 1: in this process)")
    g.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run the screening on a dask.distributed cluster")
    g.add_argument("--dask", action="store_true",
                   help="run --workers N on a dask LocalCluster instead of the process pool")
    add_quiet_argument(p)


def _front_figure(summary: dict[str, Any], path: Path, radius: float) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..report.design_plots import plot_design_front

    fig = plot_design_front(summary, radius=radius)
    try:
        fig.savefig(path, dpi=120)
    except OSError as exc:
        raise MapofError(f"cannot write {path}: {exc}") from None
    finally:
        plt.close(fig)
    print(f"figure written to {path}")


class _FileStore:
    """Certification records kept as DIR/certified/<sha1 of key>.json (resume)."""

    def __init__(self, root: Path) -> None:
        self.root = root
        root.mkdir(parents=True, exist_ok=True)

    def _path(self, key: str) -> Path:
        return self.root / (hashlib.sha1(key.encode()).hexdigest()[:16] + ".json")

    def __contains__(self, key: object) -> bool:
        return isinstance(key, str) and self._path(key).exists()

    def __getitem__(self, key: str) -> Any:
        try:
            return json.loads(self._path(key).read_text())
        except (OSError, ValueError) as exc:
            raise MapofError(f"cannot read the stored certification of {key}: {exc}") from None

    def __setitem__(self, key: str, value: Any) -> None:
        write_json(self._path(key), value)


def _bundle_dirs(root: Path) -> Iterator[Path]:
    if (root / "design.json").exists():
        yield root
        return
    yield from sorted(p.parent for p in root.glob("*/design.json"))


def _cmd_verify(args: argparse.Namespace) -> int:
    from ..studies.bundle import BUNDLE_FILES, BundleError, verify_bundle

    root = Path(args.verify)
    dirs = list(_bundle_dirs(root))
    if not dirs:
        raise MapofError(f"no bundle (design.json) in {root} or its subdirectories")
    for d in dirs:
        files = {}
        for name in BUNDLE_FILES:
            p = d / name
            if p.exists():
                try:
                    files[name] = p.read_text()
                except (OSError, UnicodeDecodeError) as exc:
                    raise MapofError(f"cannot read {p}: {exc}") from None
        extra = json.loads(files.get("design.json", "{}") or "{}")
        for name in (extra.get("stability", {}) or {}).get("certificates", []) \
                if isinstance(extra, dict) else []:
            if not isinstance(name, str) or Path(name).name != name:
                continue  # verify_bundle rejects it by name
            p = d / name
            if p.exists() and name not in files:
                files[str(name)] = p.read_text()
        try:
            rep = verify_bundle(files, certify_leaf=args.certify_leaf)
        except BundleError as exc:
            raise BundleError(f"{d}: {exc}", condition=exc.condition) from None
        print(f"{d}: verified ({rep.summary()})")
    return 0


def _cmd_design(args: argparse.Namespace) -> int:
    if args.verify:
        return _cmd_verify(args)
    if not args.out:
        raise MapofError("design needs --out DIR (write bundles) or --verify DIR")
    from dataclasses import replace

    from ..studies.bundle import bundle_files
    from ..studies.design import (
        DEFAULT_CERTIFY_REGION,
        Design,
        DesignBudget,
        ScenarioClass,
        design_search,
    )

    out = Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise MapofError(f"cannot create {out}: {exc}") from None
    budget = DesignBudget.quick() if args.quick else DesignBudget()
    for opt, field in (("sample", "n_sample"), ("falsify_budget", "falsify_budget"),
                       ("max_certify", "max_certify"), ("order", "order")):
        if getattr(args, opt) is not None:
            budget = replace(budget, **{field: getattr(args, opt)})
    if args.scheduler is not None and args.dask:
        raise MapofError("use either --scheduler ADDRESS or --dask, not both")
    ex = {"workers": args.workers, "scheduler": args.scheduler, "dask": bool(args.dask),
          "out": str(out / "search")}
    sclass = ScenarioClass.preset(args.preset)
    say = step_printer(args)
    region_options = {} if args.max_boxes is None else {"max_boxes": args.max_boxes}
    res = design_search(sclass, budget=budget,
                        certify_region=None if args.screen_only
                        else args.certifier or DEFAULT_CERTIFY_REGION,
                        region_options=region_options, executor=ex,
                        certified_store=_FileStore(out / "certified"), progress=say)
    summary = res.as_dict()
    summary.pop("screened")
    summary["screened"] = [{k: s[k] for k in ("key", "design", "passed", "reason")}
                           | {"median": s["sample"]["median"], "worst": s["sample"]["worst"],
                              "min_clearance": s["sample"]["min_clearance"]}
                           for s in res.screened]
    write_json(out / "search_summary.json", summary)
    _front_figure(summary, out / "front.png", sclass.radius)
    print(f"{len(res.screened)} designs screened, {len(res.certified)} certified, "
          f"{len(res.front)} on the front (median time to target vs certified clearance)")
    for label, key in res.references.items():
        s = next(x for x in res.screened if x["key"] == key)
        med = s["sample"]["median"]
        print(f"  reference {label}: median {med if med is None else round(med, 3)} s, "
              f"{'passed' if s['passed'] else 'rejected: ' + s['reason']}")
    for i, key in enumerate(res.front, 1):
        rec = res.certified[key]
        d = Design.from_dict(rec["design"])
        name = f"design_{i:02d}_{d.rules.value}"
        for fname, text in bundle_files(rec, sclass).items():
            (out / name).mkdir(exist_ok=True)
            write_text(out / name / fname, text if text.endswith("\n") else text + "\n")
        sm = rec["safety"]
        print(f"  {name}: median {rec['sample']['median']:.3f} s, worst "
              f"{rec['sample']['worst']:.3f} s, clearance >= "
              f"{sm['clearance_lower_bound']:.4f} m, {sm['verdict']}; k_eta={d.gains.k_eta:g} "
              f"k_d={d.gains.k_d:g} k_g={d.gains.k_g:g} T_D2={d.dwell.T_D2:g}")
    if not res.front:
        print("no design on the front: none was certified proved with a verified stability "
              f"certificate (see {out / 'search_summary.json'})")
    return 0


COMMANDS = {
    "design": (_add_design, _cmd_design),
}
