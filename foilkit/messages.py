"""How messages word what they name: counts, short listings, predicate keys, examples.

    >>> count(2, "example"), listing(["a", "b"]), format_keys([("q", 2), ("p", 1)])
    ('2 examples', 'a, b', 'p/1, q/2')
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from .language.terms import Atom, Value, value_term

__all__ = ["SHOWN", "count", "format_example", "format_keys", "listing"]

Key = tuple[str, int]

# Error messages list this many offending examples, then say how many more.
SHOWN = 5


def format_example(target: str, values: Sequence[Value]) -> str:
    """An example tuple as the Prolog atom a user would write."""
    return str(Atom(target, tuple(value_term(v) for v in values)))


def listing(items: Sequence[str]) -> str:
    """`a, b, c` with at most a few items and a count of the rest."""
    shown = ", ".join(items[:SHOWN])
    rest = len(items) - SHOWN
    return f"{shown} and {rest} more" if rest > 0 else shown


def count(n: int, noun: str) -> str:
    """`1 example`, `2 examples`."""
    return f"{n} {noun}" if n == 1 else f"{n} {noun}s"


def format_keys(keys: Iterable[Key]) -> str:
    """`p/1, q/2`, sorted, for messages."""
    return listing([f"{n}/{a}" for n, a in sorted(keys)]) or "none"
