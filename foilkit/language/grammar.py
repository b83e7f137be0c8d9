"""The lark grammar (foilkit/grammar.lark) and the objects it builds.

`build_parser()` gives the LALR parser whose inline transformer turns every
rule into one value object of foilkit.language.terms while it parses; foilkit/language/parser.py
does the reading around it (splitting files, the fast path, error wording).
lark itself is imported on first use, so a file of plain facts is read
without it.
"""

from __future__ import annotations

from functools import cache
from importlib.resources import files
from typing import TYPE_CHECKING

from .fastfacts import EscapeError, number_value, unquote
from .terms import Atom, Clause, Compound, Const, Directive, ListTerm, Literal, Var

if TYPE_CHECKING:
    from lark import Lark, Token

# The start rule of each kind of object, per dialect.
STARTS = {
    "prolog": {"item": "item", "clause": "clause", "atom": "goal", "term": "expr"},
    "souffle": {"item": "s_item", "clause": "s_item", "atom": "s_goal", "term": "s_expr"},
}
_SOUFFLE_COMPARE = {"<=": "=<", "!=": "\\="}


class _Ident:
    """A Soufflé identifier in argument position, before it is named as a variable."""

    __slots__ = ("name",)

    def __init__(self, name: str) -> None:
        self.name = name


class NotAGoal(Exception):
    """A term in goal position that names no predicate (a variable, number, list...)."""

    def __init__(self, term: object) -> None:
        super().__init__(term)
        self.term = term


class BadToken(Exception):
    """A token the lexer accepted whose value is wrong (escape, number range)."""

    def __init__(self, message: str, token: Token, offset: int = 0) -> None:
        super().__init__(message)
        self.message = message
        self.token = token
        self.offset = offset


def _literal(x: Atom | Literal) -> Literal:
    return x if isinstance(x, Literal) else Literal(x)


def _name(token: Token) -> str:
    if token.type != "QUOTED":
        if token[0].isupper():
            raise BadToken(
                f"{token!r} starts with an uppercase letter: quote it ('{token}') to make it "
                "an atom; a variable starts with A-Z or _",
                token,
            )
        return str(token)
    try:
        return unquote(token)
    except EscapeError as err:
        raise BadToken(str(err), token, err.offset) from err


class _Build:
    """One small method per grammar rule, each building one object.

    lark calls these while it parses (LALR with an inline transformer), so no
    parse tree is built.
    """

    # clauses
    def item(self, children):
        return children[0]

    def fact(self, children):
        return Clause(children[0])

    def rule(self, children):
        return Clause(children[0], children[1])

    def directive(self, children):
        return Directive(children[0])

    def body(self, children):
        return tuple(map(_literal, children))

    s_body = body

    def negated(self, children):
        return Literal(children[0], negated=True)

    # goals and atoms
    def comparison(self, children):
        left, op, right = children
        return Atom(str(op), (left, right))

    def s_comparison(self, children):
        left, op, right = children
        return Atom(_SOUFFLE_COMPARE.get(str(op), str(op)), (left, right))

    def term_goal(self, children):
        term = children[0]
        if isinstance(term, Const) and isinstance(term.value, str):
            return Atom(term.value)
        if isinstance(term, Compound) and term.functor:
            return Atom(term.functor, term.args)
        raise NotAGoal(term)

    def atom0(self, children):
        return Atom(children[0])

    def atom(self, children):
        return Atom(children[0], children[1])

    def s_atom(self, children):
        return Atom(str(children[0]), children[1] if len(children) > 1 else ())

    def args(self, children):
        return tuple(children)

    s_args = args

    # terms
    def arith(self, children):
        left, op, right = children
        return Compound(str(op), (left, right))

    def var(self, children):
        return Var(str(children[0]))

    def s_ident(self, children):
        return _Ident(str(children[0]))

    def constant(self, children):
        return Const(children[0])

    def number(self, children):
        token = children[0]
        try:
            return Const(number_value(token))
        except ValueError as err:
            raise BadToken(str(err), token) from err

    def string(self, children):
        token = children[0]
        try:
            return Const(unquote(token))
        except EscapeError as err:
            raise BadToken(str(err), token, err.offset) from err

    def compound(self, children):
        return Compound(children[0], children[1] if len(children) > 1 else ())

    def tuple(self, children):
        return Compound("", tuple(children))

    def list(self, children):
        return ListTerm(children[0] if children else ())

    def list_tail(self, children):
        return ListTerm(children[0], children[1])

    def name(self, children):
        return _name(children[0])


_GRAMMAR_FILE = files(__package__).joinpath("grammar.lark")


def _lark(**options) -> Lark:
    """The grammar as one LALR parser with every start rule of both dialects."""
    from lark import Lark

    starts = sorted({s for d in STARTS.values() for s in d.values()})
    return Lark(
        _GRAMMAR_FILE.read_text(encoding="utf-8"),
        parser="lalr",
        lexer="contextual",
        cache=True,
        start=starts,
        **options,
    )


@cache
def build_parser() -> Lark:
    """The parser whose inline transformer builds the value objects."""
    return _lark(transformer=_Build())


@cache
def build_tree_parser() -> Lark:
    """The same grammar building trees with positions; used only to locate errors."""
    return _lark(propagate_positions=True)


# ------------------------------------------------- Soufflé variable names ----


def _idents(x: object, out: dict[str, None]) -> None:
    if isinstance(x, _Ident | Var):
        out.setdefault(x.name)
    elif isinstance(x, Compound):
        for a in x.args:
            _idents(a, out)
    elif isinstance(x, Atom):
        for a in x.args:
            _idents(a, out)
    elif isinstance(x, Literal):
        _idents(x.atom, out)
    elif isinstance(x, Clause):
        _idents(x.head, out)
        for lit in x.body:
            _idents(lit, out)


def _rename(names: dict[str, None]) -> dict[str, str]:
    """Variable names for Soufflé identifiers: `x` -> `X`, unless that is taken."""
    taken = {n for n in names if not n[0].islower()}
    mapping = {}
    for n in names:
        if n[0].islower():
            new = n[0].upper() + n[1:]
            while new in taken:
                new += "_"
            taken.add(new)
            mapping[n] = new
        else:
            mapping[n] = n
    return mapping


def _subst(x, mapping: dict[str, str]):
    if isinstance(x, _Ident):
        return Var(mapping[x.name])
    if isinstance(x, Compound):
        return Compound(x.functor, tuple(_subst(a, mapping) for a in x.args))
    if isinstance(x, Atom):
        return Atom(x.pred, tuple(_subst(a, mapping) for a in x.args))
    if isinstance(x, Literal):
        return Literal(_subst(x.atom, mapping), x.negated)
    if isinstance(x, Clause):
        return Clause(_subst(x.head, mapping), tuple(_subst(lit, mapping) for lit in x.body))
    return x


def name_variables(x):
    """`x` with every Soufflé identifier replaced by a variable."""
    names: dict[str, None] = {}
    _idents(x, names)
    return _subst(x, _rename(names)) if names else x
