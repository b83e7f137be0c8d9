"""Plan a flat rule body as a sequence of vectorised steps over a binding table.

Filters and assignments run as soon as their variables are bound (they only
shrink or widen the table), negations as soon as their shared variables are
bound, and the positive atoms in the order of least estimated cost
(foilkit/datalog/costs.py), from the sizes and distinct counts of what each
reads. In a semi-naive variant one atom reads the last round's delta; it goes
first when the delta is small, but a large delta may be probed after a
selective join of whole relations.

A plan runs against a `Database` (relations by predicate, see engine.py):

    p = plan(rule, symbols, [0, 1], delta=0)  # atom 0 first, reading the last delta
    for cols, n in p.run(db): ...            # the head's columns, n derivations
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence

import numpy as np

from ..facts.index import KeyedIndex, Pattern
from ..facts.joins import Table, antijoin, join, pieces, scan_join
from ..facts.symbols import SymbolTable
from ..language.terms import Compound, Const, Term, Var, term_vars
from . import arith
from .safety import FlatAtom, FlatRule, Test

Key = tuple[str, int]

#: Most rows a join step produces at once. A table that would join to more is cut
#: into pieces that run through the rest of the plan one by one, so the memory of
#: intermediate results is bounded whatever a rule's fan-out (the derivations of
#: each piece are deduplicated into the head relation before the next is made).
MAX_ROWS = 1 << 18


# A Database is anything with `.symbols` (a SymbolTable) and `.relation(key) -> Relation`
# (datalog.py's engine): plain duck typing keeps this module cheap to import.
Database = object


# Compiled terms: an int is a table slot, ("c", id) a constant, ("f", functor, args) arithmetic.
Code = int | tuple


def _compile_term(term: Term, slots: Mapping[Var, int], symbols: SymbolTable) -> Code:
    if isinstance(term, Var):
        return slots[term]
    if isinstance(term, Const):
        return ("c", symbols.intern(term.value))
    assert isinstance(term, Compound)
    return ("f", term.functor, tuple(_compile_term(a, slots, symbols) for a in term.args))


def _eval(code: Code, table: Table, symbols: SymbolTable) -> np.ndarray:
    if isinstance(code, int):
        return table.cols[code]
    if code[0] == "c":
        return np.full(table.n, code[1], dtype=np.int64)
    return arith.apply(code[1], [_eval(c, table, symbols) for c in code[2]], symbols)


class Step:
    """One operation on the binding table; subclasses set their fields in `__init__`."""

    __slots__ = ()

    def run(self, table: Table, db: Database) -> Table:
        raise NotImplementedError

    def __repr__(self) -> str:
        fields = ", ".join(f"{k}={getattr(self, k)!r}" for k in self.__slots__)
        return f"{type(self).__name__}({fields})"


class Scan(Step):
    """The first atom: its matching rows become the table."""

    __slots__ = ("key", "delta", "pattern")

    def __init__(self, key: Key, delta: bool, pattern: Pattern) -> None:
        self.key = key
        self.delta = delta
        self.pattern = pattern

    def run(self, table: Table, db: Database) -> Table:
        rel = db.relation(self.key)
        rows = rel.delta if self.delta else rel.rows()
        rows = self.pattern.select(rows) if table.n else rows[:0]
        return Table([rows[:, p] for p in self.pattern.out], len(rows))


class Join(Step):
    """Extend the table by the rows of an atom that match its bound arguments."""

    __slots__ = ("key", "delta", "pattern", "key_slots", "live", "once")

    def __init__(self, key: Key, delta: bool, pattern: Pattern, key_slots: tuple[int, ...]) -> None:
        self.key = key
        self.delta = delta
        self.pattern = pattern
        self.key_slots = key_slots
        #: Per slot after this step: does a later step (or the head) read it?
        self.live: tuple[bool, ...] | None = None
        #: Whether the plan runs once (not round after round), see `scan`.
        self.once = False

    def index(self, db: Database) -> KeyedIndex:
        rel = db.relation(self.key)
        return rel.delta_index(self.pattern) if self.delta else rel.index(self.pattern)

    def run(self, table: Table, db: Database) -> Table:
        return join(table, self.index(db), self.key_slots, self.live)

    def scan(self, table: Table, db: Database, limit: int) -> Table | None:
        """The join by a scan of the relation (`joins.scan_join`), or None where an
        index pays: a plan that runs round after round reuses it, a relation
        already indexed for this pattern has it, and a table of more than 1/8 of
        the relation's rows sorts as much as the index would."""
        if not self.once or self.delta:
            return None
        rel = db.relation(self.key)
        if 8 * table.n > len(rel) or rel.has_index(self.pattern):
            return None
        codec = rel.key_codec(self.pattern)
        return scan_join(table, rel.rows(), codec, self.key_slots, self.live, limit)

    def pieces(self, table: Table, db: Database, limit: int):
        """`table` cut so that each piece joins to at most about `limit` rows, or None."""
        return pieces(table, self.index(db), self.key_slots, limit)


