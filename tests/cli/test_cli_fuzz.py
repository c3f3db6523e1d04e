"""Fuzz every subcommand with bad numbers, bad paths and bad files (issue 15).

The subcommands come from :func:`mapof_hybrid.cli.commands` and their options from
argparse introspection, so commands added later are fuzzed without editing this file.
Each case must end in a clean success (exit 0/1) or in exactly one error line on
stderr with exit code 2: never a traceback.

Runs in-process (``main(argv)`` with capsys). A case that is still computing after
``BUDGET`` seconds has been accepted as valid input (bad inputs are refused before
any computation); it is interrupted there, which keeps the whole fuzz to ~20 s.
"""

from __future__ import annotations

import _thread
import argparse
import importlib
import pkgutil
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from mapof_hybrid.cli import _common, build_parser, commands, main

BUDGET = 0.4  # s of computation after which a case counts as accepted input
RETRY = 1.0  # s between further interrupts of a case still computing (_Timer)
BAD_NUMBERS = ["nan", "inf", "-1", "0", "1e308", "5e-324", "abc"]
PATH_NAMES = {"json", "plot", "out", "scenario", "save", "space", "out_dir", "load",
              "input", "output", "report", "figure"}
READ_TYPES = {_common.input_file}
DIR_TYPES = {_common.output_dir}
WRITE_TYPES = {_common.output_file, _common.figure_file}
#: flags that make a valid run cheap, added whenever a command has them
CHEAP_FLAGS = ("--quick", "--no-certificates", "--quiet")


class _Timer:
    """Interrupt the main thread after ``BUDGET`` s (KeyboardInterrupt, which no
    ``except Exception`` eats; a thread, not SIGALRM, which the commands use themselves),
    and again every ``RETRY`` s until the command ends: an interrupt that the main thread
    takes inside a finalizer (``__del__``, a weakref callback, run by the garbage
    collector at any bytecode) is printed and ignored by Python, and once in a full test
    run that left a command computing for good."""

    def __init__(self) -> None:
        self.fired = False
        self._stop = threading.Event()
        self.thread = threading.Thread(target=self._loop, daemon=True)

    def _loop(self) -> None:
        wait = BUDGET
        while not self._stop.wait(wait):
            self.fired = True
            _thread.interrupt_main()
            wait = RETRY

    def __enter__(self) -> _Timer:
        # ``interrupt_main`` calls the SIGINT handler: make it the one that raises
        self._old = signal.signal(signal.SIGINT, signal.default_int_handler)
        self.thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self.thread.join()
        if self.fired:  # absorb an interrupt that arrives after the command returned
            try:
                time.sleep(0.05)
            except KeyboardInterrupt:
                pass
        if self._old is not None:  # None: a handler not installed from Python
            signal.signal(signal.SIGINT, self._old)


def _subparsers(
    parser: argparse.ArgumentParser | None = None,
) -> dict[str, argparse.ArgumentParser]:
    parser = build_parser() if parser is None else parser
    act = next((a for a in parser._actions if isinstance(a, argparse._SubParsersAction)), None)
    return {} if act is None else dict(act.choices)


def _leaf_parsers() -> Iterator[tuple[str, list[str], argparse.ArgumentParser]]:
    """(command, argv prefix, parser) for every leaf: ``safety certify`` is its own leaf."""
    for name, p in _subparsers().items():
        inner = _subparsers(p)
        if not inner:
            yield name, [name], p
        for sub, q in inner.items():
            yield name, [name, sub], q


def _is_path(a: argparse.Action) -> str | None:
    """'read', 'dir', 'write' for a path-like option, else None."""
    if a.type in READ_TYPES:
        return "read"
    if a.type in DIR_TYPES:
        return "dir"
    if a.type in WRITE_TYPES:
        return "write"
    meta = str(a.metavar or "").upper()
    if a.dest in PATH_NAMES or "FILE" in meta or "DIR" in meta or "PATH" in meta:
        if a.dest in ("scenario", "space", "load", "input"):
            return "read"
        return "dir" if "DIR" in meta else "write"
    return None


def _base(p: argparse.ArgumentParser, choice_for: dict[str, str]) -> list[str]:
    """Valid, cheap arguments: positionals, required options, cheap flags."""
    argv: list[str] = []
    for a in p._actions:
        if not a.option_strings:
            if a.choices:
                argv.append(choice_for.get(a.dest, next(iter(a.choices))))
            else:
                argv.append("1")
        elif a.required:
            argv += [a.option_strings[0], next(iter(a.choices)) if a.choices else "1"]
        elif any(f in a.option_strings for f in CHEAP_FLAGS):
            argv.append(a.option_strings[0])
    return argv


def _choice_for(p: argparse.ArgumentParser, a: argparse.Action) -> dict[str, str]:
    """Use the positional choice an option's help is about ("random: number of runs")."""
    for pos in p._actions:
        if not pos.option_strings and pos.choices:
            for c in pos.choices:
                if str(a.help or "").startswith(f"{c}:"):
                    return {pos.dest: c}
    return {}


