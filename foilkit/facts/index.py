"""The kernel's index: the rows of a relation that fit a body atom, sorted on the
integer key (`RowCodec`) of its bound positions.

`KeyedIndex` serves the Datalog engine's joins and the learner's binding
tables alike. It is probed through direct-address tables where the key range
is small, else by binary search, and grows by sorted runs merged in a
geometric (log-structured) pattern, so a relation that gains a delta per
iteration is never re-sorted whole.

    >>> import numpy as np
    >>> index = KeyedIndex(Pattern(keys=(0,), out=(1,)), radix=8)
    >>> index.extend(np.array([[1, 2], [2, 3], [2, 4]]))
    >>> rows, (out,) = index.lookup(index.probe_keys([np.array([2, 1])], 2))
    >>> rows.tolist(), out.tolist()
    ([0, 0, 1], [3, 4, 2])
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .codec import RowCodec

_EMPTY = np.empty(0, dtype=np.int64)
_CSR_MIN = 1 << 16
#: Largest key space a static index fills direct-address tables for (8-12 bytes a key).
_DENSE_LIMIT = 1 << 23
#: Keys looked up, times this, that pay for filling direct-address tables of the space.
_DENSE_PAYBACK = 4
#: The probe key of a table row that no indexed row can match (above every key).
_NO_MATCH = np.iinfo(np.int64).max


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


class Run:
    """Keys in sorted order with the matching rows' output columns.

    Small key ranges get direct-address tables (each key's first position and
    row count, or for distinct keys its position) instead of binary search, and
    then the sorted keys themselves are not kept (the tables say them). A run
    given a key `space` gets them over the whole space once enough keys have
    been looked up to pay for filling them: the learner probes one relation
    again and again, many times its size.
    """

    __slots__ = ("keys", "size", "cols", "distinct", "most", "where", "lo", "count", "space",
                 "probed")

    def __init__(
        self,
        keys: np.ndarray,
        cols: Sequence[np.ndarray],
        presorted: bool = False,
        span: int = 0,
        space: int = 0,
        stable: bool = False,
    ) -> None:
        if presorted:
            self.cols = list(cols)
        else:
            # The unstable (SIMD) sort is the fastest where the order among equal keys
            # means nothing; `stable` keeps the rows' order (the learner's binding tables
            # list a row's extensions in the relation's order).
            order = np.argsort(keys, kind="stable" if stable else None)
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
        #: The sorted keys, None when the direct-address tables stand for them.
        self.keys = keys
        #: Direct-address tables: with distinct keys `where` (the position of each key,
        #: -1 if absent), else `lo` and `count` (its first position and its rows). Their
        #: last entry, where probes past the end clip to, is an absent key.
        self.where = self.lo = self.count = None
        self.space = space
        self.probed = 0
        # The tables cost 8-12 bytes per possible key: worth it when the range is small
        # (one-column keys are constant ids, so usually it is), or not above the
        # `span` of a caller that probes as many keys.
        if len(keys) and 0 <= keys[0] and keys[-1] <= max(4 * len(keys), _CSR_MIN, span):
            self._address(int(keys[-1]) + 1, change)

    def _address(self, top: int, change: np.ndarray | None = None) -> None:
        """Fill the direct-address tables for keys below `top`."""
        keys = self.keys
        if change is None:
            change = keys[1:] != keys[:-1]
        starts = np.flatnonzero(np.concatenate(([True], change))) if len(keys) else keys
        # Positions stay int64: numpy converts any other index array before each gather.
        # Counts are only read, and int32 halves the table the learner reads most.
        if self.distinct:
            self.where = np.full(top + 1, -1, dtype=np.int64)
            self.where[keys] = np.arange(len(keys))
        else:
            self.lo = np.zeros(top + 1, dtype=np.int64)
            self.count = np.zeros(top + 1, dtype=np.int32 if self.size < (1 << 31) else np.int64)
            self.lo[keys[starts]] = starts
            self.count[keys[starts]] = np.diff(np.append(starts, len(keys)))
        self.keys = None

    def _probing(self, n: int) -> None:
        """Count `n` keys looked up by binary search; fill the tables once they pay."""
        if self.space and self.keys is not None:
            self.probed += n
            if self.probed * _DENSE_PAYBACK >= self.space:
                self._address(self.space)

    def _search(self, probe: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return (
            np.searchsorted(self.keys, probe, side="left"),
            np.searchsorted(self.keys, probe, side="right"),
        )

    def sorted_keys(self) -> np.ndarray:
        if self.keys is not None:
            return self.keys
        if self.where is not None:
            return np.flatnonzero(self.where >= 0)
        return np.repeat(np.arange(len(self.count)), self.count)

    def bounds(self, probe: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """For each probe key (never negative), the slice [lo, hi) of equal keys."""
        self._probing(probe.size)
        if self.keys is not None:
            return self._search(probe)
        if self.where is not None:
            # An absent key's slice is [-1, -1): empty, and never read.
            pos = self.where.take(probe, mode="clip")
            return pos, pos + (pos >= 0)
        lo = self.lo.take(probe, mode="clip")
        return lo, lo + self.count.take(probe, mode="clip")

    def positions(self, probe: np.ndarray) -> np.ndarray:
        """With distinct keys: the position of each probe key, -1 where it is absent."""
        self._probing(probe.size)
        if self.where is not None:
            return self.where.take(probe, mode="clip")
        pos = np.searchsorted(self.keys, probe)
        np.minimum(pos, len(self.keys) - 1, out=pos)
        return np.where(self.keys[pos] == probe, pos, -1)

    def counts(self, probe: np.ndarray) -> np.ndarray:
        """How many rows each probe key matches (int32 from the tables, else int64)."""
        if self.distinct:
            return (self.positions(probe) >= 0).astype(np.int32)
        self._probing(probe.size)
        if self.count is not None:
            return self.count.take(probe, mode="clip")
        lo, hi = self._search(probe)
        return hi - lo


def _merge(older: Run, newer: Run) -> Run:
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
    return Run(keys, cols, presorted=True)


class KeyedIndex:
    """The rows of a relation that fit `pattern`, sorted on its key positions.

    A `static` index is built once and probed many times (the learner's binding
    tables probe each relation for every candidate literal): rows of one key
    keep their order, and its run fills direct-address tables over the whole key
    space, where that is at most `_DENSE_LIMIT` keys, once lookups pay for them.
    """

    def __init__(self, pattern: Pattern, radix: int, static: bool = False) -> None:
        self.pattern = pattern
        # Static: keys in the radix itself, so that the tables span radix**width keys.
        self.codec = RowCodec(len(pattern.keys), radix, exact=static)
        self.static = static
        space = self.codec.space_below(radix) if static else None
        self._space = space if space is not None and space <= _DENSE_LIMIT else 0
        self.runs: list[Run] = []
        self.size = 0
        #: How many chunks of the owning relation are indexed (kept by the owner).
        self.consumed = 0

    def row_keys(self, rows: np.ndarray) -> np.ndarray:
        keys = self.pattern.keys
        if not keys:
            return np.zeros(len(rows), dtype=np.int64)
        return self.codec.encode([rows[:, p] for p in keys])

    def probe_keys(
        self, cols: Sequence[np.ndarray], n: int, below_radix: bool = False
    ) -> np.ndarray:
        """Keys of table rows, `_NO_MATCH` where no indexed row can match.

        `below_radix` says the caller's ids are all below the radix (the learner's
        are: its symbol table does not grow while it scores), which saves a pass.
        """
        if not cols:
            return np.zeros(n, dtype=np.int64)
        if len(cols) == 1:
            # Symbol ids, never negative, their own keys.
            return self.codec.lookup_keys(cols)
        cols = list(cols)
        outside = None
        for c in () if below_radix else cols:
            over = c >= self.codec.radix
            if over.any():
                outside = over if outside is None else outside | over
        if outside is not None:
            cols = [np.where(outside, 0, c) for c in cols]
        keys = self.codec.lookup_keys(cols)
        if not self.codec.positional:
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
        self.runs.append(Run(self.row_keys(rows), [rows[:, p] for p in self.pattern.out],
                              space=self._space, stable=self.static))
        self.size += len(rows)
        # Merge while the newer run is at least half the older: O(log n) runs, each
        # row merged O(log n) times.
        while len(self.runs) > 1 and 2 * self.runs[-1].size >= self.runs[-2].size:
            newer = self.runs.pop()
            self.runs.append(_merge(self.runs.pop(), newer))

    def lookup(
        self, keys: np.ndarray, wanted: Sequence[bool] | None = None
    ) -> tuple[np.ndarray, list[np.ndarray | None]]:
        """(table row, output columns) of every match of `keys`, by run and then by
        table row; output columns not `wanted` come back as None."""
        reps, outs = [], []
        for run in self.runs:
            if run.distinct:
                pos = run.positions(keys)
                rep = (pos >= 0).nonzero()[0]
                if not len(rep):
                    continue
                pos = pos[rep]
            else:
                lo, hi = run.bounds(keys)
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
        """How many indexed rows each probe key matches (keys of any shape)."""
        if len(self.runs) == 1:
            return self.runs[0].counts(keys)
        total = np.zeros(keys.shape, dtype=np.int64)
        for run in self.runs:
            total += run.counts(keys)
        return total

    def contains(self, keys: np.ndarray) -> np.ndarray:
        """Mask of the keys that match at least one indexed row."""
        found = np.zeros(len(keys), dtype=bool)
        for run in self.runs:
            found |= (run.positions(keys) >= 0) if run.distinct else (run.counts(keys) > 0)
        return found

    def match_counts(self, cols: Sequence[np.ndarray], n: int) -> np.ndarray:
        """`counts` of the `n` rows of `cols` (any shape), ids below the radix."""
        return self.counts(self.probe_keys(cols, n, below_radix=True))

    def matches(
        self, cols: Sequence[np.ndarray], n: int, wanted: Sequence[bool] | None = None
    ) -> tuple[np.ndarray, list[np.ndarray | None]]:
        """`lookup` of the `n` rows of `cols`, ids below the radix."""
        return self.lookup(self.probe_keys(cols, n, below_radix=True), wanted)
