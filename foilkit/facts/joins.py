"""Binding tables and the vectorised joins that extend them.

A `Table` holds one column of constant ids per bound variable and one row per
partial binding of a rule body. Joining it with a relation looks up each row's
key (the bound arguments, packed into one int64 by `RowCodec`) in a
`KeyedIndex`: the relation's matching rows sorted by key, probed with
`searchsorted`. The index grows by sorted runs merged in a geometric
(log-structured) pattern, so a relation that gains a delta per iteration is
never re-sorted whole.

    >>> import numpy as np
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

from .factbase import unique_values
from .keysets import RowCodec

_EMPTY = np.empty(0, dtype=np.int64)
_CSR_MIN = 1 << 16
#: The probe key of a table row that no indexed row can match (above every key).
_NO_MATCH = np.iinfo(np.int64).max


class Table:
    """Columns of ids, one per bound variable slot, all of length `n`.

    A slot no later step reads holds None: joins do not carry dead columns.
    """

    __slots__ = ("cols", "n")

    def __init__(self, cols: list[np.ndarray], n: int) -> None:
        self.cols = cols
        self.n = n

    @classmethod
    def unit(cls) -> Table:
        """One empty binding: the table before any literal."""
        return cls([], 1)

    def take(self, rows: np.ndarray) -> Table:
        return Table([None if c is None else c[rows] for c in self.cols], len(rows))

    def slice(self, start: int, stop: int) -> Table:
        """Rows `start:stop` (views, no copy)."""
        return Table([None if c is None else c[start:stop] for c in self.cols], stop - start)

    def keep(self, mask: np.ndarray) -> Table:
        if mask.all():
            return self
        return self.take(np.flatnonzero(mask))


class Pattern:
    """How one body atom meets a relation.

    `consts`: (position, id) that must match; `same`: position pairs that must
    be equal (a variable repeated inside the atom); `keys`: positions looked
    up from the table's bound variables; `out`: positions whose values the
    join adds to the table (the atom's new variables). Patterns are equal
    (and hash) by these four, so indexes can be shared per pattern.
    """

    __slots__ = ("consts", "same", "keys", "out", "_id")

    def __init__(
        self,
        consts: tuple[tuple[int, int], ...] = (),
        same: tuple[tuple[int, int], ...] = (),
        keys: tuple[int, ...] = (),
        out: tuple[int, ...] = (),
    ) -> None:
        self.consts, self.same, self.keys, self.out = consts, same, keys, out
        self._id = (consts, same, keys, out)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Pattern) and self._id == other._id

    def __hash__(self) -> int:
        return hash(self._id)

    def __repr__(self) -> str:
        return f"Pattern(consts={self.consts}, same={self.same}, keys={self.keys}, out={self.out})"

    def select(self, rows: np.ndarray) -> np.ndarray:
        mask = None
        for pos, ident in self.consts:
            hit = rows[:, pos] == ident
            mask = hit if mask is None else mask & hit
        for a, b in self.same:
            hit = rows[:, a] == rows[:, b]
            mask = hit if mask is None else mask & hit
        return rows if mask is None else rows[mask]


class _Run:
    """Keys in sorted order with the matching rows' output columns; small dense key
    ranges also get direct offsets (CSR) instead of binary search, and then the
    sorted keys themselves are not kept (the offsets say them)."""

    __slots__ = ("keys", "size", "cols", "offsets", "distinct", "most", "where", "_lo", "_hi")

    def __init__(
        self, keys: np.ndarray, cols: Sequence[np.ndarray], presorted: bool = False, span: int = 0
    ) -> None:
        if presorted:
            self.cols = list(cols)
        else:
            # The unstable (SIMD) sort is the fastest: the order among equal keys means
            # nothing here.
            order = np.argsort(keys)
            keys = keys[order]
            self.cols = [c[order] for c in cols]
        self.size = len(keys)
        change = keys[1:] != keys[:-1]
        #: Every key at most once (a functional lookup): matches need no expansion.
        self.distinct = len(keys) < 2 or bool(change.all())
        #: The most rows one key matches.
        self.most = min(len(keys), 1) if self.distinct else int(np.diff(
            np.flatnonzero(np.concatenate(([True], change, [True])))
        ).max())
        self.offsets = None
        #: With distinct keys and offsets: the position of each key, -1 if absent (the
        #: last entry, where probes past the end clip to, is -1 too).
        self.where = None
        #: The sorted keys, None when the offsets stand for them.
        self.keys = keys
        # Offsets cost 8 bytes per possible key: worth it when the range is small
        # (one-column keys are constant ids, so usually it is), or not above the
        # `span` of a caller that probes as many keys.
        if len(keys) and 0 <= keys[0] and keys[-1] <= max(4 * len(keys), _CSR_MIN, span):
            top = int(keys[-1]) + 1
            offsets = np.empty(top + 2, dtype=np.int64)
            offsets[: top + 1] = np.searchsorted(keys, np.arange(top + 1))
            offsets[top + 1] = len(keys)
            self.offsets = offsets
            self._lo, self._hi = offsets[:-1], offsets[1:]
            if self.distinct:
                self.where = np.full(top + 1, -1, dtype=np.int64)
                self.where[keys] = np.arange(len(keys))
            self.keys = None

    def sorted_keys(self) -> np.ndarray:
        if self.keys is not None:
            return self.keys
        return np.repeat(np.arange(len(self.offsets) - 1), np.diff(self.offsets))

    def bounds(self, probe: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """For each probe key (never negative), the slice [lo, hi) of equal keys."""
        if self.offsets is None:
            return (
                np.searchsorted(self.keys, probe, side="left"),
                np.searchsorted(self.keys, probe, side="right"),
            )
        # Keys past the end clip to the last offsets, the empty slice at the top.
        return self._lo.take(probe, mode="clip"), self._hi.take(probe, mode="clip")


def _merge(older: _Run, newer: _Run) -> _Run:
    """One run of the rows of two: each newer row is placed after the older rows of
    its key (a binary search of sorted keys), so nothing is sorted again and the
    merged columns are written once, in place."""
    old_keys, new_keys = older.sorted_keys(), newer.sorted_keys()
    at = np.searchsorted(old_keys, new_keys, side="right")
    at += np.arange(len(new_keys))
    rest = np.ones(len(old_keys) + len(new_keys), dtype=bool)
    rest[at] = False

    def woven(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        out = np.empty(len(rest), dtype=a.dtype)
        out[at] = b
        out[rest] = a
        return out

    keys = woven(old_keys, new_keys)
    del old_keys, new_keys
    cols = [woven(a, b) for a, b in zip(older.cols, newer.cols, strict=True)]
    return _Run(keys, cols, presorted=True)


class KeyedIndex:
    """The rows of a relation that fit `pattern`, sorted on its key positions."""

    def __init__(self, pattern: Pattern, radix: int) -> None:
        self.pattern = pattern
        self.codec = RowCodec(len(pattern.keys), radix)
        self.runs: list[_Run] = []
        self.size = 0
        #: How many chunks of the owning relation are indexed (kept by the owner).
        self.consumed = 0

    def _row_keys(self, rows: np.ndarray) -> np.ndarray:
        keys = self.pattern.keys
        if not keys:
            return np.zeros(len(rows), dtype=np.int64)
        return self.codec.encode([rows[:, p] for p in keys])

    def probe_keys(self, cols: Sequence[np.ndarray], n: int) -> np.ndarray:
        """Keys of table rows, `_NO_MATCH` where no indexed row can match."""
        if not cols:
            return np.zeros(n, dtype=np.int64)
        if len(cols) == 1:
            # Symbol ids, never negative, their own keys.
            return self.codec.lookup_keys(cols)
        cols = list(cols)
        outside = None
        for c in cols:
            over = c >= self.codec.radix
            if over.any():
                outside = over if outside is None else outside | over
        if outside is not None:
            cols = [np.where(outside, 0, c) for c in cols]
        keys = self.codec.lookup_keys(cols)
        keys[keys < 0] = _NO_MATCH
        if outside is not None:
            keys[outside] = _NO_MATCH
        return keys

    def fits(self, rows: np.ndarray) -> bool:
        """Whether every id of `rows` is below this index's radix."""
        # One column is keyed by its id, whatever the radix.
        return self.codec.arity < 2 or not len(rows) or int(rows.max()) < self.codec.radix

    def extend(self, rows: np.ndarray) -> None:
        rows = self.pattern.select(rows)
        if not len(rows):
            return
        self.runs.append(_Run(self._row_keys(rows), [rows[:, p] for p in self.pattern.out]))
        self.size += len(rows)
        # Merge while the newer run is at least half the older: O(log n) runs, each
        # row merged O(log n) times.
        while len(self.runs) > 1 and 2 * self.runs[-1].size >= self.runs[-2].size:
            newer = self.runs.pop()
            self.runs.append(_merge(self.runs.pop(), newer))

    def lookup(
        self, keys: np.ndarray, wanted: Sequence[bool] | None = None
    ) -> tuple[np.ndarray, list[np.ndarray | None]]:
        """(table row, output columns) of every match of `keys`; output columns not
        `wanted` come back as None."""
        reps, outs = [], []
        for run in self.runs:
            if run.where is not None:
                pos = run.where.take(keys, mode="clip")
                rep = (pos >= 0).nonzero()[0]
                if not len(rep):
                    continue
                pos = pos[rep]
            else:
                lo, hi = run.bounds(keys)
                if run.distinct:
                    rep = (hi > lo).nonzero()[0]
                    if not len(rep):
                        continue
                    pos = lo[rep]
                else:
                    counts = hi - lo
                    hits = counts.nonzero()[0]
                    if not len(hits):
                        continue
                    counts = counts[hits]
                    rep = np.repeat(hits, counts)
                    starts = np.cumsum(counts) - counts
                    pos = np.arange(len(rep)) + np.repeat(lo[hits] - starts, counts)
            reps.append(rep)
            if wanted is None:
                outs.append([c[pos] for c in run.cols])
            else:
                outs.append([c[pos] if w else None for c, w in zip(run.cols, wanted, strict=True)])
        if not reps:
            return _EMPTY, [_EMPTY for _ in self.pattern.out]
        if len(reps) == 1:
            return reps[0], outs[0]
        return np.concatenate(reps), [
            None if cs[0] is None else np.concatenate(cs) for cs in zip(*outs, strict=True)
        ]

    @property
    def most(self) -> int:
        """An upper bound of the rows one probe key matches."""
        return sum(run.most for run in self.runs)

    def counts(self, keys: np.ndarray) -> np.ndarray:
        """How many indexed rows each probe key matches."""
        total = np.zeros(len(keys), dtype=np.int64)
        for run in self.runs:
            if run.where is not None:
                total += run.where.take(keys, mode="clip") >= 0
            else:
                lo, hi = run.bounds(keys)
                total += hi - lo
        return total

    def contains(self, keys: np.ndarray) -> np.ndarray:
        """Mask of the keys that match at least one indexed row."""
        found = np.zeros(len(keys), dtype=bool)
        for run in self.runs:
            if run.where is not None:
                found |= run.where.take(keys, mode="clip") >= 0
                continue
            lo, hi = run.bounds(keys)
            found |= hi > lo
        return found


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
    run = _Run(probe, [np.arange(table.n)], span=len(rows))
    order = run.cols[0]
    lo, hi = run.bounds(index._row_keys(rows))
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
        return table if index.size == 0 else table.take(_EMPTY)
    keys = index.probe_keys([table.cols[s] for s in key_slots], table.n)
    return table.keep(~index.contains(keys))
