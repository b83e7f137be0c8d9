"""The fast path for ground facts: one regular expression per line, no grammar.

A *clean* line holds exactly one ground fact whose arguments are bare atoms,
numbers, quoted atoms or strings (`edge(a, 'B c', -1.5e3).`), optionally
followed by a `%` comment; blank and comment-only lines are clean too. Clean
lines are self-contained, so a run of them can be decoded in bulk: matched
with one `findall`, tokens deduplicated before they are turned into Python
values, and interned into a FactBase as whole integer arrays. Everything
else goes through the lark grammar (foilkit/language/parser.py), which reads the same
text to the same objects; the tests check that the two agree.
"""

from __future__ import annotations

import math
import re
from collections import defaultdict
from dataclasses import dataclass
from functools import cache, cached_property
from itertools import chain, repeat
from operator import itemgetter
from typing import TYPE_CHECKING

import numpy as np

from .terms import Atom, Clause, Const
from .tight_facts import tight_runs

if TYPE_CHECKING:
    from ..facts.factbase import FactBase

# One escape sequence inside quotes (ISO/SWI-Prolog set): a named character,
# `\xHEX\` or `\OCTAL\` codes, or a backslash-newline continuation.
_ESCAPE_BODY = r"""[\\'"`ntrabfv0es\n]|x[0-9a-fA-F]+\\|[0-7]+\\"""
_ESCAPE = re.compile(rf"\\(?:{_ESCAPE_BODY})|\\[\s\S]?|''|\"\"")
_NAMED = {
    "\\": "\\", "'": "'", '"': '"', "`": "`", "n": "\n", "t": "\t", "r": "\r", "a": "\a",
    "b": "\b", "f": "\f", "v": "\v", "0": "\0", "e": "\x1b", "s": " ", "\n": "",
}  # fmt: skip


class EscapeError(ValueError):
    """An escape sequence that is not one of Prolog's; `offset` is its index in the token."""

    def __init__(self, message: str, offset: int) -> None:
        super().__init__(message)
        self.offset = offset


def unquote(token: str) -> str:
    """The text of a quoted atom or string token, escapes decoded.

    >>> unquote(r"'it\\'s'"), unquote("'it''s'")
    ("it's", "it's")
    """
    body = token[1:-1]
    if "\\" not in body and token[0] * 2 not in body:
        return body

    def decode(m: re.Match) -> str:
        text = m.group()
        if text in ("''", '""'):
            return text[0]
        code = text[1:]
        if code in _NAMED:
            return _NAMED[code]
        if code.endswith("\\") and len(code) > 1:
            value = int(code[1:-1], 16) if code[0] == "x" else int(code[:-1], 8)
            if value <= 0x10FFFF:
                return chr(value)
            raise EscapeError(f"character code in {text!r} is out of range", m.start() + 1)
        raise EscapeError(f"unknown escape sequence {text!r}", m.start() + 1)

    return _ESCAPE.sub(decode, body)


def number_value(token: str) -> int | float:
    """The value of a NUMBER token; floats must be finite."""
    if "." in token or "e" in token or "E" in token:
        value = float(token)
        if not math.isfinite(value):
            raise ValueError(f"number {token} is out of range")
        return value
    return int(token)


def token_value(token: str) -> str | int | float:
    """The constant a fast-path argument token stands for."""
    first = token[0]
    if first == "'" or first == '"':
        return unquote(token)
    if first == "-" or first.isdigit():
        return number_value(token)
    return token


class FastPathMiss(Exception):
    """A clean-looking block the fast path cannot decode; the grammar takes it instead."""


# --------------------------------------------------------------- dialects ----

_QUOTED = rf"""'(?:[^'\\\n]|''|\\(?:{_ESCAPE_BODY}))*'"""
_STRING = rf'''"(?:[^"\\\n]|""|\\(?:{_ESCAPE_BODY}))*"'''
_NUMBER = r"-?[0-9]+(?:\.[0-9]+)?(?:[eE][-+]?[0-9]+)?"
_BARE = r"[a-z][a-zA-Z0-9_]*"
_IDENT = r"[A-Za-z_][A-Za-z0-9_]*"
# Quoted tokens without escapes or doubled quotes, for uniform lines.
_PLAIN_ATOM = r"'[^'\\\n]*'"
_PLAIN_STRING = r'"[^"\\\n]*"'
_MAX_UNIFORM = 16  # widest arity with its own uniform-line pattern


