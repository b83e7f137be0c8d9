"""The logic language as frozen value objects.

Every object prints as Prolog text that `foilkit.parse_*` reads back to an
equal object::

    >>> from foilkit.language.terms import Atom, Clause, Literal, Var, Const
    >>> X, Y = Var("X"), Var("Y")
    >>> body = (Literal(Atom("q", (X, Y))), Literal(Atom("r", (Y,)), negated=True))
    >>> print(Clause(Atom("p", (X,)), body))
    p(X) :- q(X,Y), \\+ r(Y).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

# The grammar's ATOM and VAR (grammar.lark): any letters after a lowercase start.
_BARE_ATOM = re.compile(r"[^\W\d_A-Z]\w*\Z")
_VAR_NAME = re.compile(r"[A-Z_]\w*\Z")

COMPARISONS = frozenset({"=", "\\=", "<", "=<", ">", ">="})


def quote_atom(name: str) -> str:
    """`name` as a Prolog atom: bare when it can be, otherwise single-quoted.

    `not` is quoted because, bare, it reads as negation at the start of a goal.
    """
    if _BARE_ATOM.match(name) and not name[0].isupper() and name != "not":
        return name
    escaped = (
        name.replace("\\", "\\\\")
        .replace("'", "\\'")
        .replace("\n", "\\n")
        .replace("\t", "\\t")
        .replace("\r", "\\r")
    )
    return f"'{escaped}'"


def format_number(value: int | float) -> str:
    """Prolog text for a number; floats always carry a '.' or an exponent."""
    if isinstance(value, bool):
        raise TypeError("booleans are not Prolog numbers")
    if isinstance(value, int):
        return str(value)
    if not math.isfinite(value):
        raise ValueError(f"{value!r} has no Prolog text")
    text = repr(value)
    if "e" in text and "." not in text.split("e")[0]:
        mantissa, exponent = text.split("e")
        text = f"{mantissa}.0e{exponent}"
    return text


@dataclass(frozen=True, slots=True)
class Var:
    """A logic variable; `_` is anonymous (every occurrence is distinct)."""

    name: str

    def __post_init__(self) -> None:
        if not _VAR_NAME.match(self.name):
            raise ValueError(f"{self.name!r} is not a variable name")

    def __str__(self) -> str:
        return self.name


@dataclass(frozen=True, slots=True, eq=False)
class Const:
    """A constant: an atom (str), an integer or a float.

    As in Prolog, `1` and `1.0` are different terms: `Const(1) != Const(1.0)`.
    """

    value: str | int | float

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Const):
            return NotImplemented
        return type(self.value) is type(other.value) and self.value == other.value

    def __hash__(self) -> int:
        return hash((type(self.value), self.value))

    def __post_init__(self) -> None:
        if isinstance(self.value, bool) or not isinstance(self.value, str | int | float):
            raise TypeError(f"a constant is a str, int or float, not {self.value!r}")
        if isinstance(self.value, float) and not math.isfinite(self.value):
            raise ValueError(f"{self.value!r} is not a finite number")

    @property
    def is_number(self) -> bool:
        return not isinstance(self.value, str)

    def __str__(self) -> str:
        if isinstance(self.value, str):
            return quote_atom(self.value)
        return format_number(self.value)


@dataclass(frozen=True, slots=True)
class Compound:
    """A compound term `f(a,b)`; functor "" is a tuple `(a,b)` or `(a,)`."""

    functor: str
    args: tuple[Term, ...]

    def __str__(self) -> str:
        inner = ",".join(map(str, self.args))
        if self.functor == "":
            return f"({inner},)" if len(self.args) == 1 else f"({inner})"
        return f"{quote_atom(self.functor)}({inner})"


@dataclass(frozen=True, slots=True)
class ListTerm:
    """A Prolog list `[a,b]` or `[H|T]`; parsed, but not evaluated."""

    items: tuple[Term, ...]
    tail: Term | None = None

    def __str__(self) -> str:
        inner = ",".join(map(str, self.items))
        if self.tail is not None:
            return f"[{inner}|{self.tail}]"
        return f"[{inner}]"


Term = Var | Const | Compound | ListTerm


def term_vars(term: Term) -> tuple[Var, ...]:
    """Variables of a term in order of first occurrence."""
    if isinstance(term, Var):
        return (term,)
    if isinstance(term, Const):
        return ()
    parts = term.args if isinstance(term, Compound) else term.items + (
        (term.tail,) if term.tail is not None else ()
    )
    seen: dict[Var, None] = {}
    for part in parts:
        for v in term_vars(part):
            seen.setdefault(v)
    return tuple(seen)


@dataclass(frozen=True, slots=True)
class Atom:
    """`pred(args...)`; comparison predicates (`=`, `<`, ...) print infix."""

    pred: str
    args: tuple[Term, ...] = ()

    def __post_init__(self) -> None:
        if not isinstance(self.args, tuple):
            object.__setattr__(self, "args", tuple(self.args))
        if self.pred in COMPARISONS and len(self.args) != 2:
            raise ValueError(f"comparison {self.pred!r} takes two arguments")

    @property
    def arity(self) -> int:
        return len(self.args)

    @property
    def key(self) -> tuple[str, int]:
        """The predicate indicator as a `(name, arity)` pair."""
        return (self.pred, len(self.args))

    @property
    def is_comparison(self) -> bool:
        return self.pred in COMPARISONS

    @property
    def is_ground(self) -> bool:
        return not self.vars

    @property
    def vars(self) -> tuple[Var, ...]:
        seen: dict[Var, None] = {}
        for arg in self.args:
            for v in term_vars(arg):
                seen.setdefault(v)
        return tuple(seen)

    def __str__(self) -> str:
        if self.is_comparison:
            left, right = self.args
            return f"{left} {self.pred} {right}"
        if not self.args:
            return quote_atom(self.pred)
        return f"{quote_atom(self.pred)}({','.join(map(str, self.args))})"


@dataclass(frozen=True, slots=True)
class Literal:
    """An atom in a clause body, possibly negated (`\\+ p(X)`)."""

    atom: Atom
    negated: bool = False

    @property
    def vars(self) -> tuple[Var, ...]:
        return self.atom.vars

    def __str__(self) -> str:
        if not self.negated:
            return str(self.atom)
        if self.atom.is_comparison:
            return f"\\+ ({self.atom})"
        return f"\\+ {self.atom}"


@dataclass(frozen=True, slots=True)
class Clause:
    """`head :- body.`; a fact when the body is empty."""

    head: Atom
    body: tuple[Literal, ...] = ()

    def __post_init__(self) -> None:
        if not isinstance(self.body, tuple):
            object.__setattr__(self, "body", tuple(self.body))

    @property
    def is_fact(self) -> bool:
        return not self.body

    @property
    def vars(self) -> tuple[Var, ...]:
        seen: dict[Var, None] = {}
        for v in self.head.vars:
            seen.setdefault(v)
        for lit in self.body:
            for v in lit.vars:
                seen.setdefault(v)
        return tuple(seen)

    def __str__(self) -> str:
        if not self.body:
            return f"{self.head}."
        return f"{self.head} :- {', '.join(map(str, self.body))}."


@dataclass(frozen=True, slots=True)
class Directive:
    """`:- goal.`: kept as read, never executed by the language layer."""

    body: tuple[Literal, ...]
    text: str | None = None  # the goal verbatim when it is not in the clause language

    def __str__(self) -> str:
        if self.text is not None:
            return f":- {self.text}."
        return f":- {', '.join(map(str, self.body))}."


@dataclass(frozen=True, slots=True)
class Program:
    """A sequence of clauses and directives, in file order."""

    items: tuple[Clause | Directive, ...] = ()

    def __post_init__(self) -> None:
        if not isinstance(self.items, tuple):
            object.__setattr__(self, "items", tuple(self.items))

    @property
    def clauses(self) -> tuple[Clause, ...]:
        return tuple(c for c in self.items if isinstance(c, Clause))

    @property
    def facts(self) -> tuple[Clause, ...]:
        return tuple(c for c in self.clauses if c.is_fact)

    @property
    def rules(self) -> tuple[Clause, ...]:
        return tuple(c for c in self.clauses if not c.is_fact)

    @property
    def directives(self) -> tuple[Directive, ...]:
        return tuple(c for c in self.items if isinstance(c, Directive))

    def __iter__(self):
        return iter(self.items)

    def __len__(self) -> int:
        return len(self.items)

    def __str__(self) -> str:
        return "".join(f"{item}\n" for item in self.items)


# A value is what a symbol table interns: an atom (str), a number, or a ground
# list or compound term kept as its frozen term object.
Value = str | int | float | Compound | ListTerm


def ground_value(term: Term) -> Value | None:
    """The value of a ground term (lists with a list tail flattened), None if not ground.

        >>> ground_value(ListTerm((Const(1),), ListTerm((Const(2),))))
        ListTerm(items=(Const(value=1), Const(value=2)), tail=None)
    """
    if isinstance(term, Const):
        return term.value
    if isinstance(term, Var):
        return None
    parts = [ground_value(a) for a in (term.args if isinstance(term, Compound) else term.items)]
    if any(p is None for p in parts):
        return None
    if isinstance(term, Compound):
        return Compound(term.functor, tuple(map(value_term, parts)))
    items = tuple(map(value_term, parts))
    tail = term.tail
    if tail is not None:
        rest = ground_value(tail)
        if rest is None:
            return None
        if isinstance(rest, ListTerm):
            return ListTerm(items + rest.items, rest.tail)
        return ListTerm(items, value_term(rest))
    return ListTerm(items)


def value_term(value: Value) -> Term:
    """The term of a value: a `Const` for atoms and numbers, the term itself otherwise."""
    if isinstance(value, Compound | ListTerm):
        return value
    return Const(value)