class Negation(Step):
    """Drop the bindings for which a negated atom has a matching row."""

    __slots__ = ("key", "pattern", "key_slots")

    def __init__(self, key: Key, pattern: Pattern, key_slots: tuple[int, ...]) -> None:
        self.key = key
        self.pattern = pattern
        self.key_slots = key_slots

    def run(self, table: Table, db: Database) -> Table:
        return antijoin(table, db.relation(self.key).index(self.pattern), self.key_slots)


class Compare(Step):
    """Keep the bindings that pass a comparison."""

    __slots__ = ("op", "left", "right", "negated")

    def __init__(self, op: str, left: Code, right: Code, negated: bool) -> None:
        self.op = op
        self.left = left
        self.right = right
        self.negated = negated

    def run(self, table: Table, db: Database) -> Table:
        left = _eval(self.left, table, db.symbols)
        right = _eval(self.right, table, db.symbols)
        mask = arith.compare(self.op, left, right, db.symbols)
        return table.keep(~mask if self.negated else mask)


class Assign(Step):
    """Bind a new variable to the value of a term."""

    __slots__ = ("value",)

    def __init__(self, value: Code) -> None:
        self.value = value

    def run(self, table: Table, db: Database) -> Table:
        return Table([*table.cols, _eval(self.value, table, db.symbols)], table.n)


class Plan:
    """The steps of one rule (variant) and how its head reads the final table."""

    __slots__ = ("rule", "steps", "head", "delta")

    def __init__(
        self, rule: FlatRule, steps: list[Step], head: tuple[Code, ...], delta: int | None
    ) -> None:
        self.rule = rule
        self.steps = steps
        self.head = head
        self.delta = delta

    def run(self, db: Database) -> Iterator[tuple[list[np.ndarray], int]]:
        """The head columns of every derivation (duplicates included) and their count,
        in pieces of at most about `MAX_ROWS` derivations after each join."""
        yield from self._from(0, Table.unit(), db, False)

    def _from(self, start: int, table: Table, db: Database, cut: bool):
        """Run the steps from `start` on `table` (`cut`: already cut for that step)."""
        for i in range(start, len(self.steps)):
            step = self.steps[i]
            joined = None
            if isinstance(step, Join) and not (cut and i == start):
                joined = step.scan(table, db, MAX_ROWS)
                parts = step.pieces(table, db, MAX_ROWS) if joined is None else None
                if parts is not None:
                    for part in parts:
                        yield from self._from(i, part, db, True)
                    return
            table = joined if joined is not None else step.run(table, db)
            if not table.n:
                return
        yield [_eval(code, table, db.symbols) for code in self.head], table.n


