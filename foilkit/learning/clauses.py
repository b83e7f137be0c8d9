"""Learned clauses over variable indices (the learner's `Lit` plans) as printable
`Clause`s, with FOIL 6's variable names."""

from __future__ import annotations

from collections.abc import Sequence

from ..facts.bindings import Lit
from ..language.terms import Atom, Clause, Literal, Var, value_term


def var_name(i: int) -> str:
    """A, B, ..., Z, A1, B1, ...: FOIL 6's variable names."""
    letter = chr(ord("A") + i % 26)
    return letter if i < 26 else f"{letter}{i // 26}"


def clause_from_lits(target: str, arity: int, hidden: bool, body: Sequence[Lit]) -> Clause:
    """A learned clause over variable indices as a printable `Clause`.

    Variables are named A, B, C... in order of appearance; the hidden
    example argument (index 0 when `hidden`) is never shown.
    """
    names: dict[int, Var] = {}

    def term(i: int) -> Var:
        if i not in names:
            names[i] = Var(var_name(len(names)))
        return names[i]

    skip = 1 if hidden else 0
    head = Atom(target, tuple(term(i) for i in range(skip, skip + arity)))
    literals = []
    width = skip + arity
    for lit in body:
        if lit.is_comparison:
            right = value_term(lit.const) if lit.const is not None else term(lit.args[1])
            atom = Atom(lit.pred, (term(lit.args[0]), right))
        else:
            # A negated literal's new variables are anonymous: `\+ parent(A,_)`.
            atom = Atom(lit.pred, tuple(
                _ANONYMOUS if lit.negated and i >= width else term(i) for i in lit.args[skip:]
            ))
        literals.append(Literal(atom, lit.negated))
        width += lit.new_vars(width)
    return Clause(head, tuple(literals))


_ANONYMOUS = Var("_")
