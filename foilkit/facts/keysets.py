"""Sets of non-negative int64 keys that answer "which of these are new?" in one call.

Derived facts are deduplicated through integer row keys (see `codec.RowCodec`), never
by re-sorting a whole relation. Three layouts share one interface:

- `MarkKeySet` (an int32 mark per possible key: no sort at all) and
  `DenseKeySet` (one bit per possible key), for small key spaces;
- `SortedKeySet`: sorted runs of keys merged as they grow (8 bytes a key), for
  large or unknown spaces;
- `HashKeySet`: open addressing with linear probing, probed for a whole batch at
  once (the `KeyInterner` finds ids through its slots).

`KeySet` picks by the size of the key space, and switches from sorted runs to
the bitmap when the runs would use more memory than it.

    >>> import numpy as np
    >>> ks = KeySet(space=100)
    >>> sorted(ks.add_new(np.array([5, 3, 5, 9])).tolist())
    [3, 5, 9]
    >>> ks.add_new(np.array([9, 10])).tolist()
    [10]
"""

from __future__ import annotations

import numpy as np

_EMPTY = -1
_BITS = np.array([1 << i for i in range(8)], dtype=np.uint8)
_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
#: Hash tables stay at most 1/4 full: linear probing chains grow fast past that.
_LOAD_INVERSE = 4

#: Key spaces up to this size get an int32 mark per key (16 MB at most).
MARKS_MAX = 1 << 22
#: Larger key spaces up to this many bits get a bitmap from the start (32 MB).
DENSE_START = 1 << 28
#: Largest bitmap a hash table may grow into (512 MB), when it is full enough.
DENSE_MAX = 1 << 32


def _unique_with_index(keys: np.ndarray, return_index: bool):
    """Sorted unique keys (and a position of each); plain sorting beats np.unique here."""
    # Batches often arrive sorted (a delta joined along a chain keeps its order): one
    # comparison pass then saves the sort.
    presorted = len(keys) < 2 or bool((keys[1:] >= keys[:-1]).all())
    if presorted:
        order = np.arange(len(keys)) if return_index else None
    elif return_index:
        # Any occurrence of a repeated key will do: the unstable sort is twice as fast.
        order = np.argsort(keys)
        keys = keys[order]
    else:
        keys = np.sort(keys)
    if len(keys) > 1:
        keep = np.empty(len(keys), dtype=bool)
        keep[0] = True
        np.not_equal(keys[1:], keys[:-1], out=keep[1:])
        if not keep.all():
            keys = keys[keep]
            if return_index:
                order = order[keep]
    return keys, (order if return_index else None)


class MarkKeySet:
    """A small int32 per possible key: the fewest operations per batch, no sort.

    0 marks an absent key. A batch writes a distinct negative tag per row into
    the slots of its absent keys; where a key repeats, one write survives, and
    the rows that read back their own tag are the batch's unique new keys. The
    surviving tag then marks the key as present.
    """

    def __init__(self, space: int) -> None:
        self.space = space
        self.mark = np.zeros(space, dtype=np.int32)
        self.count = 0
        self._tags = np.arange(-1, -1025, -1, dtype=np.int32)

    def contains(self, keys: np.ndarray) -> np.ndarray:
        if len(keys) and (keys.min() < 0 or keys.max() >= self.space):
            inside = (keys >= 0) & (keys < self.space)
            found = np.zeros(len(keys), dtype=bool)
            found[inside] = self.mark[keys[inside]] != 0
            return found
        return self.mark[keys] != 0

    def add_new(self, keys: np.ndarray, return_index: bool = False):
        """Insert `keys`; the unique keys that were absent (and a position of each)."""
        fresh = self.mark[keys] == 0
        candidates = keys[fresh]
        if len(candidates) > len(self._tags):
            self._tags = np.arange(-1, -2 * len(candidates) - 1, -1, dtype=np.int32)
        tags = self._tags[: len(candidates)]
        self.mark[candidates] = tags
        won = self.mark[candidates] == tags
        new = candidates[won]
        self.count += len(new)
        if return_index:
            return new, fresh.nonzero()[0][won]
        return new

    def keys(self) -> np.ndarray:
        return np.flatnonzero(self.mark)


