"""Binding tables: FOIL's tuple sets as numpy columns, joined literal by literal.

A `Table` holds one row per partial binding of the clause variables
0..width-1 (one int64 column per variable, values are symbol ids) and, per
row, the index of the example it extends (`origin`). Adding a body literal
is a vectorised join of the table against the literal's relation:

- the bound argument positions of the relation are encoded into one integer
  key per row by `RowCodec`, sorted once per (relation, bound positions) and
  cached;
- the table's bound columns are encoded the same way and looked up with one
  `searchsorted`, which gives each row's number of matching facts.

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
from .factbase import FactBase, unique_rows
from .keysets import RowCodec

Key = tuple[str, int]
COMPARE_OPS = ("=", "\\=", "<", "=<", ">", ">=")
# Largest key space given a direct-address table (two int32 arrays of this length).
_DENSE_LIMIT = 1 << 23
# Looked-up rows, times this, that pay for filling a direct-address table of the key space.
_DENSE_PAYBACK = 4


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


class Table:
    """Partial bindings: `cols[v][i]` is variable v's symbol id in row i."""

    __slots__ = ("cols", "origin")

    def __init__(self, cols: Sequence[np.ndarray], origin: np.ndarray) -> None:
        self.cols = list(cols)
        self.origin = origin

    @classmethod
    def start(cls, tuples: np.ndarray) -> Table:
        """One row per example tuple (an (n, k) id array); origin is the row number."""
        tuples = np.asarray(tuples, dtype=np.int64)
        if tuples.ndim != 2:
            tuples = tuples.reshape(len(tuples), -1)
        return cls([tuples[:, i].copy() for i in range(tuples.shape[1])], np.arange(len(tuples)))

    @property
    def width(self) -> int:
        return len(self.cols)

    def __len__(self) -> int:
        return len(self.origin)

    def take(self, rows: np.ndarray) -> Table:
        """The table restricted to `rows` (indices or a boolean mask)."""
        return Table([c[rows] for c in self.cols], self.origin[rows])

    def select_origins(self, keep: np.ndarray) -> Table:
        """Rows whose example is flagged in the boolean array `keep` (per example)."""
        return self.take(keep[self.origin])


class Probe:
    """One relation sorted on the integer key (`RowCodec`) of some argument positions."""

    __slots__ = ("rows", "order", "keys", "starts", "counts", "codec", "bound", "dense",
                 "space", "probed")

    def __init__(self, rows: np.ndarray, bound: tuple[int, ...], radix: int) -> None:
        self.rows = rows
        self.bound = bound
        self.dense = None
        self.space = 0
        self.probed = 0
        # Exact: the dense tables below span radix**len(bound) keys, not a power of two.
        self.codec = RowCodec(len(bound), radix, exact=True)
        if not bound:
            self.order = np.arange(len(rows))
            self.keys = self.starts = self.counts = np.empty(0, dtype=np.int64)
            return
        keys = self.codec.encode([rows[:, p] for p in bound])
        self.order = np.argsort(keys, kind="stable")
        sorted_keys = keys[self.order]
        if len(sorted_keys):
            first = np.ones(len(sorted_keys), dtype=bool)
            first[1:] = sorted_keys[1:] != sorted_keys[:-1]
            self.starts = np.flatnonzero(first)
            self.keys = sorted_keys[self.starts]
            self.counts = np.diff(np.append(self.starts, len(sorted_keys)))
        else:
            self.starts = self.keys = self.counts = np.empty(0, dtype=np.int64)
        space = self.codec.space_below(radix)
        if space is not None and space <= _DENSE_LIMIT and len(rows) < (1 << 31):
            self.space = space

    def _densify(self) -> None:
        counts = np.zeros(self.space, dtype=np.int32)
        starts = np.zeros(self.space, dtype=np.int32)
        counts[self.keys] = self.counts
        starts[self.keys] = self.starts
        self.dense = (counts, starts)

    def _keys(self, cols: Sequence[np.ndarray], radix: int) -> np.ndarray:
        # The table's ids are below the radix; rows with an interned prefix that no
        # fact has get -1, which matches no key.
        keys = self.codec.lookup_keys(cols)
        # A direct-address table replaces the binary search once enough rows have been
        # looked up to pay for filling it (a relation the learner keeps replacing,
        # such as the target's, seldom gets there).
        if self.dense is None and self.space:
            self.probed += keys.size
            if self.probed * _DENSE_PAYBACK >= self.space:
                self._densify()
        return keys

    def count(self, cols: Sequence[np.ndarray], radix: int) -> np.ndarray:
        """How many facts match each table row (int32 or int64)."""
        keys = self._keys(cols, radix)
        if self.dense is not None:
            return self.dense[0][keys]
        if not len(self.keys):
            return np.zeros(keys.shape, dtype=np.int64)
        pos = np.searchsorted(self.keys, keys)
        np.minimum(pos, len(self.keys) - 1, out=pos)
        return np.where(self.keys[pos] == keys, self.counts[pos], 0)

    def lookup(self, cols: Sequence[np.ndarray], radix: int) -> tuple[np.ndarray, np.ndarray]:
        """(count, first sorted position) of the facts matching each table row."""
        keys = self._keys(cols, radix)
        if self.dense is not None:
            return (
                self.dense[0][keys].astype(np.int64, copy=False),
                self.dense[1][keys].astype(np.int64, copy=False),
            )
        if not len(self.keys):
            zero = np.zeros(keys.shape, dtype=np.int64)
            return zero, zero
        pos = np.searchsorted(self.keys, keys)
        np.minimum(pos, len(self.keys) - 1, out=pos)
        found = self.keys[pos] == keys
        return np.where(found, self.counts[pos], 0), self.starts[pos]


