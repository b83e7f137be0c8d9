"""The row codec: one int64 key per row of symbol ids, for every table, index and
row set of the kernel (packed in a radix where the row fits 62 bits, folded
through interned prefixes where it does not).

    >>> import numpy as np
    >>> RowCodec(2, 10, exact=True).encode_rows(np.array([[1, 2], [3, 4]])).tolist()
    [12, 34]
"""

from __future__ import annotations

import numpy as np

from .keysets import KeyInterner

#: Interned prefixes of wide rows are assumed to stay below 2**31 distinct values.
_PREFIX_BITS = 31
_KEY_BITS = 62


class RowCodec:
    """One int64 key per row of ids below `radix`, equal keys for equal rows.

    The radix is rounded up to a power of two so that keys are packed and
    unpacked with shifts. Rows whose radix**arity fits in 62 bits get a
    positional (decodable) key; wider rows are folded group by group through
    interned prefixes. A row of one column is keyed by its id, whatever the radix.
    With `exact`, positional keys use the radix itself (multiplied in, divided
    out): a key space up to 2**arity times smaller, for direct-address tables
    over it.

        >>> import numpy as np
        >>> codec = RowCodec(2, 10)
        >>> keys = codec.encode([np.array([1, 2]), np.array([3, 4])])
        >>> codec.radix, keys.tolist(), codec.decode(keys).tolist()
        (16, [19, 36], [[1, 3], [2, 4]])
    """

    def __init__(self, arity: int, radix: int, exact: bool = False) -> None:
        self.arity = arity
        self.bits = max(1, int(radix - 1).bit_length())
        self.radix = 1 << self.bits
        groups: list[list[int]] = []
        column = 0
        while column < arity:
            width = 0 if not groups else _PREFIX_BITS
            group: list[int] = []
            while column < arity and (not group or width + self.bits <= _KEY_BITS):
                width += self.bits
                group.append(column)
                column += 1
            groups.append(group)
        self.groups = groups
        self._interners = [KeyInterner() for _ in groups[1:]]
        self.positional = len(groups) <= 1
        # Shift of each column inside a positional key (first column highest).
        self._shifts = [self.bits * (arity - 1 - c) for c in range(arity)]
        self.exact = exact and arity > 1 and radix**arity < (1 << _KEY_BITS)
        if self.exact:
            self.radix = radix
            self.groups, self._interners, self.positional = [list(range(arity))], [], True

    @property
    def decodable(self) -> bool:
        return self.positional

    @property
    def space(self) -> int | None:
        """Number of possible keys, None when keys are interned (not positional)."""
        if not self.decodable:
            return None
        return self.radix**self.arity if self.exact else 1 << (self.bits * self.arity)

    def space_below(self, top: int) -> int | None:
        """Number of possible keys of rows whose ids are below `top` (at most the
        radix), None when keys are interned: the first column, highest, needs only
        `top` values."""
        if not self.decodable:
            return None
        if self.exact:
            return top * self.radix ** (self.arity - 1)
        return top << (self.bits * (self.arity - 1)) if self.arity else 1

    @classmethod
    def for_rows(cls, *arrays: np.ndarray, exact: bool = False) -> RowCodec:
        """A codec for the rows of every one of `arrays` (2-D, one width, ids >= 0)."""
        top = max((int(a.max()) for a in arrays if a.size), default=0)
        return cls(arrays[0].shape[1], top + 1, exact)

    def encode(self, cols, insert: bool = True) -> np.ndarray:
        """Keys for the rows given column by column; -1 for rows unseen when not `insert`."""
        if self.arity == 1:
            return np.array(cols[0], dtype=np.int64)
        if not self.groups:
            return np.zeros(len(cols[0]) if len(cols) else 1, dtype=np.int64)
        if self.exact:
            acc = np.multiply(cols[0], self.radix, dtype=np.int64)
            for c in range(1, self.arity):
                acc += cols[c]
                if c < self.arity - 1:
                    acc *= self.radix
            return acc
        if self.positional and self.arity > 1:
            shifts = self._shifts
            acc = np.left_shift(cols[0], shifts[0])
            for c in range(1, self.arity):
                acc |= np.left_shift(cols[c], shifts[c]) if shifts[c] else cols[c]
            return acc
        bits = self.bits
        first = self.groups[0]
        if len(first) == 1:
            acc = np.array(cols[first[0]], dtype=np.int64)
        else:
            acc = np.left_shift(cols[first[0]], bits * (len(first) - 1))
            for i, c in enumerate(first[1:], start=2):
                shift = bits * (len(first) - i)
                acc |= np.left_shift(cols[c], shift) if shift else cols[c]
        for interner, group in zip(self._interners, self.groups[1:], strict=True):
            acc = interner.ids(acc, insert)
            missing = acc < 0
            for c in group:
                acc <<= bits
                acc |= cols[c]
            if missing.any():
                acc[missing] = -1
        return acc

    def lookup_keys(self, cols) -> np.ndarray:
        """Keys of rows to look up among encoded ones, not to be written to: one column
        is its own key (not copied); -1 for rows whose interned prefix was never encoded."""
        if self.arity == 1:
            return np.asarray(cols[0], dtype=np.int64)
        return self.encode(cols, insert=False)

    def encode_rows(self, rows: np.ndarray, insert: bool = True) -> np.ndarray:
        if self.arity == 0:
            return np.zeros(len(rows), dtype=np.int64)
        return self.encode([rows[:, c] for c in range(self.arity)], insert)

    def decode(self, keys: np.ndarray, order: str = "F") -> np.ndarray:
        """Rows of positional keys (only when `decodable`).

        Column-major by default, so that each column a join reads is contiguous.
        """
        if not self.positional:
            raise ValueError("interned row keys cannot be decoded")
        out = np.empty((len(keys), self.arity), dtype=np.int64, order=order)
        if self.exact:
            rest = keys
            for c in range(self.arity - 1, 0, -1):
                higher = rest // self.radix
                np.subtract(rest, higher * self.radix, out=out[:, c])
                rest = higher
            out[:, 0] = rest
            return out
        mask = self.radix - 1
        for c, shift in enumerate(self._shifts):
            if c == 0:
                # The top field needs no mask: keys are non-negative.
                np.right_shift(keys, shift, out=out[:, 0])
            elif shift:
                np.bitwise_and(keys >> shift, mask, out=out[:, c])
            else:
                np.bitwise_and(keys, mask, out=out[:, c])
        return out


