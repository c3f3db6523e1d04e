"""Helpers shared by the subcommands: gain arguments, JSON output, progress lines."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import MapofError
from ..model.params import Gains

__all__ = ["add_gain_arguments", "gains_from_args", "jsonable", "write_json", "progress",
           "read_scenario", "fmt_eig", "fmt_num"]


def add_gain_arguments(p: argparse.ArgumentParser) -> None:
    """``--gains paper`` or the four ``--k-*`` gains (shared by several subcommands)."""
    p.add_argument(
        "--gains",
        choices=["paper"],
        default=None,
        help="use the paper's gains (Section V); default when no --k-* is given",
    )
    for name in ("k-eta", "k-zeta", "k-d", "k-g"):
        p.add_argument(f"--{name}", type=float, default=None, metavar="VALUE")


def gains_from_args(args: argparse.Namespace) -> Gains:
    """Build :class:`Gains` from ``--gains paper`` or ``--k-*`` (missing ones from the paper)."""
    from ..model import paper

    given = {
        "k_eta": args.k_eta,
        "k_zeta": args.k_zeta,
        "k_d": args.k_d,
        "k_g": args.k_g,
    }
    if args.gains == "paper" and any(v is not None for v in given.values()):
        raise MapofError("use either --gains paper or --k-eta/--k-zeta/--k-d/--k-g, not both")
    base = paper.GAINS
    return Gains(**{k: (getattr(base, k) if v is None else v) for k, v in given.items()})


def jsonable(obj: Any) -> Any:
    """Convert numpy values, complex numbers, enums and dataclasses for ``json.dump``."""
    import dataclasses
    import enum

    if isinstance(obj, dict):
        return {str(jsonable(k)) if not isinstance(k, str) else k: jsonable(v)
                for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, enum.IntEnum):
        return int(obj)
    if isinstance(obj, enum.Enum):
        return obj.value
    if isinstance(obj, complex | np.complexfloating):
        return {"re": float(obj.real), "im": float(obj.imag)}
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.floating | float):
        f = float(obj)
        if f != f or f in (float("inf"), float("-inf")):
            return str(f)
        return f
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return jsonable(dataclasses.asdict(obj))
    return obj


def write_json(path: str | Path, payload: Any) -> None:
    """Write ``payload`` as indented JSON (parents created)."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(json.dumps(jsonable(payload), indent=2) + "\n")


def fmt_eig(z: complex) -> str:
    if abs(z.imag) < 1e-12:
        return f"{z.real:+.6f}"
    return f"{z.real:+.6f}{z.imag:+.6f}j"


def progress(step: str) -> None:
    """One ``[mapof-hybrid] step`` line on stderr."""
    print(f"[mapof-hybrid] {step}", file=sys.stderr, flush=True)


def write_report(report: Any, out: Path) -> None:
    """Write a report's figures, ``report.md`` and ``report.json`` into ``out``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    for name, fig in report.figures.items():
        fig.savefig(out / f"{name}.png", dpi=110, bbox_inches="tight")
        plt.close(fig)
    (out / "report.md").write_text(report.markdown)
    write_json(out / "report.json", report.data)


def read_scenario(path: str) -> Any:
    """A :class:`Scenario` from a JSON file, or :class:`ParameterError`."""
    from ..errors import ParameterError
    from ..model.params import Scenario

    try:
        raw = json.loads(Path(path).read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise ParameterError(f"cannot read scenario file {path!r}: {exc}") from None
    if not isinstance(raw, dict) or not {"start", "target"} <= set(raw):
        raise ParameterError(
            f"scenario file {path!r} must be a JSON object with 'start', 'target' and "
            "optionally 'obstacles', 'start_velocity', 'name'"
        )
    return Scenario(
        start=raw["start"], target=raw["target"], obstacles=raw.get("obstacles", []),
        start_velocity=raw.get("start_velocity", (0.0, 0.0)), name=raw.get("name", "user"),
    )


def fmt_num(x: float, width: int = 9) -> str:
    """A number right-aligned in ``width`` columns (``-`` for None)."""
    return f"{x:{width}.4f}" if x == x and abs(x) != float("inf") else f"{x!s:>{width}}"
