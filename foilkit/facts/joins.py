"""Binding tables and the vectorised joins that extend them.

This is the kernel under both the Datalog engine and the learner. A `Table`
holds one column of constant ids per bound variable and one row per partial
binding of a rule body (a FOIL binding table also the example of each row).
Joining it with a relation looks up each row's key (the bound arguments,
packed into one int64 by `RowCodec`) in a `KeyedIndex` (facts/index.py).

    >>> import numpy as np
    >>> from foilkit.facts.index import KeyedIndex, Pattern
    >>> edge = np.array([[1, 2], [2, 3], [2, 4]])
    >>> index = KeyedIndex(Pattern(keys=(0,), out=(1,)), radix=8)
    >>> index.extend(edge)
    >>> table = Table([np.array([2, 1])], 2)
    >>> joined = join(table, index, key_slots=(0,))
    >>> [c.tolist() for c in joined.cols]
    [[2, 2, 1], [3, 4, 2]]
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .index import KeyedIndex, Run
from .rows import unique_values


class Table:
    """Bindings: `cols[v][i]` is variable slot v's constant id in row i, for `n` rows;
    optionally `origin[i]`, the example row i extends (FOIL's binding tables carry
    it, the Datalog engine's do not).

    A slot no later step reads holds None: joins do not carry dead columns.
    """

    __slots__ = ("cols", "n", "origin")

    def __init__(
        self, cols: Sequence[np.ndarray | None], n: int, origin: np.ndarray | None = None
    ) -> None:
        self.cols = list(cols)
        self.n = n
        self.origin = origin

    @classmethod
    def unit(cls) -> Table:
        """One empty binding: the table before any literal."""
        return cls([], 1)

    @classmethod
    def start(cls, tuples: np.ndarray) -> Table:
        """One row per example tuple (an (n, k) id array); origin is the row number."""
        tuples = np.asarray(tuples, dtype=np.int64)
        if tuples.ndim != 2:
            tuples = tuples.reshape(len(tuples), -1)
        n = len(tuples)
        return cls([tuples[:, i].copy() for i in range(tuples.shape[1])], n, np.arange(n))

    @property
    def width(self) -> int:
        return len(self.cols)

    def __len__(self) -> int:
        return self.n

    def take(self, rows: np.ndarray) -> Table:
        """The table restricted to `rows` (indices or a boolean mask)."""
        cols = [None if c is None else c[rows] for c in self.cols]
        if self.origin is not None:
            origin = self.origin[rows]
            return Table(cols, len(origin), origin)
        return Table(cols, int(np.count_nonzero(rows)) if rows.dtype == bool else len(rows))

    def slice(self, start: int, stop: int) -> Table:
        """Rows `start:stop` (views, no copy)."""
        origin = None if self.origin is None else self.origin[start:stop]
        return Table([None if c is None else c[start:stop] for c in self.cols], stop - start,
                     origin)

    def keep(self, mask: np.ndarray) -> Table:
        if mask.all():
            return self
        return self.take(np.flatnonzero(mask))

    def select_origins(self, keep: np.ndarray) -> Table:
        """Rows whose example is flagged in the boolean array `keep` (per example)."""
        return self.take(keep[self.origin])


#: Table rows whose matches `pieces` counts, at most: a sample stands for the rest.
_SAMPLE = 1 << 14


def pieces(table: Table, index: KeyedIndex, key_slots: Sequence[int], limit: int):
    """Slices of `table` whose joins with `index` give about `limit` rows at most
    each (one row may give more), or None when the whole join stays within it.

    The matches of every k-th row (at most `_SAMPLE` rows) are counted and
    stand for their neighbours: exact counts would cost as much as the join.
    """
    if table.n < 2 or table.n * index.most <= limit:
        return None
    step = -(-table.n // _SAMPLE)
    sample = [table.cols[s][::step] for s in key_slots]
    counts = index.counts(index.probe_keys(sample, len(sample[0]) if sample else table.n))
    ends = np.cumsum(counts) * step
    if not len(ends) or ends[-1] <= limit // 2:
        return None
    cuts = np.searchsorted(ends, np.arange(limit, int(ends[-1]), limit), side="right") * step
    bounds = unique_values(np.concatenate(([0], np.minimum(cuts, table.n), [table.n])))
    return (table.slice(int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:], strict=True))


def join(
    table: Table,
    index: KeyedIndex,
    key_slots: Sequence[int],
    live: Sequence[bool] | None = None,
) -> Table:
    """Extend each binding with every indexed row whose key matches it.

    `live` (one flag per slot of the result) says which columns later steps
    read; the others are not gathered.
    """
    keys = index.probe_keys([table.cols[s] for s in key_slots], table.n)
    width, added = len(table.cols), len(index.pattern.out)
    rep, out = index.lookup(keys, None if live is None else live[width : width + added])
    if live is None:
        cols = [None if c is None else c[rep] for c in table.cols]
    else:
        old = zip(table.cols, live[:width], strict=True)
        cols = [c[rep] if w and c is not None else None for c, w in old]
    cols.extend(out)
    return Table(cols, len(rep))


def scan_join(
    table: Table,
    rows: np.ndarray,
    index: KeyedIndex,
    key_slots: Sequence[int],
    live: Sequence[bool] | None,
    limit: int,
) -> Table | None:
    """`join` for a few bindings and a large relation seen once: the bindings' keys
    are sorted and every row of the relation looks its key up among them, so the
    relation is read once and never sorted. `index` (empty) only lends its codec.
    None when the result would pass `limit` rows (then the caller indexes and cuts).
    """
    rows = index.pattern.select(rows)
    # The bindings, sorted by key (with direct offsets when their keys are ids).
    probe = index.probe_keys([table.cols[s] for s in key_slots], table.n)
    run = Run(probe, [np.arange(table.n)], span=len(rows))
    order = run.cols[0]
    lo, hi = run.bounds(index.row_keys(rows))
    counts = hi - lo
    hits = counts.nonzero()[0]
    counts = counts[hits]
    total = int(counts.sum())
    if total > limit:
        return None
    matched = np.repeat(hits, counts)
    starts = np.cumsum(counts) - counts
    bindings = order[np.arange(total) + np.repeat(lo[hits] - starts, counts)]
    width, out = len(table.cols), index.pattern.out
    wanted = [True] * (width + len(out)) if live is None else live
    cols = [
        c[bindings] if c is not None and wanted[s] else None for s, c in enumerate(table.cols)
    ]
    cols.extend(rows[matched, p] if wanted[width + j] else None for j, p in enumerate(out))
    return Table(cols, total)


def antijoin(table: Table, index: KeyedIndex, key_slots: Sequence[int]) -> Table:
    """Keep the bindings that match no indexed row (negation as failure)."""
    if not key_slots:
        return table if index.size == 0 else table.take(np.empty(0, dtype=np.int64))
    keys = index.probe_keys([table.cols[s] for s in key_slots], table.n)
    return table.keep(~index.contains(keys))
