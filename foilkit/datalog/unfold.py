"""Invented predicates of a theory, unfolded into the clauses of its target.

Systems with predicate invention print theories such as

    f(A) :- inv1(A,B), even(B).
    inv1(A,B) :- head(A,B).
    inv1(A,B) :- tail(A,C), inv1(C,B).

foilkit evaluates a theory of one target; a predicate defined by other
clauses of the same theory is replaced, call by call, by the bodies of its
clauses (each renamed apart, its head unified with the call). That covers
non-recursive invented predicates called positively; a recursive or negated
one is refused with an error naming it.

    >>> from foilkit.language.parser import parse_program
    >>> clauses = parse_program("f(A) :- inv(A,b).\\ninv(X,Y) :- p(X), q(Y).").clauses
    >>> [str(c) for c in unfold(clauses, ("f", 1))]
    ['f(A) :- p(A), q(b).']
"""

from __future__ import annotations

from collections.abc import Sequence
from itertools import count

from ..errors import FoilkitError
from ..language.terms import Atom, Clause, Compound, ListTerm, Literal, Term, Var

Key = tuple[str, int]
# Clauses an unfolding may produce before it is refused as too large.
_LIMIT = 10_000


def unfold(clauses: Sequence[Clause], target: Key) -> list[Clause]:
    """The clauses of `target`, with every invented predicate's calls unfolded."""
    helpers: dict[Key, list[Clause]] = {}
    for clause in clauses:
        if clause.head.key != target:
            helpers.setdefault(clause.head.key, []).append(clause)
    own = [c for c in clauses if c.head.key == target]
    if not helpers:
        return own
    _check_not_recursive(helpers)
    fresh = count(1)
    out: list[Clause] = []
    work = [_name_anonymous(c, fresh) for c in own]
    while work:
        clause = work.pop()
        at = next((i for i, lit in enumerate(clause.body) if lit.atom.key in helpers), None)
        if at is None:
            out.append(clause)
            continue
        call = clause.body[at]
        if call.negated:
            raise FoilkitError(
                f"clause {clause}: the invented predicate {call.atom.pred}/{call.atom.arity} "
                "is negated; only positive calls of invented predicates can be unfolded"
            )
        for helper in helpers[call.atom.key]:
            helper = _rename(_name_anonymous(helper, fresh), next(fresh))
            subst = _unify_all(helper.head.args, call.atom.args, {})
            if subst is None:
                continue
            body = clause.body[:at] + helper.body + clause.body[at + 1 :]
            work.append(_substitute_clause(Clause(clause.head, body), subst))
        if len(out) + len(work) > _LIMIT:
            raise FoilkitError(f"unfolding the invented predicates gives over {_LIMIT} clauses")
    out.reverse()
    return out


def _check_not_recursive(helpers: dict[Key, list[Clause]]) -> None:
    def calls(key: Key) -> set[Key]:
        return {lit.atom.key for c in helpers[key] for lit in c.body} & set(helpers)

    for start in helpers:
        seen, stack = set(), list(calls(start))
        while stack:
            key = stack.pop()
            if key == start:
                raise FoilkitError(
                    f"the invented predicate {start[0]}/{start[1]} is recursive; foilkit "
                    "evaluates recursion of the target only"
                )
            if key not in seen:
                seen.add(key)
                stack.extend(calls(key))


def _map_terms(term: Term, fn) -> Term:
    if isinstance(term, Var):
        return fn(term)
    if isinstance(term, Compound):
        return Compound(term.functor, tuple(_map_terms(a, fn) for a in term.args))
    if isinstance(term, ListTerm):
        tail = None if term.tail is None else _map_terms(term.tail, fn)
        return ListTerm(tuple(_map_terms(a, fn) for a in term.items), tail)
    return term


def _map_clause(clause: Clause, fn) -> Clause:
    def atom(a: Atom) -> Atom:
        return Atom(a.pred, tuple(_map_terms(t, fn) for t in a.args))

    return Clause(atom(clause.head), tuple(Literal(atom(x.atom), x.negated) for x in clause.body))


def _name_anonymous(clause: Clause, fresh) -> Clause:
    """Every `_` as a variable of its own, so that unification keeps them apart."""
    return _map_clause(clause, lambda v: Var(f"_G{next(fresh)}") if v.name == "_" else v)


def _rename(clause: Clause, n: int) -> Clause:
    return _map_clause(clause, lambda v: Var(f"{v.name}_{n}"))


def _walk(term: Term, subst: dict[Var, Term]) -> Term:
    while isinstance(term, Var) and term in subst:
        term = subst[term]
    return term


def _unify(a: Term, b: Term, subst: dict[Var, Term]) -> dict[Var, Term] | None:
    a, b = _walk(a, subst), _walk(b, subst)
    if a == b:
        return subst
    if isinstance(a, Var):
        return {**subst, a: b}
    if isinstance(b, Var):
        return {**subst, b: a}
    if isinstance(a, Compound) and isinstance(b, Compound):
        if a.functor != b.functor or len(a.args) != len(b.args):
            return None
        return _unify_all(a.args, b.args, subst)
    if isinstance(a, ListTerm) and isinstance(b, ListTerm):
        if not a.items or not b.items:
            return None if (a.items or b.items) else _unify_tails(a.tail, b.tail, subst)
        subst = _unify(a.items[0], b.items[0], subst)
        if subst is None:
            return None
        return _unify(_rest(a), _rest(b), subst)
    if isinstance(a, ListTerm) and not a.items and a.tail is not None:
        return _unify(a.tail, b, subst)
    if isinstance(b, ListTerm) and not b.items and b.tail is not None:
        return _unify(a, b.tail, subst)
    return None


def _rest(term: ListTerm) -> Term:
    rest = ListTerm(term.items[1:], term.tail)
    return term.tail if not rest.items and term.tail is not None else rest


def _unify_tails(a, b, subst):
    empty = ListTerm(())
    return _unify(empty if a is None else a, empty if b is None else b, subst)


def _unify_all(xs: Sequence[Term], ys: Sequence[Term], subst) -> dict[Var, Term] | None:
    for x, y in zip(xs, ys, strict=True):
        subst = _unify(x, y, subst)
        if subst is None:
            return None
    return subst


def _substitute_clause(clause: Clause, subst: dict[Var, Term]) -> Clause:
    def resolve(v: Var) -> Term:
        term = _walk(v, subst)
        return term if isinstance(term, Var) else _map_terms(term, resolve)

    return _map_clause(clause, resolve)