def _cases(tmp: Path) -> Iterator[tuple[str, list[str]]]:
    existing_file = tmp / "exists.txt"
    existing_file.write_text("x")
    malformed = tmp / "malformed.json"
    malformed.write_text('{"start": [0, 0], "target": ')
    wrong_shape = tmp / "wrong.json"
    wrong_shape.write_text('{"start": "ab", "target": [1, 2, 3]}')
    binary = tmp / "binary.json"
    binary.write_bytes(b"\xff\xfe\x00garbage")
    bad_paths = {
        "write": ["/proc/nope/x.png", str(tmp), str(tmp / "missing" / "x.json"), "/proc/x.json"],
        "dir": ["/proc/nope/x", str(existing_file), str(tmp / "missing" / "d")],
        "read": ["/proc/nope/x", str(tmp), str(malformed), str(wrong_shape), str(binary)],
    }
    for name, prefix, p in _leaf_parsers():
        for a in p._actions:
            if not a.option_strings or isinstance(a, argparse._HelpAction):
                continue
            flag = a.option_strings[0]
            base = _base(p, _choice_for(p, a))
            if a.required:  # replace its base value
                i = base.index(flag)
                base = base[:i] + base[i + 2:]
            kind = _is_path(a)
            if kind is not None:
                for v in bad_paths[kind]:
                    yield name, [*prefix, *base, flag, v]
            elif a.type in (float, int, _common.positive_int, _common.nonnegative_int):
                for v in BAD_NUMBERS:
                    yield name, [*prefix, *base, flag, v]


def _run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int | None, str]:
    code: int | None
    timer = _Timer()
    try:
        with timer:
            code = main(argv)
    except KeyboardInterrupt:
        code = None  # accepted and computing: a valid input
    except SystemExit as exc:  # --help / --version only
        code = int(exc.code or 0)
    except Exception as exc:  # a traceback: what the fuzz hunts
        if timer.fired and _interrupted(exc):
            code = None  # the interrupt, wrapped by the code it hit
        else:
            code = -1
            print(f"Traceback: {type(exc).__name__}: {exc}", file=sys.stderr)
    return code, capsys.readouterr().err


def _interrupted(exc: BaseException | None) -> bool:
    while exc is not None:
        if isinstance(exc, KeyboardInterrupt):
            return True
        exc = exc.__cause__ or exc.__context__
    return False


def _preimport() -> None:
    """Import what the commands import and compile what they compile, so that an interrupt
    never lands in an import or in a compiler."""
    import cvxpy  # noqa: F401
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot  # noqa: F401
    import scipy.integrate  # noqa: F401
    import scipy.linalg  # noqa: F401
    import scipy.optimize  # noqa: F401

    import mapof_hybrid

    for mod in pkgutil.walk_packages(mapof_hybrid.__path__, "mapof_hybrid."):
        if not mod.name.endswith("__main__"):
            importlib.import_module(mod.name)
    # Compile (or load from numba's cache) the batch kernel now: an interrupt that lands
    # inside LLVM while it compiles aborts the interpreter instead of raising.
    from mapof_hybrid.model import paper
    from mapof_hybrid.sim import simulate_batch

    simulate_batch([paper.SCENARIO_1], paper.GAINS, paper.GEOMETRY, paper.DWELL)


def test_every_command_is_fuzzed() -> None:
    assert set(_subparsers()) == set(commands())


def test_fuzz_one_line_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                              monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    _preimport()
    failures, n, seen = [], 0, set()
    for name, argv in _cases(tmp_path):
        n += 1
        seen.add(name)
        code, err = _run(argv, capsys)
        lines = [ln for ln in err.splitlines() if ln.strip()
                 and not ln.startswith("[mapof-hybrid]")]
        if code is None or code in (0, 1):
            if "Traceback" in err:
                failures.append((argv, code, err[-300:]))
            continue
        if code != 2 or len(lines) != 1 or "error" not in lines[0]:
            failures.append((argv, code, err[-300:]))
    assert n > 100 and seen == set(commands())
    assert not failures, "\n".join(f"{a}: exit {c}: {e!r}" for a, c, e in failures[:40])


def test_plot_into_missing_directory_creates_nothing(tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    target = tmp_path / "nonexistent_dir" / "x.png"
    assert main(["simulate", "scenario1", "--plot", str(target)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "does not exist" in err[0]
    assert not target.parent.exists()


def test_reproduce_out_existing_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    f = tmp_path / "report"
    f.write_text("keep me")
    assert main(["reproduce", "--quick", "--out", str(f)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "is not a directory" in err[0]
    assert f.read_text() == "keep me"


def test_make_output_dir_creates_only_the_named_directory(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    d = _common.make_output_dir(tmp_path / "out")
    assert d.is_dir() and "created directory" in capsys.readouterr().err
    with pytest.raises(_common.MapofError, match="does not exist"):
        _common.make_output_dir(tmp_path / "a" / "b")
    assert not (tmp_path / "a").exists()


def test_write_json_failure_is_a_named_error(tmp_path: Path) -> None:
    with pytest.raises(_common.MapofError, match="cannot write"):
        _common.write_json("/proc/x.json", {"a": 1})


def test_subprocess_smoke() -> None:
    r = subprocess.run(
        [sys.executable, "-m", "mapof_hybrid", "simulate", "scenario1", "--horizon", "abc"],
        capture_output=True, text=True, timeout=120,
    )
    assert r.returncode == 2
    assert len(r.stderr.strip().splitlines()) == 1 and "invalid float value" in r.stderr
