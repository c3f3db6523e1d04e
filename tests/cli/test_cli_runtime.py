"""CLI helpers of the campaign commands: executor options, section progress, sweep ranges."""

from __future__ import annotations

import argparse

import pytest

from mapof_hybrid.cli._runtime import add_executor_arguments, executor_kwargs
from mapof_hybrid.cli._sections import section_progress
from mapof_hybrid.cli.study_cmds import parse_range
from mapof_hybrid.errors import MapofError


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser()
    add_executor_arguments(p)
    p.add_argument("--quiet", action="store_true")
    return p


def test_executor_kwargs_from_the_options():
    a = _parser().parse_args(["--workers", "3", "--dask", "--out", "s.jsonl"])
    assert executor_kwargs(a) == {"workers": 3, "scheduler": None, "dask": True,
                                  "out": "s.jsonl"}
    a = _parser().parse_args(["--scheduler", "tcp://h:8786"])
    assert executor_kwargs(a)["scheduler"] == "tcp://h:8786"
    with pytest.raises(MapofError, match="not both"):
        executor_kwargs(_parser().parse_args(["--scheduler", "tcp://h:1", "--dask"]))
    with pytest.raises(SystemExit):
        _parser().parse_args(["--workers", "0"])


def test_section_progress_prints_steps_unless_quiet(capsys):
    for quiet, want in ((False, True), (True, False)):
        args = _parser().parse_args(["--quiet"] if quiet else [])
        with section_progress(args, ("a", "b"), "test") as say:
            say("a: first")
            say("b: second")
        io = capsys.readouterr()
        assert io.out == ""
        assert ("[mapof-hybrid] b: second" in io.err) is want


def test_parse_range():
    assert parse_range("1:2:3") == [1.0, 1.5, 2.0]
    assert parse_range("4.37") == [4.37]
    assert parse_range("2:3:1") == [2.0]
    for bad in ("1:2", "1:2:0", "a:b:c", "1:inf:3"):
        with pytest.raises(MapofError, match="LO:HI:N"):
            parse_range(bad)