def rows_in(rows: np.ndarray, among: np.ndarray) -> np.ndarray:
    """`np.isin` for rows: which rows of `rows` (ids >= 0) are rows of `among`.

        >>> rows_in(np.array([[1, 2], [2, 1]]), np.array([[2, 1], [3, 3]])).tolist()
        [False, True]
    """
    rows, among = np.asarray(rows, dtype=np.int64), np.asarray(among, dtype=np.int64)
    codec = RowCodec.for_rows(rows, among)
    known = np.sort(codec.encode_rows(among))
    # Rows with an interned prefix that `among` never has get -1, a key no row of it has.
    return sorted_member(codec.encode_rows(rows, insert=False), known)


def sorted_member(keys: np.ndarray, sorted_keys: np.ndarray) -> np.ndarray:
    """`np.isin(keys, sorted_keys)` for sorted integer keys, by binary search.

    np.isin sorts both arrays again for keys of a wide range, and its first call
    imports numpy.ma (8-20 ms of CPU, up to a twentieth of a small `foilkit learn`).
    """
    if not len(sorted_keys):
        return np.zeros(len(keys), dtype=bool)
    pos = np.searchsorted(sorted_keys, keys)
    np.minimum(pos, len(sorted_keys) - 1, out=pos)
    return sorted_keys[pos] == keys