@dataclass(frozen=True)
class Dialect:
    """What a clean fact line looks like in one dialect.

    The patterns compile on first use: compiling them all costs ~20 ms, more
    than reading a few rules takes, and a program without fact lines needs
    only `dirty`.
    """

    name: str
    pred: str  # a predicate token
    arg_source: str  # an argument token
    plain_pred: str  # predicate names and arguments of uniform lines
    plain_arg: str

    @cached_property
    def _fact_source(self) -> str:
        args = rf"(?:{self.arg_source})(?:[ \t]*,[ \t]*(?:{self.arg_source}))*"
        return rf"[ \t]*({self.pred})(?:\([ \t]*({args})[ \t]*\))?[ \t]*\.[ \t\r]*(?:%[^\n]*)?"

    @cached_property
    def fact(self) -> re.Pattern:
        """One fact line; groups: predicate token, argument text."""
        return re.compile(rf"^{self._fact_source}$", re.M)

    @cached_property
    def dirty(self) -> re.Pattern:
        """The start of the next line that is not clean."""
        return re.compile(rf"^(?!(?:{self._fact_source}|[ \t\r]*(?:%[^\n]*)?)$)", re.M)

    @cached_property
    def arg(self) -> re.Pattern:
        """One argument token inside the argument text."""
        return re.compile(self.arg_source)


DIALECTS = {
    "prolog": Dialect(
        "prolog",
        f"{_BARE}|{_QUOTED}",
        f"{_BARE}|{_NUMBER}|{_QUOTED}|{_STRING}",
        _BARE,
        f"{_BARE}|{_NUMBER}|{_PLAIN_ATOM}|{_PLAIN_STRING}",
    ),
    "souffle": Dialect(
        "souffle", _IDENT, f"{_NUMBER}|{_STRING}", _IDENT, f"{_NUMBER}|{_PLAIN_STRING}"
    ),
}


@cache
def _uniform_line(dialect: str, arity: int) -> re.Pattern:
    """A line `p(a1,...,an).` with one capture group per argument."""
    d = DIALECTS[dialect]
    arg = rf"[ \t]*({d.plain_arg})[ \t]*"
    args = ",".join([arg] * arity)
    return re.compile(rf"^[ \t]*({d.plain_pred})\({args}\)[ \t]*\.[ \t\r]*$", re.M)


# ------------------------------------------------------------------ decode ----


# Blank and comment-only lines, which a uniform block may contain.
_LAYOUT_LINES = re.compile(r"^[ \t\r]*(?:%[^\n]*)?\n", re.M)


def uniform_columns(block: str, dialect: Dialect) -> tuple[list[str], list[list[str]], bool] | None:
    """Predicate names and argument columns when every line of `block` is a
    plain fact of one arity (the usual shape of big fact files), else None;
    the flag says whether the argument tokens were checked on the way.

    The block is split whole, by string methods where it is written tightly
    (`p(a,b).` per line), else by one regular expression with a group per
    argument; either way no Python code runs per line.
    """
    if "%" in block or "\n\n" in block or block.startswith("\n"):
        block = _LAYOUT_LINES.sub("", block)
    if "%" in block or "/*" in block or ":-" in block:
        return None
    first = block[: block.find("\n") + 1 or len(block)]
    paren = first.find("(")
    if paren < 0:
        return None
    arity = first.replace(", ", ",").count(",", paren) + 1
    if arity > _MAX_UNIFORM:
        return None
    if dialect.name == "prolog" and "'" not in block and '"' not in block:
        shape = _split_tight(block, arity)
        if shape is not None:
            return (*shape, False)
    found = _uniform_line(dialect.name, arity).findall(block)
    if len(found) != block.count("\n") + (not block.endswith("\n")):
        return None
    columns = [list(map(itemgetter(j), found)) for j in range(1, arity + 1)]
    return list(map(itemgetter(0), found)), columns, True


_BARE_NAME = re.compile(_BARE)


def _split_tight(block: str, arity: int) -> tuple[list[str], list[list[str]]] | None:
    """Columns of a block of `p(a,b).` lines (a space after commas allowed).

    The block is cut at every '(' ',' and ').' line end, then rebuilt from
    the pieces with the separators it must have; only an exact match is
    taken, so a piece is an argument exactly when the grammar reads it as one.
    Argument tokens are checked by `column_values`.
    """
    if not block.endswith("\n"):
        block += "\n"
    if ", " in block:
        block = block.replace(", ", ",")
    pieces = block.replace("(", ",").replace(").\n", ",").split(",")
    width = arity + 1
    if pieces[-1] != "" or (len(pieces) - 1) % width:
        return None
    names = pieces[0:-1:width]
    columns = [pieces[j:-1:width] for j in range(1, width)]
    streams: list = [names]
    for j, column in enumerate(columns):
        streams += [repeat("(" if j == 0 else ","), column]
    streams.append(repeat(").\n"))
    if "".join(chain.from_iterable(zip(*streams, strict=False))) != block:
        return None
    if not all(_BARE_NAME.fullmatch(name) for name in dict.fromkeys(names)):
        return None
    return names, columns