def _atom_step(atom: FlatAtom, slots: dict[Var, int], symbols: SymbolTable, delta: bool):
    consts, same, keys, key_slots, out = [], [], [], [], []
    first: dict[Var, int] = {}
    for pos, arg in enumerate(atom.args):
        if isinstance(arg, Const):
            consts.append((pos, symbols.intern(arg.value)))
        elif arg in slots:
            keys.append(pos)
            key_slots.append(slots[arg])
        elif arg in first:
            same.append((first[arg], pos))
        else:
            first[arg] = pos
            out.append(pos)
    pattern = Pattern(tuple(consts), tuple(same), tuple(keys), tuple(out))
    for var in first:
        slots[var] = len(slots)
    if not key_slots and not slots.keys() - first.keys():
        return Scan(atom.key, delta, pattern)
    return Join(atom.key, delta, pattern, tuple(key_slots))


def _negation_step(atom: FlatAtom, local: frozenset[Var], slots, symbols) -> Negation:
    consts, same, keys, key_slots = [], [], [], []
    first: dict[Var, int] = {}
    for pos, arg in enumerate(atom.args):
        if isinstance(arg, Const):
            consts.append((pos, symbols.intern(arg.value)))
        elif arg in local:
            if arg in first:
                same.append((first[arg], pos))
            else:
                first[arg] = pos
        else:
            keys.append(pos)
            key_slots.append(slots[arg])
    return Negation(atom.key, Pattern(tuple(consts), tuple(same), tuple(keys)), tuple(key_slots))


def plan(
    rule: FlatRule, symbols: SymbolTable, atoms: Sequence[int], delta: int | None = None
) -> Plan:
    """Steps for `rule`, its positive atoms joined in the order `atoms` (see
    foilkit/datalog/costs.py); with `delta`, positive atom number `delta` reads
    the last delta."""
    slots: dict[Var, int] = {}
    steps: list[Step] = []
    negations = list(range(len(rule.negative)))
    tests: list[Test] = list(rule.tests)

    def bound(term_or_vars) -> bool:
        return all(v in slots for v in term_or_vars)

    def settle() -> None:
        progress = True
        while progress:
            progress = False
            for test in list(tests):
                if bound(test.vars):
                    steps.append(
                        Compare(
                            test.op,
                            _compile_term(test.left, slots, symbols),
                            _compile_term(test.right, slots, symbols),
                            test.negated,
                        )
                    )
                    tests.remove(test)
                    progress = True
                elif test.op == "=" and not test.negated:
                    for var, other in ((test.left, test.right), (test.right, test.left)):
                        if isinstance(var, Var) and var not in slots and bound(term_vars(other)):
                            steps.append(Assign(_compile_term(other, slots, symbols)))
                            slots[var] = len(slots)
                            tests.remove(test)
                            progress = True
                            break
            for i in list(negations):
                atom = rule.negative[i]
                shared = {a for a in atom.args if isinstance(a, Var)} - rule.local[i]
                if bound(shared):
                    steps.append(_negation_step(atom, rule.local[i], slots, symbols))
                    negations.remove(i)
                    progress = True

    settle()
    for i in atoms:
        steps.append(_atom_step(rule.positive[i], slots, symbols, i == delta))
        settle()
    # Safety checking guarantees everything was placed; this guards the planner itself.
    assert not tests and not negations, f"unplaced literals in {rule.clause}"
    head = tuple(_compile_term(a, slots, symbols) for a in rule.head.args)
    _mark_live(steps, head, len(slots))
    for step in steps:
        if isinstance(step, Join):
            step.once = delta is None
    return Plan(rule, steps, head, delta)


def _reads(code: Code) -> set[int]:
    if isinstance(code, int):
        return {code}
    if code[0] == "c":
        return set()
    return set().union(*(_reads(c) for c in code[2]))


def _mark_live(steps: list[Step], head: tuple[Code, ...], n_slots: int) -> None:
    """Tell each join which of its columns a later step or the head still reads."""
    needed = set().union(*(_reads(c) for c in head))
    for step in reversed(steps):
        if isinstance(step, Join):
            step.live = tuple(s in needed for s in range(n_slots))
            needed |= set(step.key_slots)
        elif isinstance(step, Negation):
            needed |= set(step.key_slots)
        elif isinstance(step, Compare):
            needed |= _reads(step.left) | _reads(step.right)
        elif isinstance(step, Assign):
            needed |= _reads(step.value)
