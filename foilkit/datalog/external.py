"""Relations computed on demand by an outside engine (SWI-Prolog), as FOIL needs them.

A background predicate that only Prolog can run is an `ExternalRelation`:
its rows are not known in advance. When a literal of it extends a binding
table, the distinct values of the table's bound (input) columns that were
never asked are sent to the engine in one batch, every answer comes back as a
row (inputs and outputs interned in the fact base's symbol table), and the
rows stay cached for the rest of the run. The binding tables then join
against the cached rows like against any stored relation
(`bindings.Store.index` hands out an `ExternalIndex` for such a key).

Which arguments are sent: the predicate's declared inputs (Popper's
`direction(p,(in,out))`) when the literal binds them all, otherwise every
argument the literal binds.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..facts.bindings import relation_index
from ..facts.index import KeyedIndex
from ..facts.rows import unique_rows
from ..facts.symbols import SymbolTable

Key = tuple[str, int]


class ExternalRelation:
    """The rows of `name/arity` the engine has answered so far, and which inputs it was asked."""

    def __init__(
        self,
        engine,
        name: str,
        arity: int,
        symbols: SymbolTable,
        inputs: tuple[int, ...] | None = None,
    ) -> None:
        self.engine = engine
        self.name = name
        self.arity = arity
        self.symbols = symbols
        self.inputs = inputs
        self.rows = np.empty((0, arity), dtype=np.int64)
        self.version = 0
        self.calls = 0
        self._asked: dict[tuple[int, ...], set[tuple[int, ...]]] = {}

    @property
    def key(self) -> Key:
        return (self.name, self.arity)

    def pattern(self, bound: Sequence[int]) -> tuple[int, ...]:
        """The positions sent to the engine for a literal that binds `bound`."""
        if self.inputs is not None and set(self.inputs) <= set(bound):
            return tuple(self.inputs)
        return tuple(sorted(bound))

    def fetch(self, pattern: tuple[int, ...], cols: Sequence[np.ndarray]) -> None:
        """Ask the engine about every input tuple in `cols` (one array per pattern position)
        not asked before, and add the answers to `rows`."""
        asked = self._asked.setdefault(pattern, set())
        if pattern:
            stacked = np.stack([np.asarray(c, dtype=np.int64).ravel() for c in cols], axis=1)
            fresh = [t for t in map(tuple, unique_rows(stacked).tolist()) if t not in asked]
        else:
            fresh = [] if () in asked else [()]
        if not fresh:
            return
        asked.update(fresh)
        values = self.symbols.values
        answers = self.engine.call(
            self.name, self.arity, pattern, [values(t) for t in fresh]
        )
        self.calls += len(fresh)
        outputs = [p for p in range(self.arity) if p not in pattern]
        found = []
        for ids, outs in zip(fresh, answers, strict=True):
            for out in outs:
                row = [0] * self.arity
                for p, ident in zip(pattern, ids, strict=True):
                    row[p] = ident
                for p, ident in zip(outputs, self.symbols.intern_many(out).tolist(), strict=True):
                    row[p] = ident
                found.append(row)
        if found:
            new = np.asarray(found, dtype=np.int64).reshape(-1, self.arity)
            self.rows = unique_rows([self.rows, new])
            self.version += 1

    def index(self, bound: tuple[int, ...], same: tuple[tuple[int, int], ...]):
        return ExternalIndex(self, bound, same)


class ExternalIndex:
    """What a `bindings.relation_index` offers the binding tables, over an external
    relation fetched as it is probed."""

    def __init__(
        self,
        relation: ExternalRelation,
        bound: tuple[int, ...],
        same: tuple[tuple[int, int], ...],
    ) -> None:
        self.relation = relation
        self.bound = bound
        self.same = same
        self._inner: KeyedIndex | None = None
        self._built = (-1, -1)
        if not bound:
            relation.fetch(relation.pattern(()), [])
            self._settle()

    def _settle(self) -> KeyedIndex:
        relation = self.relation
        # The store's radix: every id its tables hold is below it.
        radix = len(relation.symbols) + 1
        if self._inner is None or self._built != (relation.version, radix):
            rows = relation.rows
            if self.bound:
                # Values interned by this very fetch cannot match a row of the table.
                rows = rows[(rows[:, list(self.bound)] < radix).all(axis=1)]
            self._inner = relation_index(rows, self.bound, self.same, radix)
            self._built = (relation.version, radix)
        return self._inner

    def _fetched(self, cols: Sequence[np.ndarray]) -> KeyedIndex:
        pattern = self.relation.pattern(self.bound)
        self.relation.fetch(pattern, [cols[self.bound.index(p)] for p in pattern])
        return self._settle()

    def match_counts(self, cols: Sequence[np.ndarray], n: int) -> np.ndarray:
        return self._fetched(cols).match_counts(cols, n)

    def matches(self, cols: Sequence[np.ndarray], n: int, wanted: Sequence[bool]):
        return self._fetched(cols).matches(cols, n, wanted)

    @property
    def size(self) -> int:
        return self._inner.size


def covers_in_prolog(clauses, target: Key, store, tuples: np.ndarray) -> np.ndarray:
    """Which example tuples (ids) a theory proves, run by the Prolog engine itself.

    For recursive theories over external relations: the clauses are loaded
    under names of their own (so they never clash with the background) and
    the target is called with every argument bound, within the engine's budget.
    """
    from ..language.terms import Atom, Clause, Literal, quote_atom

    facts = store.facts
    engine = next(iter(facts.externals.values())).engine
    heads = {c.head.key for c in clauses}
    stored = {
        x.atom.key for c in clauses for x in c.body
        if x.atom.key not in facts.externals and not x.atom.is_comparison
    } - heads
    loaded = getattr(engine, "_theories", None)
    if loaded is None:
        loaded = engine._theories = {}
    text = "".join(f"{c}\n" for c in clauses)
    prefix = loaded.get(text)
    if prefix is None:
        prefix = loaded[text] = f"foilkit_theory_{len(loaded) + 1}_"

        def rename(atom: Atom) -> Atom:
            own = atom.key in heads or atom.key in stored
            return Atom(prefix + atom.pred, atom.args) if own else atom

        renamed = [
            Clause(rename(c.head), tuple(Literal(rename(x.atom), x.negated) for x in c.body))
            for c in clauses
        ]
        # The stored relations the theory reads go along, as facts under its own names.
        renamed += [Clause(rename(atom)) for key in sorted(stored) for atom in facts.atoms(*key)]
        lines = [f"{c}\n" for c in renamed]
        lines += [f":- dynamic({quote_atom(prefix + n)}/{a}).\n" for n, a in sorted(stored)]
        engine.load_text("".join(lines), name="theory")
    values = store.symbols.values
    answers = engine.call(
        prefix + target[0], target[1], tuple(range(target[1])), [values(t) for t in tuples.tolist()]
    )
    return np.array([bool(a) for a in answers], dtype=bool)
