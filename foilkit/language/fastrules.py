"""The fast path for plain rules: a tiny tokenizer and parser, no grammar.

Why it exists: importing lark and loading its grammar costs ~0.07 s of CPU
per process (lark's own import pulls in the `regex` module), which is more
than evaluating many small Datalog programs takes; a script that states a
few rules as text paid it every time. Most rules people write are *plain*:

    head(X, a) :- p(X, Y), \\+ q(Y), not r(Y, 3), X \\= Y, Y >= -2.

that is, atoms whose arguments are variables, bare atoms or numbers, negated
atoms (`\\+` or `not`), and comparisons between such arguments. `plain_clause`
reads exactly that subset (Prolog dialect) and returns None for anything else
-- comments, quotes, compound terms, arithmetic, parentheses around goals,
directives, errors -- which the lark grammar (foilkit/grammar.lark) then
reads as before. Where it answers, it builds the same objects the grammar
builds; the tests compare the two on generated text.

    >>> str(plain_clause("p(X) :- e(X, Y), \\\\+ q(Y), X \\\\= Y."))
    'p(X) :- e(X,Y), \\\\+ q(Y), X \\\\= Y.'
    >>> plain_clause("p(X) :- X is 1 + 2.") is None
    True
"""

from __future__ import annotations

import re

from .fastfacts import number_value
from .terms import Atom, Clause, Const, Literal, Term, Var

# The grammar's terminals for this subset (grammar.lark); longer operators first.
_TOKEN = re.compile(
    r"""(?P<var>[A-Z_][a-zA-Z0-9_]*)
      | (?P<atom>[a-z][a-zA-Z0-9_]*)
      | (?P<number>-?[0-9]+(?:\.[0-9]+)?(?:[eE][-+]?[0-9]+)?)
      | (?P<op>\\=|=<|>=|=|<|>)
      | (?P<punct>:-|\\\+|[(),.])""",
    re.X,
)
_LAYOUT = re.compile(r"[ \t\r\n\f\v]*")


class _Miss(Exception):
    """Outside the plain subset: the grammar decides."""


def _tokens(text: str) -> list[tuple[str, str]]:
    out, pos, end = [], 0, len(text)
    while True:
        pos = _LAYOUT.match(text, pos).end()
        if pos == end:
            return out
        m = _TOKEN.match(text, pos)
        if m is None:
            raise _Miss
        kind = m.lastgroup
        out.append((kind, m.group(kind)))
        pos = m.end()


class _Parser:
    def __init__(self, tokens: list[tuple[str, str]]) -> None:
        self.tokens = tokens
        self.i = 0

    def peek(self) -> tuple[str, str]:
        return self.tokens[self.i] if self.i < len(self.tokens) else ("", "")

    def take(self, value: str) -> bool:
        if self.peek()[1] == value and self.peek()[0] in ("punct", "op"):
            self.i += 1
            return True
        return False

    def expect(self, value: str) -> None:
        if not self.take(value):
            raise _Miss

    def name(self) -> str:
        kind, value = self.peek()
        # `not` is the negation keyword to the grammar's lexer; leave it to the grammar.
        if kind != "atom" or value == "not":
            raise _Miss
        self.i += 1
        return value

    def arg(self) -> Term:
        kind, value = self.peek()
        self.i += 1
        if kind == "var":
            return Var(value)
        if kind == "atom" and value != "not":
            return Const(value)
        if kind == "number":
            try:
                return Const(number_value(value))
            except ValueError:
                raise _Miss from None
        raise _Miss

    def atom(self) -> Atom:
        name = self.name()
        if not self.take("("):
            return Atom(name)
        if self.take(")"):
            return Atom(name)
        args = [self.arg()]
        while self.take(","):
            args.append(self.arg())
        self.expect(")")
        return Atom(name, tuple(args))

    def literal(self) -> Literal:
        kind, value = self.peek()
        if (kind, value) in (("punct", "\\+"), ("atom", "not")):
            self.i += 1
            return Literal(self.atom(), negated=True)
        following = self.tokens[self.i + 1][0] if self.i + 1 < len(self.tokens) else ""
        if kind == "atom" and following != "op":
            return Literal(self.atom())
        left = self.arg()
        op_kind, op = self.peek()
        if op_kind != "op":
            raise _Miss
        self.i += 1
        return Literal(Atom(op, (left, self.arg())))

    def clause(self) -> Clause:
        head = self.atom()
        body: list[Literal] = []
        if self.take(":-"):
            body.append(self.literal())
            while self.take(","):
                body.append(self.literal())
        self.expect(".")
        if self.i != len(self.tokens):
            raise _Miss
        return Clause(head, tuple(body))


def plain_clause(text: str) -> Clause | None:
    """The clause `text` holds if it is one plain clause (see the module docstring), else None."""
    try:
        return _Parser(_tokens(text)).clause()
    except _Miss:
        return None


def plain_atom(text: str) -> Atom | None:
    """The atom or comparison `text` holds if it is plain, else None: a query such as
    `foilkit datalog --query 'path(a,X)'` is read without loading the grammar.

        >>> str(plain_atom("path(a, X)")), str(plain_atom("X >= -2"))
        ('path(a,X)', 'X >= -2')
        >>> plain_atom("\\\\+ p(X)") is None
        True
    """
    try:
        parser = _Parser(_tokens(text))
        if parser.peek() in (("punct", "\\+"), ("atom", "not")):
            return None
        atom = parser.literal().atom
    except _Miss:
        return None
    return atom if parser.i == len(parser.tokens) else None
