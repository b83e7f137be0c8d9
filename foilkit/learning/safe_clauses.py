"""Learned clauses as programs that run: a type literal for each unbound head variable.

FOIL judges a clause on example tuples whose head variables are all given, so
`childless(A) :- \\+ parent(A,_).` is a fine clause to it; but a Datalog
engine (or Prolog, asked for every childless A) needs some positive literal
to bind A: the clause is unsafe. `bind_head_variables` puts one first: the
literal on a background relation with A at a position of A's type, its other
arguments fresh, that holds for every example the clause covers (so the
clause covers the same training examples), a unary relation when there is
one (`person(A)`). A head variable no such literal binds is left as it is.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..facts.bindings import Lit, body_covers
from .problem import Problem


def unbound_head_variables(body: Sequence[Lit], head_width: int, start: int) -> list[int]:
    """Head variables (from `start`, after a hidden example argument) that no positive
    relational literal, nor `=` with a bound side, binds."""
    bound: set[int] = set(range(start))
    for lit in body:
        if not lit.is_comparison and not lit.negated:
            bound.update(lit.args)
    # `X = c` binds X, `X = Y` passes a binding on, in any order of the body.
    equalities = [lit for lit in body if lit.pred == "=" and not lit.negated]
    changed = True
    while changed:
        changed = False
        for lit in equalities:
            if (lit.const is not None or any(a in bound for a in lit.args)) \
                    and not bound.issuperset(lit.args):
                bound.update(lit.args)
                changed = True
    return [v for v in range(start, head_width) if v not in bound]


def bind_head_variables(problem: Problem, body: list[Lit], tuples: np.ndarray) -> list[Lit]:
    """`body` with a binding literal put first for each unbound head variable (see the
    module docstring); `tuples` are the training examples the coverage is kept on."""
    width = len(problem.head_types)
    start = 1 if problem.hidden else 0
    missing = unbound_head_variables(body, width, start)
    if not missing:
        return body
    covered = body_covers(problem.store, tuples, body)
    for var in missing:
        binder = _binder(problem, body, var, tuples, covered)
        if binder is not None:
            body = _prepend(binder, body, width)
    return body


def _binder(problem: Problem, body: list[Lit], var: int, tuples, covered) -> Lit | None:
    width = len(problem.head_types)
    options = []
    for sig in problem.signatures:
        if sig.key == problem.target:
            continue
        first = 1 if sig.hidden else 0
        for pos in range(first, sig.arity):
            if sig.types[pos] != problem.head_types[var]:
                continue
            args, fresh = [], width
            for p in range(sig.arity):
                if p == pos:
                    args.append(var)
                elif sig.hidden and p == 0:
                    args.append(0)
                else:
                    args.append(fresh)
                    fresh += 1
            options.append((sig.arity - first, sig.name, pos, Lit(sig.name, tuple(args))))
    for _, _, _, lit in sorted(options, key=lambda o: o[:3]):
        trial = _prepend(lit, body, width)
        if np.array_equal(body_covers(problem.store, tuples, trial), covered):
            return lit
    return None


def _prepend(lit: Lit, body: list[Lit], width: int) -> list[Lit]:
    """`lit` (its new variables numbered from `width`) first, later variables shifted."""
    shift = lit.new_vars(width)
    return [lit] + [
        Lit(other.pred, tuple(a + shift if a >= width else a for a in other.args),
            other.negated, other.const)
        for other in body
    ]
