"""One predicate's facts inside a FactBase: unique integer rows, the additions not
yet merged, rows held as row keys until read, and the indexes built on them."""

from __future__ import annotations

import numpy as np

from .codec import RowCodec
from .index import KeyedIndex, Pattern
from .rows import unique_rows


class StoredRelation:
    """Unique rows of one predicate; additions wait in `pending` until read.

    Rows may also be held as positional row keys (`RowCodec`) and decoded on
    first read: the Datalog engine hands over large derived relations that way.
    """

    def __init__(self, arity: int) -> None:
        self.arity = arity
        self.rows = np.empty((0, arity), dtype=np.int64)
        self.encoded: tuple[list[np.ndarray], RowCodec] | None = None
        self.pending: list[np.ndarray] = []
        self.indexes: dict[tuple[int, ...], KeyedIndex] = {}

    def add(self, rows: np.ndarray) -> None:
        if len(rows):
            self.pending.append(rows)

    def replace(self, rows: np.ndarray) -> None:
        """Become exactly `rows`, trusted to be unique."""
        rows.setflags(write=False)
        self.rows, self.encoded = rows, None
        self.pending.clear()
        self.indexes.clear()

    def replace_encoded(self, chunks: list[np.ndarray], codec: RowCodec) -> None:
        self.replace(self.rows[:0])
        self.encoded = (chunks, codec)

    def count(self) -> int:
        if self.encoded is not None and not self.pending:
            return sum(len(c) for c in self.encoded[0])
        return len(self.settle())

    def settle(self) -> np.ndarray:
        if self.encoded is not None:
            chunks, codec = self.encoded
            self.encoded = None
            # Decode chunk by chunk into one array: the keys are never concatenated.
            rows = np.empty((sum(len(c) for c in chunks), self.arity), dtype=np.int64)
            start = 0
            for chunk in chunks:
                rows[start : start + len(chunk)] = codec.decode(chunk, order="C")
                start += len(chunk)
            rows.setflags(write=False)
            self.rows = rows
        if self.pending:
            parts = [self.rows, *self.pending]
            self.pending.clear()
            self.rows = unique_rows(parts)
            self.rows.setflags(write=False)
            self.indexes.clear()
        return self.rows

    def index(self, columns: tuple[int, ...], radix: int) -> KeyedIndex:
        """The rows keyed on `columns`, every position an output column."""
        rows = self.settle()
        idx = self.indexes.get(columns)
        if idx is None:
            pattern = Pattern(keys=columns, out=tuple(range(self.arity)))
            # Static: built once per settled relation and probed by every point query.
            idx = self.indexes[columns] = KeyedIndex(pattern, radix, static=True)
            idx.extend(rows)
        return idx
