"""Binding tables: FOIL's tuple sets as numpy columns, joined literal by literal.

A `Table` (the kernel's, `joins.Table`) holds one row per partial binding of
the clause variables 0..width-1 (one int64 column per variable, values are
symbol ids) and, per row, the index of the example it extends (`origin`). Adding a body literal
is a vectorised join of the table against the literal's relation:

- the relation is indexed on the literal's bound argument positions by the
  Datalog engine's `KeyedIndex` (a static one: built once per relation and
  bound positions, then cached);
- the table's bound columns are looked up in it, which gives each row's number
  of matching facts.

Those counts are all FOIL's gain needs, so candidate literals are scored
without materialising their extensions; `extend` builds the new table only
for the literal chosen.

    >>> from foilkit.facts.factbase import FactBase
    >>> fb = FactBase()
    >>> fb.add_tuples("parent", [("a", "b"), ("b", "c"), ("b", "d")])
    >>> store = Store(fb)
    >>> t = Table.start(store.intern([("a",), ("b",)]))
    >>> extension_counts(store, t, Lit("parent", (0, 1))).tolist()
    [1, 2]
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from itertools import chain

import numpy as np

from ..errors import FoilkitError
from .factbase import FactBase
from .index import KeyedIndex, Pattern
from .joins import Table
from .rows import unique_rows

Key = tuple[str, int]
COMPARE_OPS = ("=", "\\=", "<", "=<", ">", ">=")


@dataclass(frozen=True, slots=True)
class Lit:
    """A body literal over clause variables given by index.

    `pred` is a relation name or a comparison operator. For relations `args`
    has one variable index per stored argument; an index >= the table width
    is a new variable (new variables are numbered width, width+1, ... in
    order of first occurrence). Comparisons take `(x, y)` or, with `const`,
    `(x,)` meaning `x op const`.
    """

    pred: str
    args: tuple[int, ...]
    negated: bool = False
    const: str | int | float | None = None

    @property
    def is_comparison(self) -> bool:
        return self.pred in COMPARE_OPS

    @property
    def key(self) -> Key:
        return (self.pred, len(self.args))

    def new_vars(self, width: int) -> int:
        """How many variables this literal introduces on a table of `width`.

        A negated literal introduces none: its new variables are anonymous
        (`\\+ parent(A,_)`, no value of them makes it true).
        """
        if self.negated:
            return 0
        return len({a for a in self.args if a >= width})


def relation_index(
    rows: np.ndarray, bound: tuple[int, ...], same: tuple[tuple[int, int], ...], radix: int
) -> KeyedIndex:
    """A relation's rows with the `same` position pairs equal, keyed on the `bound`
    positions (the other positions are the index's output columns)."""
    out = tuple(p for p in range(rows.shape[1]) if p not in bound)
    index = KeyedIndex(Pattern(same=same, keys=bound, out=out), radix, static=True)
    index.extend(rows)
    return index


class Store:
    """The relations a clause body is evaluated against.

    Wraps a FactBase; `set_rows` overrides one relation (the learner puts the
    target's positive examples there as FOIL's partial definition).
    """

    def __init__(self, facts: FactBase) -> None:
        self.facts = facts
        self.symbols = facts.symbols
        self._override: dict[Key, np.ndarray] = {}
        self._indexes: dict[tuple, KeyedIndex] = {}
        # body_covers results by (examples, body): the learner asks again and again
        # about the clauses it is not changing while it prunes a theory.
        self._covers: dict[tuple, np.ndarray] = {}
        # The digest of the last read-only example array asked about, by identity: hashing
        # 120k examples costs more than many of the coverages it looks up.
        self._digest: tuple[np.ndarray, bytes] | None = None

    @property
    def radix(self) -> int:
        return len(self.symbols) + 1

    def intern(self, tuples: Iterable[Sequence], arity: int | None = None) -> np.ndarray:
        """Tuples of Python values as an (n, arity) id array."""
        tuples = tuples if isinstance(tuples, list) else list(tuples)
        if arity is None:
            arity = len(tuples[0]) if tuples else 0
        flat = self.symbols.intern_many(list(chain.from_iterable(tuples)))
        return flat.reshape(len(tuples), arity)

    def rows(self, key: Key) -> np.ndarray:
        rows = self._override.get(key)
        return rows if rows is not None else self.facts.relation(*key)

    def set_rows(self, key: Key, rows: np.ndarray) -> None:
        self._override[key] = np.asarray(rows, dtype=np.int64).reshape(-1, key[1])
        self._indexes = {k: v for k, v in self._indexes.items() if k[0] != key}
        self._covers = {
            k: v for k, v in self._covers.items()
            if not any(lit.key == key and not lit.is_comparison for lit in k[0])
        }

    def index(self, key: Key, bound: tuple[int, ...], same: tuple[tuple[int, int], ...]):
        """The relation keyed on `bound` positions, rows filtered to `same` pairs equal
        (`relation_index`, built once per radix)."""
        cache_key = (key, bound, same, self.radix)
        index = self._indexes.get(cache_key)
        external = self.facts.externals.get(key) if key not in self._override else None
        if index is None and external is not None:
            # Rows an outside engine computes as they are probed (foilkit/datalog/external.py).
            index = self._indexes[cache_key] = external.index(bound, same)
        elif index is None:
            index = relation_index(self.rows(key), bound, same, self.radix)
            self._indexes[cache_key] = index
        return index

    def numeric(self, ids: np.ndarray) -> np.ndarray:
        return self.symbols.numeric[ids]


def _layout(lit: Lit, width: int):
    """Bound positions, their columns, free positions (first occurrences) and repeats."""
    bound, bound_cols, free, same = [], [], [], []
    first: dict[int, int] = {}
    for pos, var in enumerate(lit.args):
        if var < width:
            bound.append(pos)
            bound_cols.append(var)
        elif var in first:
            same.append((first[var], pos))
        else:
            first[var] = pos
            free.append(pos)
    return tuple(bound), bound_cols, free, tuple(same)


def _compare(store: Store, table: Table, lit: Lit) -> np.ndarray:
    """Boolean mask of the rows where the comparison holds."""
    x = table.cols[lit.args[0]]
    if len(lit.args) == 1:
        if lit.pred in ("=", "\\="):
            ident = store.symbols.lookup(lit.const)
            mask = x == ident if ident is not None else np.zeros(len(x), dtype=bool)
            return mask if lit.pred == "=" else ~mask
        left, right = store.numeric(x), float(lit.const)
    else:
        y = table.cols[lit.args[1]]
        if lit.pred == "=":
            return x == y
        if lit.pred == "\\=":
            return x != y
        left, right = store.numeric(x), store.numeric(y)
    with np.errstate(invalid="ignore"):
        if lit.pred == "=":
            return left == right
        if lit.pred == "\\=":
            return left != right
        if lit.pred == "<":
            return left < right
        if lit.pred == "=<":
            return left <= right
        if lit.pred == ">":
            return left > right
        return left >= right


def _unbound_comparison(lit: Lit, width: int) -> bool:
    return any(a >= width for a in lit.args)


def extension_counts(store: Store, table: Table, lit: Lit) -> np.ndarray:
    """How many extensions each row of `table` gets from `lit` (0 = row dropped)."""
    width = table.width
    if lit.is_comparison:
        if _unbound_comparison(lit, width):
            return np.ones(len(table), dtype=np.int64)
        mask = _compare(store, table, lit)
        return (~mask if lit.negated else mask).astype(np.int64)
    bound, bound_cols, free, same = _layout(lit, width)
    index = store.index(lit.key, bound, same)
    if not bound:
        counts = np.full(len(table), index.size, dtype=np.int64)
    else:
        counts = index.match_counts([table.cols[c] for c in bound_cols], len(table))
    if lit.negated:
        return (counts == 0).astype(np.int64)
    return counts.astype(np.int64, copy=False)


# Cells (candidates x bindings) scored at once; bounds the memory of a batch.
BATCH_CELLS = 1 << 21


def iter_batch_counts(
    store: Store, cols: np.ndarray, key: Key, bound: tuple[int, ...], feeds: np.ndarray
):
    """`extension_counts` of many positive literals of `key` with new variables at every
    position but `bound`, in chunks.

    `cols` holds the table's columns stacked (width x n), `feeds` one row per
    literal: the variables at its bound positions. Yields `(slice of literals,
    counts)` with counts an (m, n) array; chunks keep m * n under a fixed
    number of cells.
    """
    index = store.index(key, bound, ())
    n = cols.shape[1]
    step = max(1, BATCH_CELLS // max(n, 1))
    if len(bound) == 1:
        # Each literal looks up one of the table's columns: look each column used up once.
        used, where = np.unique(feeds[:, 0], return_inverse=True)
        by_var = index.match_counts([cols[used]], len(used))
        for lo in range(0, len(feeds), step):
            yield slice(lo, min(lo + step, len(feeds))), by_var[where[lo : lo + step]]
        return
    for lo in range(0, len(feeds), step):
        part = feeds[lo : lo + step]
        if not bound:
            counts = np.full((len(part), n), index.size, dtype=np.int64)
        else:
            counts = index.match_counts([cols[part[:, j]] for j in range(len(bound))], len(part))
        yield slice(lo, lo + len(part)), counts


def existence_only(body: Sequence[Lit], width: int) -> list[bool]:
    """Per literal: are its new variables unused by the literals after it?

    Such a literal only has to hold for some value of them, so `extend` can
    keep each row once instead of once per matching fact (a semi-join).
    """
    widths = []
    for lit in body:
        widths.append(width)
        width += lit.new_vars(width)
    out = []
    for i, lit in enumerate(body):
        new = {a for a in lit.args if a >= widths[i]}
        later = {a for other in body[i + 1 :] for a in other.args}
        out.append(not lit.is_comparison and bool(new) and not (new & later))
    return out


def extend(
    store: Store, table: Table, lit: Lit, exists: bool = False, max_rows: int | None = None
) -> Table:
    """The table after adding `lit`: rows joined with matching facts, new columns appended.

    A negated literal or a comparison only filters rows; `X = Y` with Y new
    copies X's column. With `exists`, rows are kept once when some fact
    matches and the new columns are placeholders (-1): for literals whose
    new variables nothing reads. A join that would make more than `max_rows`
    rows raises FoilkitError instead.
    """
    width = table.width
    if lit.is_comparison:
        if _unbound_comparison(lit, width):
            if lit.pred != "=" or lit.negated:
                raise ValueError(f"comparison {lit} needs its variables bound")
            out = Table(table.cols, len(table), table.origin)
            if len(lit.args) == 1:
                ident = store.symbols.intern(lit.const)
                out.cols.append(np.full(len(table), ident, dtype=np.int64))
            else:
                a, b = lit.args
                out.cols.append(table.cols[min(a, b)].copy())
            return out
        mask = _compare(store, table, lit)
        return table.take(~mask if lit.negated else mask)
    bound, bound_cols, free, same = _layout(lit, width)
    index = store.index(lit.key, bound, same)
    cols = [table.cols[c] for c in bound_cols]
    if lit.negated or exists or max_rows is not None:
        counts = (
            index.match_counts(cols, len(table)) if bound
            else np.full(len(table), index.size, dtype=np.int64)
        )
    if lit.negated:
        return table.take(counts == 0)
    if exists:
        out = table.take(counts > 0)
        out.cols += [np.full(len(out), -1, dtype=np.int64) for _ in free]
        return out
    if max_rows is not None and int(counts.sum()) > max_rows:
        raise FoilkitError(
            f"literal {lit.pred}/{len(lit.args)} would join {len(table)} bindings into "
            f"{int(counts.sum())} rows, over the limit of {max_rows}"
        )
    # The index's output columns are the positions not bound, in order.
    outputs = [p for p in range(len(lit.args)) if p not in bound]
    rows, found = index.matches(cols, len(table), [p in free for p in outputs])
    out = table.take(rows)
    for pos in free:
        out.cols.append(found[outputs.index(pos)])
    return out


def covered_examples(table: Table, n_examples: int) -> np.ndarray:
    """Boolean per example: does it keep at least one binding?"""
    out = np.zeros(n_examples, dtype=bool)
    out[table.origin] = True
    return out


# Example flags (bytes) of the clause coverages a Store remembers; the oldest go first.
_COVERS_KEPT = 1 << 24


def _digest(store: Store, tuples: np.ndarray) -> bytes:
    last = store._digest
    if last is not None and last[0] is tuples:
        return last[1]
    digest = hashlib.sha1(tuples.data, usedforsecurity=False).digest()
    # Only an array that owns its data and is read-only cannot change under the digest.
    if not tuples.flags.writeable and tuples.base is None:
        store._digest = (tuples, digest)
    return digest


# Rows of a coverage table past which it is cut to its distinct bindings of the variables
# the later literals read. Without it a chain of joins counts every path: five edge/2
# literals over a 300-node DAG's 40,000 examples took 1.9 GB (bench.limits' dag300).
_DISTINCT_ROWS = 1 << 20


def _distinct_bindings(table: Table, needed: list[int]) -> Table:
    """One row per distinct (example, `needed` variables); the other columns become
    placeholders (-1), as after an existence-only literal: no later literal reads them."""
    rows = unique_rows(np.stack([table.origin, *(table.cols[v] for v in needed)], axis=1))
    cols = [np.full(len(rows), -1, dtype=np.int64) for _ in range(table.width)]
    for i, v in enumerate(needed):
        cols[v] = rows[:, i + 1]
    return Table(cols, len(rows), rows[:, 0])


def body_covers(store: Store, tuples: np.ndarray, body: Sequence[Lit]) -> np.ndarray:
    """Boolean per example tuple: does the clause body hold for it?"""
    tuples = np.ascontiguousarray(tuples, dtype=np.int64)
    key = (tuple(body), tuples.shape, _digest(store, tuples), store.radix)
    known = store._covers.get(key)
    if known is not None:
        return known.copy()
    table = Table.start(tuples)
    for i, (lit, exists) in enumerate(zip(body, existence_only(body, table.width),
                                          strict=True)):
        if not len(table):
            break
        table = extend(store, table, lit, exists)
        if len(table) > _DISTINCT_ROWS:
            later = {a for other in body[i + 1 :] for a in other.args}
            table = _distinct_bindings(table, sorted(a for a in later if a < table.width))
    covered = covered_examples(table, len(tuples))
    kept = sum(v.size for v in store._covers.values())
    while store._covers and kept + covered.size > _COVERS_KEPT:
        kept -= store._covers.pop(next(iter(store._covers))).size
    if covered.size <= _COVERS_KEPT:
        store._covers[key] = covered.copy()
    return covered
