"""Files of ground facts into a FactBase: `read_facts`.

A path is streamed block by block (`foilkit.fileio.text_blocks`), so a big
file of plain facts is never held whole in memory; the blocks go through the
parser's fast path for facts (foilkit/language/parser.py).
"""

from __future__ import annotations

import os
from typing import IO

from ..fileio import text_blocks
from ..language import parser
from ..language.grammar import STARTS
from ..language.parser import load_blocks, load_text, stream_blocks
from .factbase import FactBase

__all__ = ["read_facts"]


def read_facts(
    source: str | os.PathLike | IO[str],
    factbase: FactBase | None = None,
    *,
    filename: str | None = None,
    dialect: str = "prolog",
) -> FactBase:
    """Load a file of ground facts into a FactBase (a new one unless given).

    `source` is a path (`pathlib.Path`, or a str without newline or '('), an
    open text file, or the text itself. Directives are skipped; a rule or a
    fact with variables or compound arguments is a ParseError, since a fact
    base holds constants only (use `parse_program(text, facts=fb)` for files
    that mix facts and rules). A path that is missing or not UTF-8 text is a
    FileError (foilkit.fileio.text_blocks).

    >>> fb = read_facts("edge(a,b).\\nedge(b,c).\\n")
    >>> fb.relation("edge", 2).shape
    (2, 2)
    """
    if dialect not in STARTS:
        raise ValueError(f"dialect must be 'prolog' or 'souffle', not {dialect!r}")
    facts = factbase if factbase is not None else FactBase()
    if hasattr(source, "read"):
        load_blocks(
            facts, stream_blocks(source), filename or getattr(source, "name", None), dialect
        )
    elif isinstance(source, os.PathLike) or not (
        "\n" in source or "(" in source or not source.strip()
    ):
        path = os.fspath(source)
        blocks = text_blocks(path, size=parser.BLOCK, what="facts")
        load_blocks(facts, blocks, filename or path, dialect)
    else:
        load_text(facts, source, filename, dialect)
    return facts