class DenseKeySet:
    """A bitmap over `range(space)`."""

    def __init__(self, space: int) -> None:
        self.space = space
        self.bits = np.zeros((space + 7) >> 3, dtype=np.uint8)
        self.count = 0

    def _has(self, keys: np.ndarray) -> np.ndarray:
        return (self.bits[keys >> 3] & _BITS[keys & 7]) != 0

    def contains(self, keys: np.ndarray) -> np.ndarray:
        if len(keys) and (keys.min() < 0 or keys.max() >= self.space):
            inside = (keys >= 0) & (keys < self.space)
            found = np.zeros(len(keys), dtype=bool)
            found[inside] = self._has(keys[inside])
            return found
        return self._has(keys)

    def add_new(self, keys: np.ndarray, return_index: bool = False):
        """Insert `keys`; the sorted unique keys that were absent (and their first positions)."""
        fresh = np.flatnonzero(~self._has(keys))
        new, first = _unique_with_index(keys[fresh], return_index)
        if len(new):
            byte = new >> 3
            starts = np.flatnonzero(np.concatenate(([True], byte[1:] != byte[:-1])))
            self.bits[byte[starts]] |= np.bitwise_or.reduceat(_BITS[new & 7], starts)
            self.count += len(new)
        if return_index:
            return new, fresh[first]
        return new

    def keys(self) -> np.ndarray:
        return np.flatnonzero(np.unpackbits(self.bits, bitorder="little"))


class HashKeySet:
    """Open addressing over a power-of-two table of int64, `-1` marking empty slots."""

    def __init__(self, capacity: int = 1024) -> None:
        self.count = 0
        self._allocate(capacity)

    def _allocate(self, capacity: int) -> None:
        size = 1 << max(10, int(_LOAD_INVERSE * capacity - 1).bit_length())
        self.table = np.full(size, _EMPTY, dtype=np.int64)
        self._mask = size - 1
        self._shift = np.uint64(64 - (size.bit_length() - 1))

    def _slots(self, keys: np.ndarray) -> np.ndarray:
        # Fibonacci hashing: the top bits of key * 2**64/phi spread clustered ids.
        return ((keys.astype(np.uint64) * _GOLDEN) >> self._shift).astype(np.int64)

    def find(self, keys: np.ndarray) -> np.ndarray:
        """The table slot holding each key, -1 where it is absent."""
        found = np.full(len(keys), -1, dtype=np.int64)
        table, mask = self.table, self._mask
        where = np.arange(len(keys))
        slot, probe = self._slots(keys), keys
        while len(where):
            seen = table[slot]
            hit = seen == probe
            found[where[hit]] = slot[hit]
            go = (seen != _EMPTY) & ~hit
            where, slot, probe = where[go], (slot[go] + 1) & mask, probe[go]
        return found

    def contains(self, keys: np.ndarray) -> np.ndarray:
        return self.find(keys) >= 0

    def _insert(self, keys: np.ndarray) -> None:
        """Place unique keys known to be absent."""
        table, mask = self.table, self._mask
        slot, pending = self._slots(keys), keys
        while len(pending):
            free = np.flatnonzero(table[slot] == _EMPTY)
            table[slot[free]] = pending[free]
            # Two keys aimed at one free slot: the write that stuck wins, the other moves on.
            placed = np.zeros(len(pending), dtype=bool)
            placed[free[table[slot[free]] == pending[free]]] = True
            stay = ~placed
            pending, slot = pending[stay], (slot[stay] + 1) & mask

    def add_new(self, keys: np.ndarray, return_index: bool = False):
        """Insert `keys`; the sorted unique keys that were absent (and their first positions)."""
        # Deduplicate the batch before probing: derived batches repeat keys a lot, and a
        # sort is cheaper than a random probe into a large table.
        new, first = _unique_with_index(keys, return_index)
        if self.count:
            fresh = ~self.contains(new)
            new = new[fresh]
            if return_index:
                first = first[fresh]
        if len(new):
            if _LOAD_INVERSE * (self.count + len(new)) > len(self.table):
                old = self.keys()
                self._allocate(self.count + len(new))
                self._insert(old)
            self._insert(new)
            self.count += len(new)
        if return_index:
            return new, first
        return new

    def keys(self) -> np.ndarray:
        return self.table[self.table != _EMPTY]


