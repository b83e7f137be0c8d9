"""Syntax errors in plain words: what the grammar expected, where, and which Prolog
construct outside foilkit's clause language stopped it.

The reader (foilkit/language/parser.py) hands lark's exceptions here; each becomes a
ParseError with the file, line, column and source line of the error.
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING

from ..errors import ParseError
from .grammar import build_tree_parser

if TYPE_CHECKING:
    from lark import Token
    from lark.exceptions import UnexpectedInput


_WORDS = {
    "_END": "'.'",
    "_IF": "':-'",
    "_NEG": "'\\+'",
    "_NOT": "'not'",
    "_BANG": "'!'",
    "COMMA": "','",
    "LPAR": "'('",
    "RPAR": "')'",
    "LSQB": "'['",
    "RSQB": "']'",
    "VBAR": "'|'",
    "VAR": "a variable",
    "ATOM": "an atom",
    "QUOTED": "a quoted atom",
    "NUMBER": "a number",
    "STRING": "a string",
    "IDENT": "an identifier",
    "COMPARE": "a comparison",
    "S_COMPARE": "a comparison",
    "ADD_OP": "an operator",
    "MUL_OP": "an operator",
    "$END": "the end of the text",
}
_TERM_START = {"VAR", "ATOM", "QUOTED", "NUMBER", "STRING", "LPAR", "LSQB"}
_S_TERM_START = {"IDENT", "NUMBER", "STRING", "LPAR"}
_OPERATORS = {"ADD_OP", "MUL_OP", "COMPARE", "S_COMPARE"}
_CONTEXT = [
    ({"RPAR", "COMMA"}, "after argument"),
    ({"RSQB", "COMMA", "VBAR"}, "after list element"),
    ({"RSQB"}, "after list tail"),
    ({"COMMA", "_END"}, "after goal"),
    ({"_END", "_IF"}, "after clause head"),
]
# Closing brackets first, then separators, then everything else.
_ORDER = {n: i for i, n in enumerate(["RPAR", "RSQB", "COMMA", "VBAR", "_END", "_IF", "$END"])}
_ORDER.update({n: len(_ORDER) for n in _WORDS if n not in _ORDER})
_BAD_NUMBER = re.compile(r"-?[0-9]+(?:\.[0-9]+){2,}[0-9.eE+-]*")


# Prolog that is outside the clause language, recognised where an error stops:
# (pattern, how far before the error it may start, message).
_UNSUPPORTED = [
    (re.compile(r";"), 0, "disjunction ';' is not supported: write one clause per case"),
    (re.compile(r"!"), 0, "the cut '!' is not supported"),
    (re.compile(r"is\b"), 0, "'is' (arithmetic evaluation) is not supported"),
    (re.compile(r"->"), 1, "if-then-else '->' is not supported"),
    (
        re.compile(r"\\?==|=:=|=\\=|@[<>=]"),
        2,
        "this comparison is not supported: use =, \\=, <, =<, > or >=",
    ),
    (re.compile(r"0'"), 1, "character codes (0'c) are not supported"),
    (re.compile(r"0[xob][0-9a-fA-F]"), 1, "numbers in base 16, 8 or 2 are not supported"),
    (
        re.compile(r"[(,\[|]\s*(?P<at>[+\-#])\s*[a-z]"),
        3,
        "prefix operators (+type, -type, #type) are not supported",
    ),
]


def _unsupported(chunk: str, at: int, dialect: str) -> tuple[str, int] | None:
    """A message and offset when the error stops at Prolog outside the language."""
    for pattern, back, message in _UNSUPPORTED:
        if dialect == "souffle" and message.startswith("the cut"):
            continue
        for start in range(max(at - back, 0), at + 1):
            m = pattern.match(chunk, start)
            if m and m.end() > at:
                return message, m.start("at") if "at" in pattern.groupindex else start
    return None


def _expected_words(names: set[str]) -> tuple[list[str], str]:
    """Plain words for a set of terminal names, and the context they suggest."""
    names = set(names)
    words = []
    if _TERM_START <= names:
        names -= _TERM_START
        words.append("a goal" if "_NEG" in names else "a term")
        names -= {"_NEG", "_NOT"}
    elif _S_TERM_START <= names:
        names -= _S_TERM_START
        words.append("a goal" if "_BANG" in names else "a term")
        names -= {"_BANG", "_NOT"}
    elif {"ATOM", "QUOTED"} <= names:
        names -= {"ATOM", "QUOTED"}
        words.append("a predicate name")
    if names - _OPERATORS:
        names -= _OPERATORS
    if names - {"LPAR"}:
        names.discard("LPAR")
    context = next((phrase for group, phrase in _CONTEXT if names == group), "")
    words += [_WORDS.get(n, n) for n in sorted(names, key=_ORDER.get)]
    return words, context


def _join(words: list[str]) -> str:
    if len(words) <= 2:
        return " or ".join(words)
    return ", ".join(words[:-1]) + " or " + words[-1]


def _describe(token: Token) -> str:
    if token.type == "$END":
        return "the end of the text"
    text = str(token)
    return f"'{text}'" if len(text) <= 20 else f"'{text[:17]}...'"


class Source:
    """A text with a file name: turns offsets into line, column and the source line."""

    def __init__(self, text: str, filename: str | None, first_line: int = 1) -> None:
        self.text = text
        self.filename = filename
        self.first_line = first_line

    def position(self, offset: int) -> tuple[int, int]:
        line = self.text.count("\n", 0, offset) + self.first_line
        column = offset - (self.text.rfind("\n", 0, offset) + 1) + 1
        return line, column

    def error(self, message: str, offset: int, expected: tuple[str, ...] = ()) -> ParseError:
        line, column = self.position(offset)
        start = self.text.rfind("\n", 0, offset) + 1
        end = self.text.find("\n", offset)
        source_line = self.text[start : end if end >= 0 else len(self.text)].rstrip("\r")
        return ParseError(
            message,
            line=line,
            column=column,
            source_line=source_line,
            filename=self.filename,
            expected=expected,
        )


def _offset(chunk: str, line: int, column: int) -> int:
    """Offset in `chunk` of a lark (line, column) pair."""
    start = 0
    for _ in range(line - 1):
        start = chunk.index("\n", start) + 1
    return start + column - 1


def syntax_error(
    exc: UnexpectedInput, chunk: str, base: int, source: Source, dialect: str
) -> ParseError:
    """A ParseError in plain words for a lark exception raised on `chunk`."""
    from lark import Token
    from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedToken

    if isinstance(exc, UnexpectedCharacters):
        at = _offset(chunk, exc.line, exc.column)
        unsupported = _unsupported(chunk, at, dialect)
        if unsupported is not None:
            return source.error(unsupported[0], base + unsupported[1])
        char = chunk[at]
        if char == "'":
            return source.error("unterminated quoted atom (it must end on its line)", base + at)
        if char == '"':
            return source.error("unterminated string (it must end on its line)", base + at)
        words, _ = _expected_words(set(exc.allowed or ()))
        found = repr(char)
        message = f"unexpected character {found}"
        if words:
            message += f", expected {_join(words)}"
        return source.error(message, base + at, tuple(words))
    if isinstance(exc, UnexpectedEOF):
        names: set[str] = set(exc.expected or ())
        token = Token("$END", "")
        at = len(chunk.rstrip())
    else:
        assert isinstance(exc, UnexpectedToken)
        names = set(exc.accepts or exc.expected or ())
        token = exc.token
        at = (
            _offset(chunk, token.line, token.column)
            if token.type != "$END"
            else len(chunk.rstrip())
        )
    unsupported = _unsupported(chunk, at, dialect)
    if unsupported is not None:
        return source.error(unsupported[0], base + unsupported[1])
    bad = next((m for m in _BAD_NUMBER.finditer(chunk) if m.start() <= at < m.end()), None)
    if bad is not None:
        return source.error(f"{bad.group()!r} is not a number", base + bad.start())
    words, context = _expected_words(names)
    history = getattr(exc, "token_history", None) or [None]
    last = history[-1]
    if last is not None and last.type in ("_NEG", "_NOT", "_BANG") and words:
        negated = {"a term": "a goal", "an identifier": "an atom"}.get(words[0], words[0])
        words, context = [negated], f"after '{last}'"
    if "_END" in names:
        before = len(chunk[:at].rstrip())
        if token.type == "$END" or "\n" in chunk[before:at]:
            return source.error("missing '.' at the end of the clause", base + before, ("'.'",))
    message = f"expected {_join(words)}"
    if context:
        message += f" {context}"
    message += f", found {_describe(token)}"
    return source.error(message, base + at, tuple(words))


_NOT_GOALS = {
    "var": "a variable",
    "number": "a number",
    "tuple": "a tuple",
    "list": "a list",
    "list_tail": "a list",
}


def goal_error(chunk: str, start: str, base: int, source: Source, term: object) -> ParseError:
    """Locate a term that cannot be a goal by re-parsing `chunk` into a tree with positions."""
    from lark import Tree
    from lark.exceptions import UnexpectedInput

    try:
        tree = build_tree_parser().parse(chunk, start=start)
    except UnexpectedInput:
        # The positional parser wants the item's final '.', which the end of a text may lack.
        return source.error(f"{term} is not a goal; expected an atom or a comparison", base)
    for node in tree.iter_subtrees_topdown():
        child = node.children[0] if node.data == "term_goal" else None
        if isinstance(child, Tree) and child.data in _NOT_GOALS:
            return source.error(
                f"{_NOT_GOALS[child.data]} ({term}) is not a goal; "
                "expected an atom or a comparison",
                base + node.meta.start_pos,
            )
    return source.error(f"{term} is not a goal; expected an atom or a comparison", base)
