"""Helpers shared by the subcommands: gain arguments, paths, JSON output, progress lines.

Paths. Every option that names a file or directory takes one of the argparse types
below, so a bad path is a one-line usage error (exit 2) before any computation:
:func:`output_file` (its directory must exist and be writable; nothing is created),
:func:`figure_file` (the same, with an image format matplotlib writes),
:func:`output_dir` (an existing writable directory, or a new one whose parent exists;
only that one directory is ever created, by :func:`make_output_dir`, which says so on
stderr) and :func:`input_file` (an existing readable file). Every write goes through
:func:`write_text`, :func:`write_json` or :func:`save_figure`, which turn an
``OSError`` at write time into a :class:`~mapof_hybrid.errors.MapofError`.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from ..errors import MapofError
from ..model.params import Gains

__all__ = ["ArgumentParser", "UsageError", "add_gain_arguments", "gains_from_args",
           "jsonable", "write_json", "write_text", "save_figure", "progress",
           "read_scenario", "fmt_eig", "fmt_num", "output_file", "figure_file",
           "output_dir", "input_file", "make_output_dir", "nonnegative_int", "positive_int"]


class UsageError(Exception):
    """A command-line usage error (bad option value); ``main`` prints it, exit code 2."""


class ArgumentParser(argparse.ArgumentParser):
    """argparse parser whose errors are one line (``prog: error: message``), exit 2."""

    def error(self, message: str) -> NoReturn:
        raise UsageError(f"{self.prog}: error: {message} (see {self.prog} --help)")


def nonnegative_int(text: str) -> int:
    """argparse type: an integer >= 0 (a seed, a count that may be zero)."""
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer >= 0, got {text!r}") from None
    if v < 0:
        raise argparse.ArgumentTypeError(f"expected an integer >= 0, got {text!r}")
    return v


def positive_int(text: str) -> int:
    """argparse type: an integer >= 1 (a number of runs, segments, workers)."""
    v = nonnegative_int(text)
    if v < 1:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text!r}")
    return v


# --------------------------------------------------------------------------- paths
def _parent(p: Path) -> Path:
    return p.parent if str(p.parent) else Path(".")


def _writable_dir(d: Path, what: str) -> None:
    if not d.exists():
        raise argparse.ArgumentTypeError(
            f"{what}: directory {str(d)!r} does not exist (it is not created; make it first)"
        )
    if not d.is_dir():
        raise argparse.ArgumentTypeError(f"{what}: {str(d)!r} is not a directory")
    if not os.access(d, os.W_OK | os.X_OK):
        raise argparse.ArgumentTypeError(f"{what}: directory {str(d)!r} is not writable")


def output_file(path: str) -> Path:
    """argparse type: a file that can be written (its directory exists; not a directory).

    The directory is probed by creating and removing the file if it does not exist
    yet, which catches directories that refuse files (``/proc``) before a long run.
    """
    p = Path(path)
    if p.is_dir() or path.endswith(os.sep):
        raise argparse.ArgumentTypeError(f"{path!r} is a directory, not a file")
    _writable_dir(_parent(p), f"cannot write {path!r}")
    if p.exists():
        if not os.access(p, os.W_OK):
            raise argparse.ArgumentTypeError(f"cannot write {path!r}: permission denied")
        return p
    try:
        with open(p, "x"):
            pass
        p.unlink()
    except OSError as exc:
        raise argparse.ArgumentTypeError(
            f"cannot write {path!r}: {exc.strerror or exc}"
        ) from None
    return p


def figure_file(path: str) -> Path:
    """argparse type: :func:`output_file` with a format matplotlib can save (by suffix)."""
    p = output_file(path)
    ext = p.suffix.lower().lstrip(".")
    if ext:
        from matplotlib.backend_bases import FigureCanvasBase

        fmts = FigureCanvasBase.get_supported_filetypes()
        if ext not in fmts:
            raise argparse.ArgumentTypeError(
                f"cannot save a figure as {path!r}: format {ext!r} is not one of "
                f"{', '.join(sorted(fmts))}"
            )
    return p


def output_dir(path: str) -> Path:
    """argparse type: an existing writable directory, or a new one whose parent exists.

    Nothing is created here; :func:`make_output_dir` creates it when the command writes.
    """
    p = Path(path)
    if p.exists():
        if not p.is_dir():
            raise argparse.ArgumentTypeError(
                f"{path!r} exists and is not a directory (an output directory is needed)"
            )
        _writable_dir(p, f"cannot write into {path!r}")
        return p
    _writable_dir(_parent(p), f"cannot create directory {path!r}")
    return p


def input_file(path: str) -> Path:
    """argparse type: an existing, readable file."""
    p = Path(path)
    if not p.exists():
        raise argparse.ArgumentTypeError(f"file {path!r} does not exist")
    if p.is_dir():
        raise argparse.ArgumentTypeError(f"{path!r} is a directory, not a file")
    if not os.access(p, os.R_OK):
        raise argparse.ArgumentTypeError(f"file {path!r} is not readable")
    return p


def _check(fn: Any, path: str | Path) -> Path:
    try:
        return Path(fn(str(path)))
    except argparse.ArgumentTypeError as exc:
        raise MapofError(str(exc)) from None


def make_output_dir(path: str | Path) -> Path:
    """Create the output directory the user named (only that one; its parent must exist).

    Says so on stderr when it creates it. Raises :class:`MapofError` on a bad path.
    """
    p = _check(output_dir, path)
    if not p.exists():
        try:
            p.mkdir()
        except OSError as exc:
            raise MapofError(f"cannot create directory {str(p)!r}: {exc.strerror or exc}") from None
        print(f"[mapof-hybrid] created directory {p}", file=sys.stderr)
    return p


def write_text(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` (its directory must exist); MapofError on failure."""
    p = _check(output_file, path)
    try:
        p.write_text(text)
    except OSError as exc:
        raise MapofError(f"cannot write {str(p)!r}: {exc.strerror or exc}") from None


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
    """Write ``payload`` as indented JSON (the directory must exist; see :func:`write_text`)."""
    write_text(path, json.dumps(jsonable(payload), indent=2) + "\n")


def save_figure(fig: Any, path: str | Path, **kwargs: Any) -> None:
    """``fig.savefig(path, **kwargs)`` and close it; MapofError on a bad path or format."""
    import matplotlib.pyplot as plt

    p = _check(figure_file, path)
    try:
        fig.savefig(p, **kwargs)
    except (OSError, ValueError) as exc:
        raise MapofError(f"cannot save figure {str(p)!r}: {exc}") from None
    finally:
        plt.close(fig)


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

    make_output_dir(out)
    for name, fig in report.figures.items():
        save_figure(fig, out / f"{name}.png", dpi=110, bbox_inches="tight")
    plt.close("all")
    write_text(out / "report.md", report.markdown)
    write_json(out / "report.json", report.data)


def read_scenario(path: str | Path) -> Any:
    """A :class:`Scenario` from a JSON file, or :class:`ParameterError`.

    Read strictly (:mod:`mapof_hybrid.model.files`): unknown keys, over-long numbers,
    ``NaN`` and deep nesting are refused with the file's name.
    """
    from ..model.files import load_json, scenario_from_dict

    raw = load_json(path, "scenario file")
    return scenario_from_dict(raw, f"scenario file {str(path)!r}")


def fmt_num(x: float, width: int = 9) -> str:
    """A number right-aligned in ``width`` columns (``-`` for None)."""
    return f"{x:{width}.4f}" if x == x and abs(x) != float("inf") else f"{x!s:>{width}}"
