"""Markdown tables for reports (pure formatting, no dependencies)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

__all__ = ["md_table"]


def _fmt(x: Any, digits: int = 4) -> str:
    if x is None:
        return "-"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int):
        return str(x)
    if isinstance(x, float):
        if math.isnan(x):
            return "nan"
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
        return f"{x:.{digits}f}"
    if isinstance(x, dict):
        return "; ".join(f"{k}: {_fmt(v, digits)}" for k, v in x.items())
    if isinstance(x, list | tuple):
        return ", ".join(_fmt(v, digits) for v in x)
    return str(x).replace("|", "\\|").replace("\n", " ")


def md_table(headers: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    """A GitHub markdown table; cells formatted with 4 decimals, ``|`` escaped."""
    head = "| " + " | ".join(headers) + " |"
    sep = "|" + "|".join("---" for _ in headers) + "|"
    body = ["| " + " | ".join(_fmt(c) for c in r) + " |" for r in rows]
    return "\n".join([head, sep, *body])
