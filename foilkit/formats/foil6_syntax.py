"""The pieces of FOIL 6's `.d` syntax: header and number patterns, escapes and
comments, and the declarations `foilkit.formats.foil6` reads into."""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from ..language.terms import Value

Key = tuple[str, int]

HEADER = re.compile(r"(\*?)([^\s(),;:*#][^\s(),;:]*)\s*\(([^()]*)\)\s*(\S*)\s*\Z")
INT = re.compile(r"[-+]?\d+\Z")
FLOAT = re.compile(r"[-+]?(\d+\.\d*|\.\d+|\d+)([eE][-+]?\d+)?\Z")
MISSING = "?"


@dataclass
class TypeDecl:
    """A type declaration: its constants, in order when `ordered`."""

    name: str
    line: int
    ordered: bool = False
    continuous: bool = False
    constants: list[Value] = field(default_factory=list)
    theory: list[Value] = field(default_factory=list)
    members: set[Value] = field(default_factory=set)  # the constants, for membership


@dataclass
class RelationDecl:
    """A relation: its header, its tuples (and their lines) and its test cases."""

    name: str
    types: tuple[str, ...]
    line: int
    background: bool
    modes: list[tuple[str, ...]]
    pos: list[tuple] = field(default_factory=list)
    neg: list[tuple] | None = None
    pos_lines: list[int] = field(default_factory=list)
    neg_lines: list[int] = field(default_factory=list)
    test_pos: list[tuple] = field(default_factory=list)
    test_neg: list[tuple] = field(default_factory=list)

    @property
    def key(self) -> Key:
        return (self.name, len(self.types))


def split_unescaped(text: str, sep: str) -> list[str]:
    """Split on `sep` where it is not escaped by a backslash; escapes stay."""
    if "\\" not in text:
        return text.split(sep)
    parts, start, i = [], 0, 0
    while i < len(text):
        if text[i] == "\\":
            i += 2
            continue
        if text[i] == sep:
            parts.append(text[start:i])
            start = i + 1
        i += 1
    parts.append(text[start:])
    return parts


def unescape(text: str) -> str:
    """`text` with its backslash escapes resolved."""
    return re.sub(r"\\(.)", r"\1", text) if "\\" in text else text


def uncommented(line: str) -> str:
    """`line` up to an unescaped `|` (a comment)."""
    return split_unescaped(line, "|")[0] if "|" in line else line


def constant(token: str) -> Value:
    """A token as a constant: an int or a float where it is written as one."""
    # Numbers written as numbers become numbers, so theories print `B = 0`.
    if INT.match(token):
        return int(token)
    if FLOAT.match(token) and "." in token:
        return float(token)
    return token
