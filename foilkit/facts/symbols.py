"""Constants interned to dense integer ids: the symbol table every fact base,
binding table and Datalog relation encodes its rows with.

    >>> symbols = SymbolTable()
    >>> symbols.intern_many(["ann", 3, 3.0, "ann"]).tolist()
    [0, 1, 2, 0]
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from itertools import compress, repeat
from operator import is_

import numpy as np

from ..language.terms import Compound, Const, ListTerm, ground_value

Value = str | int | float | Compound | ListTerm
# The value types that are their own keys in a SymbolTable.
_OWN_KEYS = frozenset({str, int})


class SymbolTable:
    """Interns constant values (str, int, float) to dense integer ids.

    `1` and `1.0` are different constants (as in Prolog, where `1 = 1.0`
    fails), so floats are keyed apart from the integers they equal. Ground
    lists and compound terms (`[1,2]`, `w(1,2)`) are values too, interned as
    their frozen term objects and equal when the terms are.
    """

    def __init__(self) -> None:
        self._index: dict[object, int] = {}
        #: `_values[:_indexed]` are in `_index`; the rest are ints that `intern_array`
        #: put into an empty table, indexed on first lookup (a process that loads a
        #: CSV and evaluates never needs the dict).
        self._indexed = 0
        self._values: list[Value] = []
        self._numeric: np.ndarray | None = None
        self._ranks: np.ndarray | None = None
        #: For `intern_array`: id by value for small non-negative ints, up to date for
        #: `_values[:_int_mapped]`.
        self._int_ids_table = np.empty(0, dtype=np.int64)
        self._int_mapped = 0
        # For `decode`: per id its kind, its value as int64 (ints only) and as an object.
        self._kinds = np.empty(0, dtype=np.int8)
        self._ints = np.empty(0, dtype=np.int64)
        self._objects = np.empty(0, dtype=object)

    def __len__(self) -> int:
        return len(self._values)

    @property
    def _ids(self) -> dict[object, int]:
        """Value (floats as `(float, value)`) to id."""
        n = len(self._values)
        if self._indexed != n:
            start = self._indexed
            self._index.update(zip(self._values[start:], range(start, n), strict=True))
            self._indexed = n
        return self._index

    @staticmethod
    def _normalise(value: object) -> Value:
        if isinstance(value, Compound | ListTerm):
            ground = ground_value(value)
            if ground is None:
                raise TypeError(f"a term value must be ground, not {value}")
            return ground
        if isinstance(value, bool) or not isinstance(value, str | int | float | np.number):
            raise TypeError(f"constants are str, int or float (or ground terms), not {value!r}")
        if isinstance(value, int | np.integer):
            return int(value)
        if isinstance(value, float | np.floating):
            return float(value)
        return str(value)

    def _int_id(self, value: int) -> int:
        """The id of a non-negative int by the table `intern_array` keeps, when that
        table is current and covers it (-1 otherwise): no dict of every value is
        built for one constant of a rule."""
        table = self._int_ids_table
        if self._int_mapped == len(self._values) and 0 <= value < len(table):
            return int(table[value])
        return -1

    def intern(self, value: Value) -> int:
        cls = value.__class__
        if cls is int:
            ident = self._int_id(value)
            if ident >= 0:
                return ident
        if cls is not str and cls is not int and cls is not float:
            value = self._normalise(value)
            cls = value.__class__
        key = (float, value) if cls is float else value
        ids = self._ids
        ident = ids.get(key)
        if ident is None:
            ident = len(self._values)
            ids[key] = ident
            self._values.append(value)
            self._indexed += 1
        return ident

    def intern_many(self, values: Iterable[Value]) -> np.ndarray:
        values = values if isinstance(values, list) else list(values)
        ids = self._ids
        # Strings and ints are their own keys (a float or a bool is not: 1.0 and True
        # equal 1), so a list of them is looked up in one pass of C.
        own = set(map(type, values)) <= _OWN_KEYS
        if own:
            out = list(map(ids.get, values))
        else:
            out = [ids.get(v) if v.__class__ in _OWN_KEYS else None for v in values]
        if None not in out:
            return np.array(out, dtype=np.int64)
        if own:
            # Each new value is interned once, in order of first appearance (the ids one
            # pass would give), and then the whole list is looked up again in C.
            for value in dict.fromkeys(compress(values, map(is_, repeat(None), out))):
                self.intern(value)
            return np.array(list(map(ids.get, values)), dtype=np.int64)
        for i, ident in enumerate(out):
            if ident is None:
                out[i] = self.intern(values[i])
        return np.array(out, dtype=np.int64)

    def intern_array(self, values: np.ndarray) -> np.ndarray:
        """Ids of a numpy array of numbers (or strings), same shape; each distinct value
        is interned once.

            >>> SymbolTable().intern_array(np.array([[7, 5], [5, 7]])).tolist()
            [[1, 0], [0, 1]]
        """
        values = np.asarray(values)
        unique, inverse = _unique_inverse(values.reshape(-1))
        table = None
        if unique.dtype.kind in "iu" and len(unique) and unique[0] >= 0:
            table = self._int_table(int(unique[-1]))
        if table is not None:
            mapped = table[unique]
            fresh = np.flatnonzero(mapped < 0)
            if len(fresh):
                start = len(self._values)
                self._values.extend(unique[fresh].tolist())
                mapped[fresh] = table[unique[fresh]] = np.arange(start, len(self._values))
                self._int_mapped = len(self._values)
        elif unique.dtype.kind in "iu":
            ids = self._ids
            numbers = unique.tolist()
            fresh = [v for v in numbers if v not in ids]
            if fresh:
                start = len(self._values)
                ids.update(zip(fresh, range(start, start + len(fresh)), strict=True))
                self._values.extend(fresh)
                self._indexed = len(self._values)
            mapped = np.array([ids[v] for v in numbers], dtype=np.int64)
        else:
            mapped = self.intern_many(unique.tolist())
        return mapped[inverse].reshape(values.shape)

    def _int_table(self, top: int) -> np.ndarray | None:
        """Id of every non-negative int up to `top` (-1 where absent), caught up with
        every value interned so far; None when `top` is too large for such a table."""
        if top >= _INT_TABLE_MAX or top > 8 * (len(self._values) + (1 << 20)):
            return None
        table = self._int_ids_table
        if len(table) <= top:
            grown = np.full(min(_INT_TABLE_MAX, max(top + 1, 2 * len(table))), -1, np.int64)
            grown[: len(table)] = table
            self._int_ids_table = table = grown
            # Values above the old size were not entered: look at every value again.
            self._int_mapped = 0
        start = self._int_mapped
        if start < len(self._values):
            size = len(table)
            for i, v in enumerate(self._values[start:], start):
                if v.__class__ is int and 0 <= v < size:
                    table[v] = i
            self._int_mapped = len(self._values)
        return table

    def lookup(self, value: Value) -> int | None:
        """The id of `value`, or None when it was never interned."""
        if isinstance(value, bool):
            return None
        if value.__class__ is int:
            ident = self._int_id(value)
            if ident >= 0:
                return ident
        return self._ids.get((float, value) if isinstance(value, float) else value)

    def value(self, ident: int) -> Value:
        return self._values[ident]

    @property
    def values_by_id(self) -> Sequence[Value]:
        """Every interned value at its id, for decoding many ids in a loop (the
        table's own list: read it, never change it)."""
        return self._values

    def values(self, idents: Iterable[int]) -> list[Value]:
        vals = self._values
        return [vals[i] for i in idents]

    def decode(self, ids: np.ndarray) -> np.ndarray:
        """The values of an array of ids, as one array of the same shape.

        int64 when every value is an integer that fits it, float64 when every
        value is a float, else an object array of the Python values (str, int,
        float), as pandas and pyarrow take them.

            >>> table = SymbolTable()
            >>> ids = table.intern_many([3, "a", 4])
            >>> table.decode(ids[[0, 2]]).tolist(), table.decode(ids).tolist()
            ([3, 4], [3, 'a', 4])
        """
        ids = np.asarray(ids, dtype=np.int64)
        self._decode_caches()
        if not ids.size:
            return np.empty(ids.shape, dtype=np.int64)
        kinds = self._kinds[ids]
        low, high = int(kinds.min()), int(kinds.max())
        if low == high == _INT:
            return self._ints[ids]
        if low == high == _FLOAT:
            return self.numeric[ids]
        return self._objects[ids]

    def _decode_caches(self) -> None:
        """Extend the kind, int64 and object arrays of `decode` to every id."""
        have = len(self._kinds)
        if have == len(self._values):
            return
        new = self._values[have:]
        ints = _all_int64(new)
        if ints is not None:
            # Only ints (a generated graph's nodes): one conversion, no test per value.
            kinds = np.full(len(new), _INT, dtype=np.int8)
        else:
            kinds = np.fromiter(map(_kind, new), dtype=np.int8, count=len(new))
            ints = np.zeros(len(new), dtype=np.int64)
            fit = np.flatnonzero(kinds == _INT)
            if len(fit):
                ints[fit] = np.array([new[i] for i in fit.tolist()], dtype=np.int64)
        objects = np.empty(len(new), dtype=object)
        objects[:] = new
        self._kinds = np.concatenate([self._kinds, kinds])
        self._ints = np.concatenate([self._ints, ints])
        self._objects = np.concatenate([self._objects, objects])

    @property
    def numeric(self) -> np.ndarray:
        """Float value of every id, NaN for non-numbers (for comparisons)."""
        have = 0 if self._numeric is None else len(self._numeric)
        if have != len(self._values):
            # Extend rather than rebuild: evaluation interns a few numbers at a time.
            new = np.array([_as_float(v) for v in self._values[have:]], dtype=np.float64)
            self._numeric = new if self._numeric is None else np.concatenate([self._numeric, new])
        return self._numeric

    def ranks(self) -> np.ndarray:
        """Position of every id in the standard order of terms.

        Numbers come before atoms; numbers compare by value (so `1` and `1.0`
        share a rank), atoms by their characters.
        """
        if self._ranks is None or len(self._ranks) != len(self._values):
            self._decode_caches()
            if len(self._kinds) and not self._kinds.any():
                # Every constant an int64: rank by value without a Python sort.
                order = np.argsort(self._ints, kind="stable")
                self._ranks = np.empty(len(order), dtype=np.int64)
                self._ranks[order] = np.arange(len(order))
                return self._ranks
            vals = self._values
            order = sorted(range(len(vals)), key=lambda i: _standard_order(vals[i]))
            ranks = np.empty(len(vals), dtype=np.int64)
            rank, previous = -1, None
            for i in order:
                key = _standard_order(vals[i])
                if key != previous:
                    rank += 1
                    previous = key
                ranks[i] = rank
            self._ranks = ranks
        return self._ranks


#: Largest int table of `SymbolTable.intern_array` (8 bytes per possible value).
_INT_TABLE_MAX = 1 << 24
_INT, _FLOAT, _OTHER = 0, 1, 2
_INT64 = (-(1 << 63), (1 << 63) - 1)


def _all_int64(values: list) -> np.ndarray | None:
    """`values` as an int64 array when every one is an int that fits, else None."""
    if set(map(type, values)) != {int}:
        return None
    try:
        return np.array(values, dtype=np.int64)
    except OverflowError:
        return None


def _kind(value: Value) -> int:
    """`_INT` for an int that fits int64, `_FLOAT` for a float, else `_OTHER`."""
    cls = value.__class__
    if cls is int:
        return _INT if _INT64[0] <= value <= _INT64[1] else _OTHER
    return _FLOAT if cls is float else _OTHER


def _standard_order(value: Value) -> tuple:
    """A sort key of Prolog's standard order: numbers by value, atoms by characters,
    then compound terms by arity, name and arguments (a list is `'[|]'(Head, Tail)`)."""
    if isinstance(value, int | float):
        return (0, value)
    if isinstance(value, str):
        return (1, value)
    if isinstance(value, Compound):
        return (2, len(value.args), value.functor, *(_term_order(a) for a in value.args))
    if not value.items:
        return (1, "[]") if value.tail is None else _term_order(value.tail)
    rest = ListTerm(value.items[1:], value.tail)
    return (2, 2, "[|]", _term_order(value.items[0]), _standard_order(rest))


def _term_order(term) -> tuple:
    return _standard_order(term.value if isinstance(term, Const) else term)


def _as_float(value: Value) -> float:
    """The float of a number (infinite past the float range), NaN for an atom or term."""
    if not isinstance(value, int | float):
        return np.nan
    try:
        return float(value)
    except OverflowError:
        return float("inf") if value > 0 else float("-inf")


def _unique_inverse(flat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """`np.unique(flat, return_inverse=True)`; integers of a compact range (the
    usual ids or row numbers of a CSV) are ranked by a presence map, no sort."""
    if flat.dtype.kind == "i" and len(flat):
        lo, hi = int(flat.min()), int(flat.max())
        if hi - lo <= 4 * len(flat):
            offset = flat - lo
            present = np.zeros(hi - lo + 1, dtype=bool)
            present[offset] = True
            rank = np.cumsum(present, dtype=np.int64) - 1
            return np.flatnonzero(present) + lo, rank[offset]
    return np.unique(flat, return_inverse=True)
