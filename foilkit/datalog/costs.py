"""The join order of a rule body, chosen by estimated sizes of the binding tables.

Every order of the positive atoms (up to `EXHAUSTIVE` of them; beyond, the
cheapest next atom, greedily) is costed by the textbook estimate of System R:
joining n bindings with an atom of `rows` rows on bound variables x1..xk gives

    n * rows / (max(V(T, x1), V(A, x1)) * ... * max(V(T, xk), V(A, xk)))

bindings, where V(A, x) is the number of distinct values of x's column in the
atom's relation and V(T, x) that of the table so far (Selinger et al.,
"Access Path Selection in a Relational Database Management System", 1979).
A constant or a variable repeated inside the atom divides by its column's
distinct count; a comparison halves the table; an equality of two variables
divides by the larger of their counts. The cost of an order is the rows it
reads and makes: the first atom's rows, then per join its probes and its
result, plus the rows of a delta it indexes (a delta's index is rebuilt every
round, a whole relation's grows with it).

    >>> from foilkit.language.parser import parse_program
    >>> from foilkit.datalog.safety import flatten
    >>> rule = flatten(parse_program("p(V,O) :- l(V,W), pt(W,P), h(P,O).").clauses[0], "")
    >>> stats = [Stats(5_000, (5_000, 4_000)), Stats(900_000, (20_000, 5_000)),
    ...          Stats(20_000, (5_000, 500), delta=True)]
    >>> order(rule, stats)
    [0, 1, 2]
"""

from __future__ import annotations

from collections.abc import Sequence

from ..language.terms import Const, Var, term_vars
from .safety import FlatRule

#: Bodies of at most this many positive atoms have every order costed (720 at 6).
EXHAUSTIVE = 6
_COMPARISON = 0.5
_NEGATION = 0.5


class Stats:
    """What the planner knows of the rows one atom reads: their number and the
    distinct values of each column; `delta` when they are a round's new rows."""

    __slots__ = ("rows", "distinct", "delta")

    def __init__(self, rows: int, distinct: Sequence[int], delta: bool = False) -> None:
        self.rows = rows
        self.distinct = tuple(distinct)
        self.delta = delta

    def __repr__(self) -> str:
        return f"Stats({self.rows}, {self.distinct}, delta={self.delta})"


def order(rule: FlatRule, stats: Sequence[Stats]) -> list[int]:
    """The positive atoms of `rule` (`stats[i]` describing atom i) in the order of
    least estimated cost; ties keep the atoms' own order."""
    atoms = list(range(len(rule.positive)))
    if len(atoms) <= EXHAUSTIVE:
        return _cheapest(_Estimate(rule, stats), atoms)
    estimate = _Estimate(rule, stats)
    chosen: list[int] = []
    while atoms:
        nxt = min(atoms, key=lambda i: (estimate.copy().step(i), i))
        estimate.step(nxt)
        chosen.append(nxt)
        atoms.remove(nxt)
    return chosen


def _cheapest(start: _Estimate, atoms: list[int]) -> list[int]:
    """The first order, in permutation order, of least cost: every order, depth first,
    each prefix estimated once, and a prefix left as soon as it costs as much as the
    best whole order (a step never lowers the cost, and ties keep the earlier order)."""
    best: list[int] = atoms
    best_cost: float | None = None
    prefix: list[int] = []

    def visit(estimate: _Estimate, rest: list[int]) -> None:
        nonlocal best, best_cost
        for k, i in enumerate(rest):
            nxt = estimate.copy() if len(rest) > 1 else estimate
            cost = nxt.step(i)
            if best_cost is not None and cost >= best_cost:
                continue
            prefix.append(i)
            if len(rest) == 1:
                best, best_cost = list(prefix), cost
            else:
                visit(nxt, rest[:k] + rest[k + 1:])
            prefix.pop()

    visit(start, atoms)
    return best


class _Estimate:
    """The binding table's estimated rows and per-variable distinct counts, step by step."""

    def __init__(self, rule: FlatRule, stats: Sequence[Stats]) -> None:
        self.rule = rule
        self.stats = stats
        self.rows = 1.0
        self.distinct: dict[Var, float] = {}
        self.cost = 0.0
        self.steps = 0
        self.tests = list(rule.tests)
        self.negations = list(range(len(rule.negative)))

    def copy(self) -> _Estimate:
        other = _Estimate.__new__(_Estimate)
        other.rule, other.stats = self.rule, self.stats
        other.rows, other.cost, other.steps = self.rows, self.cost, self.steps
        other.distinct = dict(self.distinct)
        other.tests, other.negations = list(self.tests), list(self.negations)
        return other

    def step(self, i: int) -> float:
        """Join atom `i`; the cost so far."""
        atom, stats = self.rule.positive[i], self.stats[i]
        selected = float(stats.rows)
        keys = 1.0
        new: dict[Var, float] = {}
        for pos, arg in enumerate(atom.args):
            values = max(float(stats.distinct[pos]), 1.0)
            if isinstance(arg, Const):
                selected /= values
            elif arg in self.distinct:
                keys *= max(self.distinct[arg], values)
            elif arg in new:
                selected /= values
            else:
                new[arg] = values
        result = self.rows * selected / keys
        if self.steps:
            # A join probes every binding, makes its result, and indexes a delta anew.
            self.cost += self.rows + result + (stats.rows if stats.delta else 0.0)
        else:
            # The first atom is read whole and selected.
            self.cost += stats.rows
        self.steps += 1
        self.rows = result
        for var, values in new.items():
            self.distinct[var] = values
        for var in self.distinct:
            self.distinct[var] = min(self.distinct[var], max(result, 1.0))
        self._filters()
        return self.cost

    def _filters(self) -> None:
        """Comparisons and negations whose variables are all bound shrink the table."""
        for test in list(self.tests):
            if not all(v in self.distinct for v in test.vars):
                if test.op == "=" and not test.negated:
                    for var, other in ((test.left, test.right), (test.right, test.left)):
                        if isinstance(var, Var) and var not in self.distinct and all(
                            v in self.distinct for v in term_vars(other)
                        ):
                            self.distinct[var] = max(self.rows, 1.0)
                            self.tests.remove(test)
                            break
                continue
            self.tests.remove(test)
            if (test.op, test.negated) in (("\\=", False), ("=", True)):
                # A disequality keeps nearly everything.
                continue
            if test.op == "=" and isinstance(test.left, Var) and isinstance(test.right, Var):
                self.rows /= max(self.distinct[test.left], self.distinct[test.right], 1.0)
            else:
                self.rows *= _COMPARISON
        for i in list(self.negations):
            atom = self.rule.negative[i]
            shared = {a for a in atom.args if isinstance(a, Var)} - self.rule.local[i]
            if all(v in self.distinct for v in shared):
                self.negations.remove(i)
                self.rows *= _NEGATION

