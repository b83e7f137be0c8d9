"""Relations during bottom-up evaluation: stored facts, or derived ones growing by deltas.

A derived relation keeps a `KeySet` of its row keys; `add` returns only the
rows that are new (the delta of the next semi-naive round). Its facts are kept
as chunks of row keys (8 bytes a row, whatever the arity) when the keys are
positional, and decoded into rows only for what needs rows: a join index, a
later stratum, the caller.

    >>> import numpy as np
    >>> from foilkit.facts.symbols import SymbolTable
    >>> symbols = SymbolTable(); _ = symbols.intern_many(range(5))
    >>> rel = Relation.derived(2, symbols)
    >>> rel.add([np.array([1, 1, 2]), np.array([2, 2, 3])]).tolist()
    [[1, 2], [2, 3]]
    >>> rel.add([np.array([1, 3]), np.array([2, 4])]).tolist()
    [[3, 4]]
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..facts.codec import RowCodec
from ..facts.factbase import FactBase
from ..facts.index import KeyedIndex, Pattern
from ..facts.keysets import KeySet
from ..facts.symbols import SymbolTable
from .costs import Stats

#: Ids interned during evaluation (arithmetic results) fit below the radix until this many.
_SLACK = 16


class Relation:
    """The rows of one predicate as one evaluation sees them."""

    def __init__(self, arity: int, symbols: SymbolTable) -> None:
        self.arity = arity
        self.symbols = symbols
        self.chunks: list[np.ndarray] = []
        #: Rows in `chunks`.
        self._size = 0
        self.delta = np.empty((0, arity), dtype=np.int64)
        self.codec: RowCodec | None = None
        self.keyset: KeySet | None = None
        self._rows: np.ndarray | None = None
        self._rows_chunks = 0
        self._indexes: dict[Pattern, KeyedIndex] = {}
        self._delta_indexes: dict[Pattern, KeyedIndex] = {}
        #: New rows of this round not yet committed: keys, or rows when not `encoded`.
        self._staged: list[np.ndarray] = []
        #: Rows in `_staged`: the relation holds `len(self) + staged_rows` distinct rows.
        self.staged_rows = 0
        #: Per column, a mark per id seen, and the number marked; chunks counted.
        self._seen: list[np.ndarray] = [np.zeros(0, dtype=bool) for _ in range(arity)]
        self._distinct = [0] * arity
        self._counted = 0
        #: The chunk whose rows `delta` is (saves decoding it again), -1 if none.
        self._delta_chunk = -1

    @classmethod
    def stored(cls, rows: np.ndarray, symbols: SymbolTable) -> Relation:
        """A relation that evaluation only reads (unique rows)."""
        rel = cls(rows.shape[1], symbols)
        if len(rows):
            rel.chunks.append(rows)
            rel._size = len(rows)
        return rel

    @classmethod
    def derived(cls, arity: int, symbols: SymbolTable) -> Relation:
        rel = cls(arity, symbols)
        rel._set_codec(len(symbols) + _SLACK)
        return rel

    @property
    def encoded(self) -> bool:
        """Whether chunks hold positional row keys (else rows)."""
        return self.codec is not None and self.codec.decodable

    def __len__(self) -> int:
        return self._size

    def _set_codec(self, radix: int) -> None:
        self.codec = RowCodec(self.arity, radix)
        self.keyset = KeySet(self.codec.space)

    def chunk_rows(self, i: int) -> np.ndarray:
        return self.chunk_rows_of(self.chunks[i])

    def rows(self) -> np.ndarray:
        """Every row so far (decoded and concatenated once per growth)."""
        if self._rows is None or self._rows_chunks != len(self.chunks):
            parts = [self.chunk_rows(i) for i in range(len(self.chunks))]
            if not parts:
                self._rows = np.empty((0, self.arity), dtype=np.int64)
            else:
                self._rows = parts[0] if len(parts) == 1 else np.concatenate(parts)
            self._rows_chunks = len(self.chunks)
        return self._rows

    def add(self, cols: Sequence[np.ndarray], n: int | None = None) -> np.ndarray:
        """Insert `n` rows given column by column; return (and remember) the new ones."""
        self.stage(cols, n)
        return self.commit()

    def stage(self, cols: Sequence[np.ndarray], n: int | None = None) -> None:
        """Insert rows, keeping the new ones aside: `delta`, `rows` and the indexes
        see them only after `commit`, so a round can stage many pieces."""
        if n is None:
            n = len(cols[0])
        codec = self.codec
        if self.arity == 0:
            keys = np.zeros(min(n, 1), dtype=np.int64)
        elif n == 0:
            return
        else:
            # Every id is below len(symbols): only a grown symbol table can overflow the radix.
            if len(self.symbols) > codec.radix:
                top = max(int(c.max()) for c in cols)
                if top >= codec.radix:
                    self._rekey(max(2 * codec.radix, top + 1 + _SLACK))
                    codec = self.codec
            keys = codec.encode(cols)
        if codec.positional:
            new = self.keyset.add_new(keys)
            if len(new):
                self._staged.append(new)
        else:
            new, first = self.keyset.add_new(keys, return_index=True)
            if len(new):
                self._staged.append(np.stack([c[first] for c in cols], axis=1))
        self.staged_rows += len(new)

    def commit(self) -> np.ndarray:
        """Make the staged rows the new delta (and part of the relation); return them."""
        staged, self._staged = self._staged, []
        self.staged_rows = 0
        self._delta_indexes.clear()
        if not staged:
            self.delta = np.empty((0, self.arity), dtype=np.int64)
            return self.delta
        new = staged[0] if len(staged) == 1 else np.concatenate(staged)
        self.delta = self.codec.decode(new) if self.codec.positional else new
        self.chunks.append(new)
        self._size += len(new)
        self._delta_chunk = len(self.chunks) - 1
        return self.delta

    def add_rows(self, rows: np.ndarray) -> np.ndarray:
        return self.add([rows[:, c] for c in range(self.arity)], len(rows))

    def _rekey(self, radix: int) -> None:
        rows = self.rows()
        staged = [self.chunk_rows_of(s) for s in self._staged]
        self._set_codec(radix)
        self.chunks, self._rows = [], None
        self._indexes.clear()
        self._seen = [np.zeros(0, dtype=bool) for _ in range(self.arity)]
        self._distinct, self._counted, self._delta_chunk = [0] * self.arity, 0, -1
        self._staged = []
        if len(rows):
            keys = self.codec.encode([rows[:, c] for c in range(self.arity)])
            self.keyset.add_new(keys)
            self.chunks.append(keys if self.codec.decodable else rows)
        for part in staged:
            keys = self.codec.encode([part[:, c] for c in range(self.arity)])
            self.keyset.add_new(keys)
            self._staged.append(keys if self.codec.decodable else part)

    def chunk_rows_of(self, chunk: np.ndarray) -> np.ndarray:
        """The rows of a chunk of this relation (keys or rows)."""
        return self.codec.decode(chunk) if self.encoded else chunk

    def stats(self) -> Stats:
        """Rows and distinct values per column, for the planner (foilkit/datalog/costs.py)."""
        while self._counted < len(self.chunks):
            i = self._counted
            rows = self.delta if i == self._delta_chunk else self.chunk_rows(i)
            for c in range(self.arity):
                self._distinct[c] += self._mark(c, rows[:, c])
            self._counted += 1
        return Stats(len(self), self._distinct)

    def _mark(self, c: int, values: np.ndarray) -> int:
        """Mark `values` as seen in column `c`; how many distinct ones are new."""
        if not len(values):
            return 0
        seen = self._seen[c]
        top = int(values.max()) + 1
        if top > len(seen):
            grown = np.zeros(max(top, 2 * len(seen)), dtype=bool)
            grown[: len(seen)] = seen
            seen = self._seen[c] = grown
        fresh = values[~seen[values]]
        if not len(fresh):
            return 0
        seen[fresh] = True
        # Counting the marks costs a pass over them, sorting the fresh ids a sort:
        # whichever is smaller.
        if 8 * len(fresh) > len(seen):
            return int(np.count_nonzero(seen)) - self._distinct[c]
        fresh = np.sort(fresh)
        return int(np.count_nonzero(fresh[1:] != fresh[:-1])) + 1

    def delta_stats(self) -> Stats:
        """`stats` of the last delta: its rows; distinct counts at most the whole's."""
        n = len(self.delta)
        return Stats(n, [min(n, d) for d in self.stats().distinct], delta=True)

    def index(self, pattern: Pattern) -> KeyedIndex:
        """An index of this relation for `pattern`, caught up with every chunk."""
        index = self._indexes.get(pattern)
        if index is None:
            index = self._indexes[pattern] = KeyedIndex(pattern, len(self.symbols) + _SLACK)
        while index.consumed < len(self.chunks):
            rows = self.chunk_rows(index.consumed)
            if not index.fits(rows):
                index = self._indexes[pattern] = KeyedIndex(pattern, 2 * len(self.symbols) + _SLACK)
                continue
            index.extend(rows)
            index.consumed += 1
        return index

    def has_index(self, pattern: Pattern) -> bool:
        """Whether an index for `pattern` exists and holds every chunk."""
        index = self._indexes.get(pattern)
        return index is not None and index.consumed == len(self.chunks)

    def key_codec(self, pattern: Pattern) -> KeyedIndex:
        """An empty index for `pattern`: the key codec of a join that scans the rows."""
        return KeyedIndex(pattern, len(self.symbols) + _SLACK)

    def delta_index(self, pattern: Pattern) -> KeyedIndex:
        """An index of the last delta for `pattern` (kept until the next commit)."""
        index = self._delta_indexes.get(pattern)
        if index is None:
            index = self._delta_indexes[pattern] = KeyedIndex(pattern, len(self.symbols) + _SLACK)
            index.extend(self.delta)
        return index

    def export(self, facts: FactBase, key: tuple[str, int]) -> None:
        """Put this relation's rows into `facts`, replacing what was there."""
        if self.encoded:
            facts.put_unique_keys(key, self.chunks, self.codec)
        else:
            facts.put_unique_rows(key, self.rows())
