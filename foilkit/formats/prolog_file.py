"""The text of a file SWI-Prolog would consult: bk.pl, exs.pl, bias.pl."""

from __future__ import annotations

from pathlib import Path

from ..errors import TaskError
from ..fileio import read_text


def read_prolog_file(path: str | Path) -> str:
    """The text of `path` as SWI-Prolog reads it.

    SWI-Prolog skips the first line of a file that starts with `#` (a script's
    `#!` line; Popper's robots-linear/exs.pl opens with `#T1`), so that line is
    read as blanks here. Blanking, not deleting, keeps every later line number
    and offset the file's own, for error messages.
    """
    text = read_text(path, error=TaskError)
    start = 1 if text.startswith("\ufeff") else 0
    if not text.startswith("#", start):
        return text
    end = text.find("\n")
    end = len(text) if end < 0 else end
    return text[:start] + " " * (end - start) + text[end:]
