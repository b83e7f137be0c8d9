"""Fact sets of many rows, each distinct one stored once, and clauses evaluated on all of them.

A mode classifier sees one fact set per state row (the spatial facts about
the scene at that step); most rows repeat a few dozen situations, so
`FactPatterns` numbers the distinct ones and `clause_coverage` evaluates a
clause once per pattern, over a background that holds every pattern side by
side (an interpretation per example, the example's id a hidden first
argument).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np

from foilkit import Atom, Clause, Const, FactBase, Literal, SymbolTable, Var
from modal.errors import ModalError
from spatial import FactSet

TARGET = "mode"
# The example argument made explicit when clauses are evaluated over many
# scenes at once; FOIL names its variables A, B, ..., A1, so this never clashes.
_EXAMPLE_VAR = Var("Ex")

Fact = tuple[str, tuple]  # (predicate, argument values)
MAX_KEPT_CLAUSES = 10_000
"""`clause_coverage` forgets the columns it kept beyond this many clauses (a few per
pair and its split candidates are what a revision asks for again)."""

def _fact_key(facts: object, row: int) -> object:
    """A hashable key for one row's facts; rows with equal keys have equal facts.

    Equal fact sets may get different keys (they are then stored twice,
    which costs time, not correctness).
    """
    if isinstance(facts, FactSet):
        # A FactSet hashes by building a set of all its facts in Python (~25 us);
        # the rows array of one produced by block_facts is a cheaper exact key.
        # Its vocabulary and constants are shared tuples kept alive by the
        # FactSets themselves, so their ids are stable while patterns are built.
        rows = getattr(facts, "_rows", None)
        vocab, consts = getattr(facts, "_vocab", None), getattr(facts, "_consts", None)
        if isinstance(rows, np.ndarray) and vocab is not None and consts is not None:
            return (id(vocab), id(consts), rows.shape, rows.tobytes())
        return facts
    if isinstance(facts, str | bytes) or not isinstance(facts, Iterable):
        raise ModalError(f"facts of row {row} must be an iterable of foilkit Atoms, not {facts!r}")
    atoms = []
    for atom in facts:
        if not isinstance(atom, Atom):
            raise ModalError(f"facts of row {row}: {atom!r} is not a foilkit Atom")
        atoms.append(atom)
    return frozenset(atoms)


def _ground(atom: Atom, row: int) -> Fact:
    values = []
    for arg in atom.args:
        if not isinstance(arg, Const):
            raise ModalError(f"facts of row {row}: {atom} is not ground")
        values.append(arg.value)
    return atom.pred, tuple(values)


class FactPatterns:
    """The fact sets of many rows, stored once per distinct set.

    Steps of a scene repeat a few neighbourhoods, so clauses are evaluated on
    the distinct sets (`patterns`), `row[i]` says which one row i has and
    `first_row[p]` is the first row with pattern p (for error messages).
    `covered[(clause, focus)]` is the clause's coverage of the first patterns,
    as `clause_coverage` last computed it.
    """

    def __init__(self, facts: Sequence[object]) -> None:
        self.facts = facts
        self._index: dict[object, int] = {}
        self.patterns: list[tuple[Fact, ...]] = []
        self.row = np.zeros(0, dtype=np.int64)
        self.first_row = np.zeros(0, dtype=np.int64)
        self.covered: dict[tuple[Clause, str], np.ndarray] = {}
        self._add(facts, 0)

    def extend(self, facts: Sequence[object]) -> None:
        """Add the fact sets of more rows (an online learner's new examples)."""
        self.facts = [*self.facts, *facts]
        self._add(facts, len(self.row))

    def _add(self, facts: Sequence[object], offset: int) -> None:
        index, patterns = self._index, self.patterns
        known = len(patterns)
        rows = np.empty(len(facts), dtype=np.int64)
        for i, f in enumerate(facts):
            key = _fact_key(f, offset + i)
            p = index.get(key)
            if p is None:
                p = index[key] = len(patterns)
                atoms = key if isinstance(key, frozenset) else f
                patterns.append(tuple(sorted({_ground(a, offset + i) for a in atoms}, key=repr)))
            rows[i] = p
        self.row = np.concatenate([self.row, rows])
        # Patterns are numbered in order of first appearance, so unique ids are 0..P-1.
        new = np.unique(rows, return_index=True)
        fresh = new[0] >= known
        self.first_row = np.concatenate([self.first_row, offset + new[1][fresh]])

    def background(
        self, example_patterns: np.ndarray, predicates: Iterable[tuple[str, int]] = ()
    ) -> FactBase:
        """One fact base in which example e has the facts of pattern `example_patterns[e]`.

        Every relation gets the example id as its first column, as
        `foilkit.Task.from_interpretations` stores interpretations; `predicates`
        (visible arity) are declared even where no example has a fact of them.
        """
        symbols = SymbolTable()
        base = FactBase(symbols=symbols)
        n = len(example_patterns)
        eids = symbols.intern_many(range(n))
        by_key: dict[tuple[str, int], tuple[list[int], list[tuple]]] = {}
        for p, pattern in enumerate(self.patterns):
            for pred, args in pattern:
                owners, values = by_key.setdefault((pred, len(args)), ([], []))
                owners.append(p)
                values.append(args)
        counts_all = np.bincount(example_patterns, minlength=len(self.patterns))
        for (pred, arity), (owners, values) in by_key.items():
            owner = np.asarray(owners, dtype=np.int64)
            ids = symbols.intern_many(v for t in values for v in t).reshape(len(values), arity)
            order = np.argsort(owner, kind="stable")
            owner, ids = owner[order], ids[order]
            per_pattern = np.bincount(owner, minlength=len(self.patterns))
            start = np.concatenate(([0], np.cumsum(per_pattern)[:-1]))
            reps = per_pattern[example_patterns]
            if not reps.sum() or not counts_all.any():
                base.declare(pred, arity + 1)
                continue
            example = np.repeat(np.arange(n), reps)
            first = np.repeat(start[example_patterns] - np.cumsum(reps) + reps, reps)
            fact = first + np.arange(len(example))
            out = np.empty((len(example), arity + 1), dtype=np.int64)
            out[:, 0] = eids[example]
            out[:, 1:] = ids[fact]
            base.add_rows((pred, arity + 1), out)
        for pred, arity in predicates:
            base.declare(pred, arity + 1)
        return base


def explicit_clause(clause: Clause) -> Clause:
    """`clause` with the hidden example argument written out as a first argument.

    `mode(A) :- intersect(A,B).` becomes `mode(Ex,A) :- intersect(Ex,A,B).`, a
    plain clause over a background that stores interpretations side by side.
    """
    from foilkit.language.terms import COMPARISONS

    head = Atom(clause.head.pred, (_EXAMPLE_VAR, *clause.head.args))
    body = tuple(
        lit
        if lit.atom.pred in COMPARISONS
        else Literal(Atom(lit.atom.pred, (_EXAMPLE_VAR, *lit.atom.args)), lit.negated)
        for lit in clause.body
    )
    return Clause(head, body)


def body_predicates(clauses: Iterable[Clause]) -> set[tuple[str, int]]:
    """The `(name, arity)` of every relation the clause bodies use (comparisons aside)."""
    from foilkit.language.terms import COMPARISONS

    return {lit.atom.key for c in clauses for lit in c.body if lit.atom.pred not in COMPARISONS}


def clause_coverage(
    clauses: Sequence[Clause], patterns: FactPatterns, focus: str
) -> np.ndarray:
    """(patterns, clauses) booleans: does clause k hold in fact set p about `focus`?

    Each clause's column is kept on `patterns` (`FactPatterns.covered`):
    patterns are only ever added, so a clause seen before is evaluated on the
    patterns added since. Revising a classifier after every block re-checks
    the same clauses and split candidates each time, and building the fact
    base of the patterns cost more than the rest of a revision.
    """
    from foilkit import Theory

    total = len(patterns.patterns)
    out = np.zeros((total, len(clauses)), dtype=bool)
    if not clauses or not total:
        return out
    pending: dict[int, list[int]] = {}  # first pattern not yet evaluated -> clauses
    for k, clause in enumerate(clauses):
        known = patterns.covered.get((clause, focus), out[:0, k])
        out[:len(known), k] = known
        if len(known) < total:
            pending.setdefault(len(known), []).append(k)
    for done, ks in pending.items():
        base = patterns.background(np.arange(done, total),
                                   body_predicates(clauses[k] for k in ks))
        tuples = [(e, focus) for e in range(total - done)]
        for k in ks:
            theory = Theory([explicit_clause(clauses[k])], TARGET, 2)
            out[done:, k] = theory.covers(tuples, base)
    if len(patterns.covered) > MAX_KEPT_CLAUSES:
        patterns.covered.clear()
    for k, clause in enumerate(clauses):
        patterns.covered[clause, focus] = out[:, k].copy()
    return out
