"""The Markdown tables the side studies render (finite size, speed against accuracy, GA
geometry): one layout, with every ``value ± error`` cell written by
``statistics.value_error_text`` (the error to 2 significant digits, the value to the same
decimal)."""

from __future__ import annotations

from typing import Iterable, Sequence


def table(header: Sequence[str], rows: Iterable[Sequence]) -> list[str]:
    """The lines of a Markdown table: the ``header`` cells, the rule, one line per row of
    cells (each written with ``str``)."""
    return [_line(header), "|" + "---|" * len(header)] + [_line(row) for row in rows]


def _line(cells: Sequence) -> str:
    return "| " + " | ".join(str(cell) for cell in cells) + " |"
