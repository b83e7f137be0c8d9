"""Prolog text cut into statements, the neck of a clause, and the line an item came
from: the scanning that bias files, background files and error messages share.

    >>> list(statements("p(a).\\n% note\\nq(X) :- p(X).\\n"))
    [(1, 'p(a).'), (3, 'q(X) :- p(X).')]
    >>> neck("q(X) :- p(X).")
    5
"""

from __future__ import annotations

from collections.abc import Iterator

from ..errors import FoilkitError

__all__ = ["line_of", "neck", "statements"]


def statements(text: str) -> Iterator[tuple[int, str]]:
    """Split Prolog text into `(line, statement)` pairs, each ending with its `.`.

    Quotes and comments are respected, and a `.` inside a number such as
    `0.5` does not end a statement. Trailing text without a final `.` is
    returned as a last statement so that the caller can report it.
    """
    i, n, line = 0, len(text), 1
    start: int | None = None
    start_line = 1
    while i < n:
        c = text[i]
        if c == "\n":
            line += 1
            i += 1
            continue
        if c == "%":
            while i < n and text[i] != "\n":
                i += 1
            continue
        if c == "/" and text.startswith("/*", i):
            end = text.find("*/", i + 2)
            end = n if end < 0 else end + 2
            line += text.count("\n", i, end)
            i = end
            continue
        if c.isspace():
            i += 1
            continue
        if start is None:
            start, start_line = i, line
        if c in "'\"":
            i += 1
            while i < n and text[i] != c:
                if text[i] == "\\":
                    i += 1
                elif text[i] == "\n":
                    line += 1
                i += 1
            i += 1
            continue
        if c == "." and (i + 1 >= n or text[i + 1].isspace() or text[i + 1] == "%"):
            yield start_line, text[start : i + 1]
            start = None
        i += 1
    if start is not None:
        yield start_line, text[start:].strip()


def neck(statement: str) -> int:
    """Offset of the `:-` that separates head and body (outside brackets and quotes)."""
    depth, i, n = 0, 0, len(statement)
    while i < n:
        c = statement[i]
        if c in "'\"`":
            end = statement.find(c, i + 1)
            while end > 0 and statement[end - 1] == "\\":
                end = statement.find(c, end + 1)
            i = n if end < 0 else end + 1
            continue
        if c in "([{":
            depth += 1
        elif c in ")]}":
            depth -= 1
        elif depth == 0 and statement.startswith(":-", i):
            return i
        i += 1
    return -1


def line_of(text: str, item: object) -> int | str:
    """The line of the first statement of `text` that parses to `item` (for errors)."""
    from .parser import parse_program

    for line, statement in statements(text):
        try:
            if item in parse_program(statement).items:
                return line
        except FoilkitError:
            continue
    return "?"
