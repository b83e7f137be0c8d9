"""Bottom-up Datalog: semi-naive evaluation with stratified negation.

    >>> from foilkit import evaluate
    >>> fb = evaluate('''
    ...     edge(a,b). edge(b,c).
    ...     path(X,Y) :- edge(X,Y).
    ...     path(X,Y) :- edge(X,Z), path(Z,Y).
    ... ''')
    >>> sorted(map(str, fb.atoms("path", 2)))
    ['path(a,b)', 'path(a,c)', 'path(b,c)']

How it works: rules are flattened and checked (foilkit/datalog/safety.py), the derived
predicates are split into strata, one per strongly connected component of
the dependency graph (foilkit/datalog/stratify.py), and each stratum runs to its
fixpoint before the next. A recursive stratum is evaluated semi-naively: each
round evaluates, for every rule and every body atom of the stratum, a variant
in which that atom reads only the previous round's new facts (its delta) and
the others the whole relation; the derived rows are deduplicated through
integer row keys (foilkit/facts/keysets.py) to give the next delta. Rule bodies are
vectorised joins over binding tables (foilkit/datalog/plans.py, foilkit/facts/joins.py).

Semantics, for users of other engines:

- Closed world: a predicate nobody defines is empty, not an error.
- `\\+ p(X, Y)` (or `not`) with Y in no other literal means "no Y such that
  p(X, Y)" (as in Prolog); see foilkit/datalog/safety.py for what is refused.
- Comparisons: see foilkit/datalog/arith.py (numbers by value, otherwise the
  standard order of terms; `=` and `\\=` compare terms, `X = expr` binds X).
- Directives are ignored.
- In the "souffle" dialect a predicate name has one arity; in "prolog" p/1
  and p/2 are different predicates.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Mapping

import numpy as np

from ..errors import DatalogError
from ..facts.factbase import FactBase
from ..language.terms import Clause, Const, Program
from .arith import EvalError
from .costs import order
from .deltas import Relation
from .plans import Plan, plan
from .safety import FlatRule, flatten, rule_error
from .stratify import components, describe_cycle, negative_cycle

Key = tuple[str, int]

__all__ = ["evaluate"]


def evaluate(
    program: Program | str,
    facts: FactBase | None = None,
    *,
    dialect: str = "prolog",
    filename: str | None = None,
    lines: Mapping[Clause, int] | None = None,
    max_rows: int | None = None,
) -> FactBase:
    """The fact base of everything `program` derives from `facts` (and its own facts).

    `program` is a foilkit `Program` or its text (parsed in `dialect`). `facts`
    is never changed: the result is a new FactBase sharing its symbol table.
    `filename` and `lines` (the line of each rule) only serve error messages,
    which then start with `file:line:`. `max_rows` is a memory budget: once a
    derived relation would hold more rows, evaluation stops (`row_limit`).

    Raises DatalogError (`.code`: `unbound_variable`, `safety_violations`,
    `cyclic_negation`, `arity_mismatch`, `unsupported_term`, `type_error`,
    `evaluation_error`, `row_limit`) naming the rule at fault.
    """
    if not isinstance(program, Program | str):
        raise TypeError(
            f"evaluate: program must be a foilkit Program or its text, not "
            f"{type(program).__name__}"
        )
    if facts is not None and not isinstance(facts, FactBase):
        raise TypeError(
            f"evaluate: facts must be a FactBase (read_facts(text) makes one) or None, not "
            f"{type(facts).__name__}"
        )
    if isinstance(program, str):
        from ..language.parser import parse_program

        program = parse_program(program, dialect=dialect, filename=filename)
    if dialect not in ("prolog", "souffle"):
        raise ValueError(f"unknown dialect {dialect!r}: use 'prolog' or 'souffle'")
    result = facts.copy() if facts is not None else FactBase()
    where = filename or ""
    ground: list = []
    rules: list[FlatRule] = []
    for clause in program.clauses:
        if clause.is_fact and all(isinstance(a, Const) for a in clause.head.args):
            ground.append(clause.head)
            continue
        line = lines.get(clause) if lines else None
        rules.append(flatten(clause, f"{where or '<text>'}:{line}" if line else where))
    result.add_all(ground)
    if dialect == "souffle":
        _check_arities(result, rules, where)
    for rule in rules:
        result.declare(*rule.head.key)
    _Engine(result, max_rows).run(rules)
    return result


def _check_arities(facts: FactBase, rules: list[FlatRule], where: str) -> None:
    seen: dict[str, tuple[int, Clause | None]] = {}
    for name, arity in facts.predicates():
        seen.setdefault(name, (arity, None))
        if seen[name][0] != arity:
            raise DatalogError(
                f"{where + ': ' if where else ''}{name} has facts of arity {seen[name][0]} "
                f"and {arity}; a Soufflé relation has one arity",
                code="arity_mismatch",
            )
    for rule in rules:
        for atom in [rule.head, *rule.positive, *rule.negative]:
            name, arity = atom.key
            known = seen.setdefault(name, (arity, rule.clause))[0]
            if known != arity:
                raise rule_error(
                    f"{name} is used with {arity} arguments here but {known} elsewhere",
                    "arity_mismatch",
                    rule.clause,
                    rule.where,
                )


def _stratify(rules: list[FlatRule]) -> list[list[Key]]:
    deps: dict[Key, list[tuple[Key, bool]]] = defaultdict(list)
    for rule in rules:
        head = rule.head.key
        deps[head].extend((a.key, False) for a in rule.positive)
        deps[head].extend((a.key, True) for a in rule.negative)
    order = components(deps)
    for component in order:
        cycle = negative_cycle(deps, component)
        if cycle is not None:
            head = cycle[0][0]
            culprit = next(
                r
                for r in rules
                if r.head.key == head and any(a.key == cycle[0][1] for a in r.negative)
            )
            raise rule_error(
                f"negation through recursion: {describe_cycle(cycle)} "
                "(no stratified model exists)",
                "cyclic_negation",
                culprit.clause,
                culprit.where,
            )
    return order


class _Engine:
    """Relations by predicate during one evaluation; `run` fills them stratum by stratum."""

    def __init__(self, facts: FactBase, max_rows: int | None = None) -> None:
        self.facts = facts
        self.max_rows = max_rows
        self.symbols = facts.symbols
        self.rels: dict[Key, Relation] = {}
        self._orders: dict[tuple, tuple[int, ...]] = {}
        self._plans: dict[tuple, Plan] = {}

    def relation(self, key: Key) -> Relation:
        rel = self.rels.get(key)
        if rel is None:
            rel = self.rels[key] = Relation.stored(self.facts.relation(*key), self.symbols)
        return rel

    def run(self, rules: list[FlatRule]) -> None:
        by_head: dict[Key, list[FlatRule]] = defaultdict(list)
        for rule in rules:
            by_head[rule.head.key].append(rule)
        for component in _stratify(rules):
            self._stratum(component, [r for key in component for r in by_head[key]])
            for key in component:
                self.rels[key].export(self.facts, key)

    def _plan(self, rule: FlatRule, delta: int | None = None) -> Plan:
        """The plan of `rule` (reading the delta of atom `delta`) for the relations'
        current sizes. Orders are kept per power-of-two size class and plans per
        order: a stratum of thousands of small rounds plans a few times."""
        stats = [
            self.relation(a.key).delta_stats() if i == delta else self.relation(a.key).stats()
            for i, a in enumerate(rule.positive)
        ]
        classes = tuple(
            (s.rows.bit_length(), *(d.bit_length() for d in s.distinct)) for s in stats
        )
        known = self._orders.get((id(rule), delta, classes))
        if known is None:
            known = self._orders[id(rule), delta, classes] = tuple(order(rule, stats))
        made = self._plans.get((id(rule), delta, known))
        if made is None:
            made = self._plans[id(rule), delta, known] = plan(rule, self.symbols, known, delta)
        return made

    def _derive(self, plans: list[Plan]) -> None:
        """Run `plans`, staging what they derive into their head relations."""
        for p in plans:
            if p.delta is not None and not len(self.rels[p.rule.positive[p.delta].key].delta):
                continue
            head = self.rels[p.rule.head.key]
            try:
                for cols, n in p.run(self):
                    head.stage(cols, n)
                    # Checked per piece of a join (at most plans.MAX_ROWS rows), so the
                    # relation never grows far past the budget before evaluation stops.
                    if self.max_rows is not None and len(head) + head.staged_rows > self.max_rows:
                        name, arity = p.rule.head.key
                        raise rule_error(f"{name}/{arity} would hold over max_rows="
                                         f"{self.max_rows:,} rows", "row_limit",
                                         p.rule.clause, p.rule.where)
            except EvalError as err:
                raise rule_error(str(err), err.code, p.rule.clause, p.rule.where) from None

    def _stratum(self, component: list[Key], rules: list[FlatRule]) -> None:
        members = set(component)
        for key in component:
            rel = self.rels[key] = Relation.derived(key[1], self.symbols)
            rel.add_rows(self.facts.relation(*key))
        recursive = [r for r in rules if any(a.key in members for a in r.positive)]
        exits = [r for r in rules if not any(a.key in members for a in r.positive)]
        initial = {key: self.rels[key].delta for key in component}
        self._derive([self._plan(r) for r in exits])
        for key in component:
            rel = self.rels[key]
            new = rel.commit()
            rel.delta = np.concatenate([initial[key], new]) if len(initial[key]) else new
        if not recursive:
            return
        while any(len(self.rels[key].delta) for key in component):
            # Planned again each round: the join order depends on the sizes of the
            # stratum's own relations, which start empty (a plan made before the first
            # round would probe a relation that grows large first).
            self._derive(
                [
                    self._plan(rule, i)
                    for rule in recursive
                    for i, atom in enumerate(rule.positive)
                    if atom.key in members
                ]
            )
            for key in component:
                self.rels[key].commit()