def column_values(tokens: list[str], dialect: Dialect, checked: bool) -> list | np.ndarray:
    """Values of a column of argument tokens: a list, or an int64 array for integers.

    Whole-column string tests settle the usual cases (all bare atoms, all
    integers) without a loop; anything else is checked and decoded once per
    distinct token (`checked`: the tokens are known to be constants already).
    A token the grammar would not read raises FastPathMiss.
    """
    body = "".join(tokens)
    if "" in tokens or not body.isascii():
        raise FastPathMiss("empty or non-ASCII argument")
    firsts = "".join(map(itemgetter(0), tokens))
    if (
        dialect.name == "prolog"
        and firsts.isalpha()
        and firsts.islower()
        and body.replace("_", "").isalnum()
    ):
        return tokens
    if body.replace("-", "").isdigit():
        try:
            return np.array(tokens).astype(np.int64)
        except (ValueError, OverflowError):
            pass
    full = dialect.arg.fullmatch
    try:
        values = {t: token_value(t) for t in dict.fromkeys(tokens) if checked or full(t)}
    except ValueError as err:
        raise FastPathMiss(str(err)) from err
    try:
        return list(map(values.__getitem__, tokens))
    except KeyError as err:
        raise FastPathMiss(f"{err.args[0]!r} is not a constant") from err


def intern_column(facts: FactBase, values: list | np.ndarray) -> np.ndarray:
    """Symbol ids of `values`."""
    if isinstance(values, np.ndarray):
        return facts.symbols.intern_array(values)
    return facts.symbols.intern_many(values)


def _split(args: str, arg: re.Pattern) -> list[str]:
    if "'" in args or '"' in args:
        return arg.findall(args)
    if " " in args or "\t" in args:
        args = args.replace(" ", "").replace("\t", "")
    return args.split(",")


def _pred(token: str) -> str:
    return unquote(token) if token[0] == "'" else token


def _lines(block: str, dialect: Dialect) -> list[tuple[str, list[str]]]:
    """(predicate, argument tokens) of each fact in a block of clean lines."""
    arg = dialect.arg
    try:
        return [
            (_pred(pred), _split(args, arg) if args else [])
            for pred, args in dialect.fact.findall(block)
        ]
    except ValueError as err:
        raise FastPathMiss(str(err)) from err


def load_block(block: str, dialect: Dialect, facts: FactBase, *, uniform: bool) -> bool:
    """Add the facts of a block of clean lines to `facts`.

    With `uniform`, only a block of plain facts of one arity is taken (False
    is returned for any other block); without, any clean lines are.
    """
    # Tight integer lines (any run of them, also the clean lines before a block's rules).
    tight = tight_runs(block) if dialect.name == "prolog" else None
    if tight is not None:
        for name, numbers in tight:
            facts.add_rows((name, numbers.shape[1]), facts.symbols.intern_array(numbers))
        return True
    if uniform:
        shape = uniform_columns(block, dialect)
        if shape is None:
            return False
        preds, columns, checked = shape
        rows = np.column_stack(
            [intern_column(facts, column_values(c, dialect, checked)) for c in columns]
        )
        names = dict.fromkeys(preds)
        if len(names) == 1:
            facts.add_rows((preds[0], len(columns)), rows)
        else:
            pred_of_row = np.array(preds)
            for name in names:
                facts.add_rows((name, len(columns)), rows[pred_of_row == name])
        return True
    groups: dict[tuple[str, int], list[str]] = defaultdict(list)
    for pred, tokens in _lines(block, dialect):
        groups[(pred, len(tokens))].extend(tokens)
    for (name, arity), tokens in groups.items():
        if arity == 0:
            facts.add_rows((name, 0), np.empty((1, 0), dtype=np.int64))
        else:
            ids = intern_column(facts, column_values(tokens, dialect, True))
            facts.add_rows((name, arity), ids.reshape(-1, arity))
    return True


def block_clauses(block: str, dialect: Dialect, *, uniform: bool) -> list[Clause] | None:
    """The facts of a block of clean lines as Clause objects, in file order.

    `uniform` as for `load_block`; None when a block is not uniform.
    """
    if uniform:
        shape = uniform_columns(block, dialect)
        if shape is None:
            return None
        preds, columns, checked = shape
    else:
        checked = True
        lines = _lines(block, dialect)
        preds = [pred for pred, _ in lines]
        columns = [[t for _, tokens in lines for t in tokens]]
    consts: dict[str, Const] = {}
    args: list[list[Const]] = []
    for column in columns:
        values = column_values(column, dialect, checked) if column else []
        if isinstance(values, np.ndarray):
            values = values.tolist()
        try:
            args.append(
                [
                    consts.get(t) or consts.setdefault(t, Const(v))
                    for t, v in zip(column, values, strict=True)
                ]
            )
        except ValueError as err:
            raise FastPathMiss(str(err)) from err
    if uniform:
        rows = zip(*args, strict=True) if args else ((),) * len(preds)
        return [Clause(Atom(p, row)) for p, row in zip(preds, rows, strict=True)]
    flat, out, at = args[0], [], 0
    for pred, tokens in lines:
        out.append(Clause(Atom(pred, tuple(flat[at : at + len(tokens)]))))
        at += len(tokens)
    return out