class Store:
    """The relations a clause body is evaluated against.

    Wraps a FactBase; `set_rows` overrides one relation (the learner puts the
    target's positive examples there as FOIL's partial definition).
    """

    def __init__(self, facts: FactBase) -> None:
        self.facts = facts
        self.symbols = facts.symbols
        self._override: dict[Key, np.ndarray] = {}
        self._probes: dict[tuple, Probe] = {}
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
        self._probes = {k: v for k, v in self._probes.items() if k[0] != key}
        self._covers = {
            k: v for k, v in self._covers.items()
            if not any(lit.key == key and not lit.is_comparison for lit in k[0])
        }

    def probe(self, key: Key, bound: tuple[int, ...], same: tuple[tuple[int, int], ...]):
        """The relation sorted on `bound` positions, rows filtered to `same` pairs equal."""
        cache_key = (key, bound, same, self.radix)
        probe = self._probes.get(cache_key)
        external = self.facts.externals.get(key) if key not in self._override else None
        if probe is None and external is not None:
            # Rows an outside engine computes as they are probed (foilkit/datalog/external.py).
            probe = self._probes[cache_key] = external.probe(bound, same, self.radix)
        elif probe is None:
            rows = self.rows(key)
            for i, j in same:
                rows = rows[rows[:, i] == rows[:, j]]
            probe = self._probes[cache_key] = Probe(rows, bound, self.radix)
        return probe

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
    probe = store.probe(lit.key, bound, same)
    if not bound:
        counts = np.full(len(table), len(probe.rows), dtype=np.int64)
    else:
        counts = probe.count([table.cols[c] for c in bound_cols], store.radix)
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
    probe = store.probe(key, bound, ())
    n = cols.shape[1]
    step = max(1, BATCH_CELLS // max(n, 1))
    if len(bound) == 1:
        # Each literal looks up one of the table's columns: look each column used up once.
        used, where = np.unique(feeds[:, 0], return_inverse=True)
        by_var = probe.count([cols[used]], store.radix)
        for lo in range(0, len(feeds), step):
            yield slice(lo, min(lo + step, len(feeds))), by_var[where[lo : lo + step]]
        return
    for lo in range(0, len(feeds), step):
        part = feeds[lo : lo + step]
        if not bound:
            counts = np.full((len(part), n), len(probe.rows), dtype=np.int64)
        else:
            counts = probe.count([cols[part[:, j]] for j in range(len(bound))], store.radix)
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
            out = Table(table.cols, table.origin)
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
    probe = store.probe(lit.key, bound, same)
    if not bound:
        counts = np.full(len(table), len(probe.rows), dtype=np.int64)
        lo = np.zeros(len(table), dtype=np.int64)
        starts = np.zeros(len(table), dtype=np.int64)
    else:
        counts, lo = probe.lookup([table.cols[c] for c in bound_cols], store.radix)
        starts = lo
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
    rows = np.repeat(np.arange(len(table)), counts)
    if not free:
        return table.take(rows)
    # Row i's k-th extension is fact starts[i] + k; k counts up from each row's first.
    first = np.repeat(starts - (np.cumsum(counts) - counts), counts)
    facts = probe.order[first + np.arange(len(rows))]
    out = table.take(rows)
    for pos in free:
        out.cols.append(probe.rows[facts, pos])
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
    return Table(cols, rows[:, 0])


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