class SortedKeySet:
    """Sorted runs of unique keys, a newer run merged into the older while it is at
    least half its size (so O(log n) runs, each key merged O(log n) times).

    8 bytes a key, a quarter of a hash table's at load 1/4; a batch is sorted
    once and then probed in order, which keeps the binary searches in cache.
    """

    def __init__(self) -> None:
        self.runs: list[np.ndarray] = []
        self.count = 0

    def contains(self, keys: np.ndarray) -> np.ndarray:
        found = np.zeros(len(keys), dtype=bool)
        for run in self.runs:
            pos = np.searchsorted(run, keys)
            np.minimum(pos, len(run) - 1, out=pos)
            found |= run[pos] == keys
        return found

    def add_new(self, keys: np.ndarray, return_index: bool = False):
        """Insert `keys`; the sorted unique keys that were absent (and a position of each)."""
        new, first = _unique_with_index(keys, return_index)
        # Oldest (largest) run first: each run is probed only with what the others missed.
        for run in self.runs:
            if not len(new):
                break
            pos = np.searchsorted(run, new)
            np.minimum(pos, len(run) - 1, out=pos)
            fresh = run[pos] != new
            if not fresh.all():
                new = new[fresh]
                if return_index:
                    first = first[fresh]
        if len(new):
            # Runs are never written to, but the caller's array may be.
            self.runs.append(new.copy() if np.may_share_memory(new, keys) else new)
            self.count += len(new)
            runs = self.runs
            while len(runs) > 1 and 2 * len(runs[-1]) >= len(runs[-2]):
                newer, older = runs.pop(), runs.pop()
                merged = np.concatenate([older, newer])
                # Two sorted runs: the stable sort (a merge) finds them.
                merged.sort(kind="stable")
                runs.append(merged)
        if return_index:
            return new, first
        return new

    def keys(self) -> np.ndarray:
        return np.concatenate(self.runs) if self.runs else np.empty(0, dtype=np.int64)


class KeySet:
    """Keys in `range(space)` (or any non-negative int64 when `space` is None)."""

    def __init__(self, space: int | None = None) -> None:
        self.space = space
        self._impl: MarkKeySet | DenseKeySet | SortedKeySet
        if space is not None and space <= MARKS_MAX:
            self._impl = MarkKeySet(space)
        elif space is not None and space <= DENSE_START:
            self._impl = DenseKeySet(space)
        else:
            self._impl = SortedKeySet()

    def __len__(self) -> int:
        return self._impl.count

    @property
    def dense(self) -> bool:
        return not isinstance(self._impl, SortedKeySet)

    def contains(self, keys: np.ndarray) -> np.ndarray:
        return self._impl.contains(keys)

    def add_new(self, keys: np.ndarray, return_index: bool = False):
        """Insert `keys`; return the unique keys that were not there before (sorted,
        except from the small-space `MarkKeySet`).

        With `return_index`, also the position in `keys` of one occurrence of each.
        """
        out = self._impl.add_new(np.asarray(keys, dtype=np.int64), return_index)
        impl = self._impl
        # A sorted key costs 64 bits: past space/64 keys the bitmap is smaller.
        if (
            isinstance(impl, SortedKeySet)
            and self.space is not None
            and self.space <= DENSE_MAX
            and impl.count * 64 > self.space
        ):
            dense = DenseKeySet(self.space)
            dense.add_new(impl.keys())
            self._impl = dense
        return out


class KeyInterner:
    """Dense ids 0, 1, 2, ... for int64 keys; a key keeps its id once given."""

    def __init__(self) -> None:
        self._set = HashKeySet()
        self._ids = np.empty(len(self._set.table), dtype=np.int64)

    def __len__(self) -> int:
        return self._set.count

    def ids(self, keys: np.ndarray, insert: bool = True) -> np.ndarray:
        """Id of each key; unseen keys get new ids, or -1 when `insert` is False.

        Negative keys (unknown rows from an earlier fold) stay -1.
        """
        unique, inverse = np.unique(keys, return_inverse=True)
        if len(unique) and unique[0] < 0:
            out = np.full(len(keys), -1, dtype=np.int64)
            valid = keys >= 0
            out[valid] = self.ids(keys[valid], insert)
            return out
        slots = self._set.find(unique)
        out = np.full(len(unique), -1, dtype=np.int64)
        known = slots >= 0
        out[known] = self._ids[slots[known]]
        if insert and not known.all():
            fresh = unique[~known]
            start = self._set.count
            size = len(self._set.table)
            old_keys = self._set.keys()
            old_ids = self._ids[self._set.find(old_keys)] if len(self._set.table) else old_keys
            self._set.add_new(fresh)
            if len(self._set.table) != size:
                self._ids = np.empty(len(self._set.table), dtype=np.int64)
                self._ids[self._set.find(old_keys)] = old_ids
            new_ids = np.arange(start, start + len(fresh), dtype=np.int64)
            self._ids[self._set.find(fresh)] = new_ids
            out[~known] = new_ids
        return out[inverse]
