"""Tight integer facts: blocks of `name(N1,...,Nk).` lines, read as numbers by numpy.

Generated fact files (graphs, benchmarks, exported tables) are mostly lines of
one bare name and unsigned integers written without spaces. Such a block is
checked and parsed as a byte array, with no Python code per line or per
number; the fast path of facts (foilkit/language/fastfacts.py) tries it first
and reads everything else its own way.
"""

from __future__ import annotations

import re

import numpy as np

_TIGHT_HEAD = re.compile(r"[a-z][a-zA-Z0-9_]*\(")
#: Digits of the widest number the tight integer path reads (below 2**63).
_TIGHT_DIGITS = 18
_NL, _SPACE, _CLOSE, _COMMA, _DOT, _ZERO, _NINE = b"\n ),.09"


def tight_integers(block: str) -> tuple[str, np.ndarray] | None:
    """(predicate, rows) when every line of `block` is `name(N1,...,Nk).` with one
    bare name and unsigned integers, written tightly (the shape of big generated
    fact files), else None. No Python code runs per line or per number: the
    block is checked as a byte array and its numbers parsed by numpy.

        >>> name, rows = tight_integers("e(1,2).\\ne(3,40).\\n")
        >>> name, rows.tolist()
        ('e', [[1, 2], [3, 40]])
        >>> tight_integers("e(1,2).\\ne(3).\\n") is None
        True
    """
    head = _TIGHT_HEAD.match(block)
    if head is None or not block.isascii():
        return None
    # A block of atoms is turned away by its first line, before any pass over it.
    line_end = block.find("\n")
    first_args = block[head.end() : (line_end if line_end >= 0 else len(block)) - 2]
    if not first_args.replace(",", "").isdigit():
        return None
    if not block.endswith("\n"):
        block += "\n"
    prefix = head.group().encode()
    k = len(prefix)
    buf = np.frombuffer(block.encode(), dtype=np.uint8)
    ends = np.flatnonzero(buf == _NL)
    starts = np.empty_like(ends)
    starts[0], starts[1:] = 0, ends[:-1] + 1
    # Each line is the prefix, at least one digit, then ").\n".
    if int((ends - starts).min()) < k + 3:
        return None
    if not all((buf[starts + j] == byte).all() for j, byte in enumerate(prefix)):
        return None
    opens, closes = starts + (k - 1), ends - 2
    if not ((buf[closes] == _CLOSE) & (buf[ends - 1] == _DOT)).all():
        return None
    # Every byte but digits and commas has been seen above, at its place in a line,
    # when their number is all there are.
    digit = (buf >= _ZERO) & (buf <= _NINE)
    comma = buf == _COMMA
    seen = len(ends) * (sum(not _ZERO <= b <= _NINE for b in prefix) + 3)
    if len(buf) - int(np.count_nonzero(digit)) - int(np.count_nonzero(comma)) != seen:
        return None
    # The field bounds of line i are its '(', its commas and its ')': one row each
    # exactly when every line has as many commas.
    bounds = comma
    bounds[opens] = bounds[closes] = True
    where = np.flatnonzero(bounds)
    if len(where) % len(ends):
        return None
    where = where.reshape(len(ends), -1)
    if not ((where[:, 0] == opens).all() and (where[:, -1] == closes).all()):
        return None
    gaps = np.diff(where, axis=1)
    if int(gaps.min()) < 2 or int(gaps.max()) > _TIGHT_DIGITS + 1:
        return None
    spaced = np.where(digit, buf, _SPACE).astype(np.uint8)
    if any(_ZERO <= b <= _NINE for b in prefix):
        for j in range(k):
            spaced[starts + j] = _SPACE
    numbers = np.fromstring(spaced.tobytes(), dtype=np.int64, sep=" ")
    if numbers.size != where.size - len(ends):
        return None
    return prefix[:-1].decode(), numbers.reshape(len(ends), -1)


def tight_runs(block: str) -> list[tuple[str, np.ndarray]] | None:
    """`tight_integers` for a block whose lines run through several predicates
    (or arities) one after the other, as a generated file's do where one
    relation ends and the next starts: (predicate, rows) per run, or None if
    any run is not tight.

        >>> [(name, rows.tolist()) for name, rows in tight_runs("n(0).\\nn(1).\\ne(0,1).\\n")]
        [('n', [[0], [1]]), ('e', [[0, 1]])]
    """
    # Most blocks of a big file hold one relation: tried whole, no line is searched.
    whole = tight_integers(block)
    if whole is not None:
        return [whole]
    runs = []
    while block:
        head = _TIGHT_HEAD.match(block)
        if head is None:
            return None
        # The first line that does not start with this head ends the run (a C-level
        # scan: no Python code per line).
        other = re.search(r"\n(?!" + re.escape(head.group()) + ")", block)
        cut = len(block) if other is None else other.end()
        run = tight_integers(block[:cut])
        if run is None:
            return None
        runs.append(run)
        block = block[cut:]
    return runs
