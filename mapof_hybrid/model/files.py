"""Reading the model's values from JSON files, strictly.

A scenario file (``mapof-hybrid simulate --scenario FILE``, ``safety ... --scenario``)
and a search-space file (``safety falsify --space FILE``) are read by :func:`load_json`,
which turns every way a file can be malformed into one :class:`ParameterError` naming
the file and what is wrong:

* unreadable, not UTF-8, not JSON;
* a number written with more than :data:`MAX_NUMBER_CHARS` characters (Python's int
  parser refuses more than 4300 digits with a bare ``ValueError``; a float of 5000
  digits is read as ``inf``; no coordinate, gain or box bound needs more than 17
  significant digits);
* the JSON constants ``NaN``, ``Infinity``, ``-Infinity`` (not JSON numbers);
* nesting deeper than :data:`MAX_DEPTH` (the deepest legitimate file, a search space,
  nests three levels; deep nesting used to end in a ``RecursionError``).

:func:`scenario_from_dict` then reads a scenario object with exactly the keys of
:data:`SCENARIO_KEYS`; any other key is refused with the list of the allowed ones (a
``"horizon"`` in the file would otherwise change nothing and say nothing: the horizon
is an option of the command). The files the package writes (``safety falsify --save``,
:func:`mapof_hybrid.safety.evaluate.scenario_record`) carry exactly these keys.

Units: m, m/s.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ..errors import ParameterError
from .params import Scenario

__all__ = ["MAX_DEPTH", "MAX_NUMBER_CHARS", "SCENARIO_KEYS", "load_json",
           "scenario_from_dict"]

#: Longest number literal accepted in a file (characters, sign and exponent included).
MAX_NUMBER_CHARS = 100

#: Deepest nesting of lists and objects accepted in a file.
MAX_DEPTH = 32

#: The keys of a scenario file: the fields of :class:`~mapof_hybrid.model.params.Scenario`.
SCENARIO_KEYS = ("start", "target", "obstacles", "start_velocity", "name")


class _Refused(Exception):
    """Raised inside the JSON parser's hooks; turned into a ParameterError outside it."""


def _number(kind: type) -> Any:
    def parse(s: str) -> Any:
        if len(s) > MAX_NUMBER_CHARS:
            raise _Refused(f"a number written with {len(s)} characters ({s[:20]}...); "
                           f"at most {MAX_NUMBER_CHARS} are accepted")
        return kind(s)
    return parse


def _constant(s: str) -> Any:
    raise _Refused(f"{s} is not a JSON number (write finite numbers)")


def _depth(value: Any) -> int:
    """Nesting depth of a parsed JSON value (iterative: no recursion limit)."""
    deepest, stack = 0, [(value, 1)]
    while stack:
        v, d = stack.pop()
        if isinstance(v, dict | list):
            deepest = max(deepest, d)
            if d <= MAX_DEPTH:
                stack.extend((x, d + 1) for x in (v.values() if isinstance(v, dict) else v))
    return deepest


def load_json(path: str | Path, what: str) -> Any:
    """Parse the JSON file ``path``, refusing what no file of the package needs.

    Parameters
    ----------
    path : str or Path
    what : str
        What the file is, for the message ("scenario file", "search space").

    Returns
    -------
    The parsed value (dicts, lists, str, int, float, bool, None).

    Raises
    ------
    ParameterError
        Unreadable file, invalid JSON, a number longer than :data:`MAX_NUMBER_CHARS`
        characters, ``NaN`` / ``Infinity``, or nesting deeper than :data:`MAX_DEPTH`.
    """
    where = f"{what} {str(path)!r}"
    try:
        text = Path(path).read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise ParameterError(f"cannot read {where}: {exc}") from None
    try:
        raw = json.loads(text, parse_int=_number(int), parse_float=_number(float),
                         parse_constant=_constant)
    except _Refused as exc:
        raise ParameterError(f"cannot read {where}: {exc}") from None
    except RecursionError:
        raise ParameterError(f"cannot read {where}: lists or objects nested deeper than "
                             f"{MAX_DEPTH} levels") from None
    except ValueError as exc:  # JSONDecodeError
        raise ParameterError(f"cannot read {where}: {exc}") from None
    if _depth(raw) > MAX_DEPTH:
        raise ParameterError(f"cannot read {where}: lists or objects nested deeper than "
                             f"{MAX_DEPTH} levels")
    return raw


def scenario_from_dict(raw: Any, source: str = "scenario") -> Scenario:
    """A :class:`Scenario` from a scenario file's object, refusing unknown keys.

    Parameters
    ----------
    raw : Any
        The parsed file (a JSON object with ``start`` and ``target``, optionally
        ``obstacles`` (default none), ``start_velocity`` (default at rest) and
        ``name``).
    source : str
        Where it came from, for the message.

    Raises
    ------
    ParameterError
        Not an object, a missing or unknown key, or an invalid value (as
        :class:`Scenario`).

    Examples
    --------
    >>> scenario_from_dict({"start": [0, 0], "target": [30, 0]}).target
    (30.0, 0.0)
    >>> scenario_from_dict({"start": [0, 0], "target": [30, 0], "horizon": 1e9})
    Traceback (most recent call last):
    ...
    mapof_hybrid.errors.ParameterError: scenario: unknown key(s) ['horizon']; allowed: \
start, target, obstacles, start_velocity, name (the horizon is an option of the \
command, e.g. simulate --horizon SECONDS)
    """
    allowed = ", ".join(SCENARIO_KEYS)
    if not isinstance(raw, Mapping):
        raise ParameterError(f"{source}: must be a JSON object with keys {allowed}; got "
                             f"{type(raw).__name__}")
    unknown = sorted(set(raw) - set(SCENARIO_KEYS))
    if unknown:
        hint = ""
        if "horizon" in unknown:
            hint = " (the horizon is an option of the command, e.g. simulate --horizon SECONDS)"
        elif "scenario" in unknown:
            hint = " (a record that holds a scenario under 'scenario': save that object alone)"
        raise ParameterError(f"{source}: unknown key(s) {unknown}; allowed: {allowed}{hint}")
    missing = [k for k in ("start", "target") if k not in raw]
    if missing:
        raise ParameterError(f"{source}: missing key(s) {missing}; allowed: {allowed}")
    name = raw.get("name", "user")
    if not isinstance(name, str):
        raise ParameterError(f"{source}: name must be a string, got {name!r}")
    try:
        return Scenario(start=raw["start"], target=raw["target"],
                        obstacles=raw.get("obstacles", []),
                        start_velocity=raw.get("start_velocity", (0.0, 0.0)), name=name)
    except ParameterError as exc:
        raise ParameterError(f"{source}: {exc}") from None
