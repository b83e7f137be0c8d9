"""Ground facts as integer arrays, one per predicate, under the closed world.

Constants are interned to integer ids once; each predicate/arity is a numpy
array of unique rows. Lookups by bound arguments use sorted indexes built on
first use. Anything not stored is false.

    >>> from foilkit.facts.factbase import FactBase
    >>> fb = FactBase()
    >>> fb.add_tuples("parent", [("ann", "bob"), ("bob", "cid")])
    >>> len(fb), fb.contains_tuple("parent", ("ann", "bob"))
    (2, True)
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from itertools import compress, islice, repeat
from operator import is_

import numpy as np

from ..language.terms import Atom, Compound, Const, ListTerm, Var, ground_value, value_term
from .keysets import RowCodec

Key = tuple[str, int]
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


def unique_values(values: np.ndarray) -> np.ndarray:
    """Sorted distinct values of a 1-D array: `np.unique` without its first call's
    import of numpy.ma (25 ms of a small `foilkit learn`, numpy 2.4)."""
    values = np.sort(np.ravel(values))
    if len(values) > 1:
        keep = np.empty(len(values), dtype=bool)
        keep[0] = True
        np.not_equal(values[1:], values[:-1], out=keep[1:])
        values = values[keep]
    return values


def unique_rows(rows: np.ndarray | list[np.ndarray]) -> np.ndarray:
    """Sorted unique rows of a 2-D int64 array of ids (or of a list of such parts).

    A list is consumed part by part (it is emptied), so that the parts and
    their concatenation never all exist at once.
    """
    parts = rows if isinstance(rows, list) else [rows]
    width = parts[0].shape[1]
    top = max((int(p.max()) for p in parts if p.size), default=0) + 1
    codec = RowCodec(width, top)
    if width == 0 or not codec.decodable:
        rows = np.concatenate(parts)
        parts.clear()
        return _unique_lexsorted(rows)
    # One int64 key per row sorts in place: less memory and time than a lexsort.
    chunks = []
    while parts:
        part = parts.pop(0)
        chunks.append(codec.encode([part[:, c] for c in range(width)]) if len(part) else part[:, 0])
        del part
    keys = np.concatenate(chunks) if len(chunks) != 1 else chunks[0]
    del chunks
    if len(keys) <= 1:
        return codec.decode(keys, order="C")
    keys.sort()
    keep = np.empty(len(keys), dtype=bool)
    keep[0] = True
    np.not_equal(keys[1:], keys[:-1], out=keep[1:])
    return codec.decode(keys[keep], order="C")


def _unique_lexsorted(rows: np.ndarray) -> np.ndarray:
    if len(rows) <= 1:
        return rows
    if rows.shape[1] == 0:
        return rows[:1]
    order = np.lexsort(rows.T[::-1])
    rows = rows[order]
    keep = np.empty(len(rows), dtype=bool)
    keep[0] = True
    np.any(rows[1:] != rows[:-1], axis=1, out=keep[1:])
    return rows[keep]


class _Index:
    """Rows sorted on some columns, for `searchsorted` lookups."""

    def __init__(self, rows: np.ndarray, columns: tuple[int, ...]) -> None:
        self.columns = columns
        if len(columns) == 1:
            # A view: no copy of the column before sorting it.
            keys = rows[:, columns[0] : columns[0] + 1]
            self.order = np.argsort(keys[:, 0], kind="stable")
        else:
            keys = rows[:, list(columns)]
            self.order = np.lexsort(keys.T[::-1]) if len(columns) else np.arange(len(rows))
        self.keys = keys[self.order]

    def find(self, values: Sequence[int]) -> np.ndarray:
        """Row numbers whose indexed columns equal `values`."""
        lo, hi = 0, len(self.keys)
        for c, v in enumerate(values):
            col = self.keys[lo:hi, c]
            a = np.searchsorted(col, v, side="left")
            b = np.searchsorted(col, v, side="right")
            lo, hi = lo + a, lo + b
            if lo >= hi:
                return self.order[:0]
        return self.order[lo:hi]


class _Relation:
    """Unique rows of one predicate; additions wait in `pending` until read.

    Rows may also be held as positional row keys (`RowCodec`) and decoded on
    first read: the Datalog engine hands over large derived relations that way.
    """

    def __init__(self, arity: int) -> None:
        self.arity = arity
        self.rows = np.empty((0, arity), dtype=np.int64)
        self.encoded: tuple[list[np.ndarray], RowCodec] | None = None
        self.pending: list[np.ndarray] = []
        self.indexes: dict[tuple[int, ...], _Index] = {}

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

    def index(self, columns: tuple[int, ...]) -> _Index:
        rows = self.settle()
        idx = self.indexes.get(columns)
        if idx is None:
            idx = self.indexes[columns] = _Index(rows, columns)
        return idx


_CHUNK = 1 << 14


class FactBase:
    """A set of ground atoms stored as interned integer rows.

    Closed world: `contains` is False for anything not stored.
    """

    def __init__(self, facts: Iterable[Atom] = (), symbols: SymbolTable | None = None) -> None:
        self.symbols = symbols if symbols is not None else SymbolTable()
        self._rels: dict[Key, _Relation] = {}
        #: Column names of the relations read from tables (`add_table`), for writing back.
        self.columns: dict[Key, tuple[str, ...]] = {}
        #: Argument type names declared with a table's `types`.
        self.argument_types: dict[Key, tuple[str, ...]] = {}
        #: Relations an outside engine computes on demand (foilkit/datalog/external.py), by key.
        self.externals: dict[Key, object] = {}
        self.add_all(facts)

    # -- building -----------------------------------------------------------

    def _relation(self, key: Key) -> _Relation:
        rel = self._rels.get(key)
        if rel is None:
            rel = self._rels[key] = _Relation(key[1])
        return rel

    def declare(self, name: str, arity: int) -> None:
        """Make `name/arity` known (and empty) without adding facts."""
        self._relation((name, arity))

    @staticmethod
    def _values_of(atom: Atom) -> tuple[Value, ...]:
        if not isinstance(atom, Atom):
            hint = f" (parse_atom({atom!r}) reads one)" if isinstance(atom, str) else ""
            raise TypeError(f"a fact is a foilkit Atom{hint}, not {type(atom).__name__}")
        values = []
        for arg in atom.args:
            if not isinstance(arg, Const):
                raise TypeError(f"fact {atom} is not ground: {arg} is not a constant")
            values.append(arg.value)
        return tuple(values)

    def add(self, atom: Atom) -> None:
        """Add one ground atom (arguments must be constants)."""
        values = self._values_of(atom)
        self.add_tuples(atom.pred, [values], arity=atom.arity)

    def add_all(self, atoms: Iterable[Atom]) -> None:
        """Add many ground atoms, batched per predicate."""
        groups: dict[Key, list[tuple[Value, ...]]] = {}
        if isinstance(atoms, str):
            raise TypeError("add_all takes foilkit Atoms, not a str (parse_program reads text)")
        for atom in atoms:
            values = self._values_of(atom)
            groups.setdefault(atom.key, []).append(values)
        for (name, arity), tuples in groups.items():
            self.add_tuples(name, tuples, arity=arity)

    def add_tuples(
        self, name: str, tuples: Iterable[Sequence[Value]], arity: int | None = None
    ) -> None:
        """Add facts `name(*t)` for each tuple of Python values.

        Tuples are interned in chunks, so a generator of millions of facts
        never exists as one Python list.
        """
        it = iter(tuples)
        while chunk := list(islice(it, _CHUNK)):
            if arity is None:
                arity = len(chunk[0])
            if any(len(t) != arity for t in chunk):
                bad = next(t for t in chunk if len(t) != arity)
                raise ValueError(f"tuple {tuple(bad)!r} does not fit {name}/{arity}")
            flat = self.symbols.intern_many(v for t in chunk for v in t)
            self.add_rows((name, arity), flat.reshape(len(chunk), arity))
        if arity is not None:
            self.declare(name, arity)

    def add_rows(self, key: Key, rows: np.ndarray) -> None:
        """Add already-interned rows (an (n, arity) integer array) to `key`."""
        rows = np.asarray(rows, dtype=np.int64)
        if rows.ndim != 2 or rows.shape[1] != key[1]:
            raise ValueError(f"rows for {key[0]}/{key[1]} must have shape (n, {key[1]})")
        self._relation(key).add(rows)

    def put_unique_rows(self, key: Key, rows: np.ndarray) -> None:
        """Replace `key` by interned rows the caller guarantees to be unique.

        Skips the sort that `add_rows` needs to deduplicate; rows keep their order.
        """
        rows = np.asarray(rows, dtype=np.int64)
        if rows.ndim != 2 or rows.shape[1] != key[1]:
            raise ValueError(f"rows for {key[0]}/{key[1]} must have shape (n, {key[1]})")
        self._relation(key).replace(rows)

    def put_unique_keys(
        self, key: Key, keys: np.ndarray | Sequence[np.ndarray], codec: RowCodec
    ) -> None:
        """Replace `key` by unique positional row keys (one array or a list of chunks),
        decoded on first read."""
        if not codec.decodable or codec.arity != key[1]:
            raise ValueError(f"keys for {key[0]}/{key[1]} need a decodable codec of that arity")
        chunks = [keys] if isinstance(keys, np.ndarray) else list(keys)
        self._relation(key).replace_encoded(chunks, codec)

    def copy(self) -> FactBase:
        """A new fact base with the same facts, sharing the symbol table."""
        out = FactBase(symbols=self.symbols)
        out.columns = dict(self.columns)
        out.argument_types = dict(self.argument_types)
        out.externals = dict(self.externals)
        for key, rel in self._rels.items():
            if rel.encoded is not None and not rel.pending:
                out._relation(key).replace_encoded(*rel.encoded)
            else:
                out._relation(key).replace(rel.settle())
        return out

    # -- tables (foilkit.facts.frames; pyarrow) ----------------------------------------

    @classmethod
    def from_arrow(cls, name: str, table, types=None, nulls: str = "error") -> FactBase:
        """A fact base of one relation `name`: the rows of an Arrow table (or a DuckDB
        relation), one argument per column. `types` names each column's type
        (a sequence, or a dict by column); `nulls="drop"` leaves out rows with a
        NULL (with a warning) instead of refusing them."""
        out = cls()
        out.add_table(name, table, types=types, nulls=nulls)
        return out

    @classmethod
    def from_dataframe(cls, name: str, df, types=None, nulls: str = "error") -> FactBase:
        """`from_arrow` for a pandas or polars DataFrame (converted through Arrow)."""
        return cls.from_arrow(name, df, types=types, nulls=nulls)

    def add_table(self, name: str, table, types=None, nulls: str = "error") -> Key:
        """Add a table's rows as facts of `name` (see `from_arrow`); returns its key."""
        from .frames import add_table

        return add_table(self, name, table, types=types, nulls=nulls)

    def to_arrow(self, name: str, arity: int, columns: Sequence[str] | None = None):
        """The facts of `name/arity` as a pyarrow Table (the table's own column
        names, or `columns`, or arg0, arg1, ...)."""
        from .frames import to_arrow

        return to_arrow(self, name, arity, columns)

    def to_pandas(self, name: str, arity: int, columns: Sequence[str] | None = None):
        """The facts of `name/arity` as a pandas DataFrame (columns as in `to_arrow`)."""
        from .frames import to_pandas

        return to_pandas(self, name, arity, columns)

    # -- reading ------------------------------------------------------------

    def predicates(self) -> list[Key]:
        return sorted(self._rels)

    def __contains__(self, item: object) -> bool:
        return isinstance(item, Atom) and self.contains(item)

    def relation(self, name: str, arity: int) -> np.ndarray:
        """The unique rows of `name/arity` (read-only int64, shape (n, arity))."""
        rel = self._rels.get((name, arity))
        if rel is None:
            return np.empty((0, arity), dtype=np.int64)
        return rel.settle()

    def row_chunks(self, name: str, arity: int, size: int = 1 << 18) -> Iterator[np.ndarray]:
        """The unique rows of `name/arity` in pieces of at most `size` rows.

        Rows that the Datalog engine left as row keys are decoded piece by
        piece, never all at once (a large derived relation is never held as
        rows); the order is storage order.
        """
        rel = self._rels.get((name, arity))
        if rel is None:
            return
        if rel.encoded is not None and not rel.pending:
            chunks, codec = rel.encoded
            for chunk in chunks:
                for start in range(0, len(chunk), size):
                    yield codec.decode(chunk[start : start + size], order="C")
            return
        rows = rel.settle()
        for start in range(0, len(rows), size):
            yield rows[start : start + size]

    def index(self, name: str, arity: int, columns: tuple[int, ...]) -> _Index | None:
        rel = self._rels.get((name, arity))
        return None if rel is None else rel.index(columns)

    def count(self, name: str, arity: int) -> int:
        """Number of facts of `name/arity` (without decoding row keys)."""
        rel = self._rels.get((name, arity))
        return 0 if rel is None else rel.count()

    def __len__(self) -> int:
        return sum(rel.count() for rel in self._rels.values())

    def __iter__(self) -> Iterator[Atom]:
        for key in self.predicates():
            yield from self.atoms(*key)

    def atoms(self, name: str, arity: int) -> Iterator[Atom]:
        """The facts of one predicate as `Atom`s."""
        values = self.symbols._values
        for row in self.relation(name, arity).tolist():
            yield Atom(name, tuple(value_term(values[i]) for i in row))

    def _ids(self, values: Sequence[Value]) -> list[int] | None:
        out = []
        for v in values:
            ident = self.symbols.lookup(v)
            if ident is None:
                return None
            out.append(ident)
        return out

    def contains_tuple(self, name: str, values: Sequence[Value]) -> bool:
        ids = self._ids(values)
        if ids is None:
            return False
        idx = self.index(name, len(values), tuple(range(len(values))))
        return idx is not None and len(idx.find(ids)) > 0

    def contains(self, atom: Atom) -> bool:
        """Whether the ground `atom` is stored."""
        if not all(isinstance(a, Const) for a in atom.args):
            raise TypeError(f"contains() needs a ground atom, got {atom}")
        return self.contains_tuple(atom.pred, [a.value for a in atom.args])

    def query(self, atom: Atom) -> Iterator[dict[Var, Const]]:
        """Bindings of the variables of `atom` for every matching fact.

        A variable repeated in the atom must take the same value everywhere;
        `_` matches anything and is never bound. `query_rows` is the bulk form.
        """
        first, rows = self._matches(atom)
        if rows is None:
            return
        values = self.symbols._values
        for row in rows.tolist():
            yield {v: value_term(values[row[i]]) for v, i in first.items()}

    def _matches(self, atom: Atom) -> tuple[dict[Var, int], np.ndarray | None]:
        """(first position of each variable, the matching rows), None when none can match."""
        bound_cols, bound_vals, same = [], [], []
        first: dict[Var, int] = {}
        for i, arg in enumerate(atom.args):
            if isinstance(arg, Const):
                bound_cols.append(i)
                bound_vals.append(arg.value)
            elif not isinstance(arg, Var):
                raise TypeError(f"query() takes variables and constants, not {arg}")
            elif arg.name != "_":
                if arg in first:
                    same.append((first[arg], i))
                else:
                    first[arg] = i
        ids = self._ids(bound_vals)
        if ids is None:
            return first, None
        rows = self.relation(atom.pred, atom.arity)
        if bound_cols:
            idx = self.index(atom.pred, atom.arity, tuple(bound_cols))
            if idx is None:
                return first, None
            rows = rows[idx.find(ids)]
        for a, b in same:
            rows = rows[rows[:, b] == rows[:, a]]
        return first, rows

    def rows(self, name: str, arity: int, decode: bool = True) -> tuple[np.ndarray, ...]:
        """The facts of `name/arity` as one array per argument, in one call.

        With `decode` each column holds the values (`SymbolTable.decode`: int64,
        float64 or object), without it the symbol ids (int64). Rows come in
        storage order, the same for every column; an unknown predicate gives
        `arity` empty columns. The bulk form of `atoms` and `query`, for tables:

            >>> fb = FactBase()
            >>> fb.add_tuples("age", [("ann", 31), ("bob", 27)])
            >>> names, ages = fb.rows("age", 2)
            >>> names.tolist(), ages.tolist(), ages.dtype.name
            (['ann', 'bob'], [31, 27], 'int64')
        """
        rows = self.relation(name, arity)
        if not decode:
            return tuple(np.ascontiguousarray(rows[:, c]) for c in range(arity))
        return tuple(self.symbols.decode(rows[:, c]) for c in range(arity))

    def query_rows(self, atom: Atom, decode: bool = True) -> dict[Var, np.ndarray]:
        """The bulk form of `query`: one array per variable of `atom`, a row per match.

        Same matching as `query` (constants must match, a repeated variable
        takes one value, `_` is never bound); columns as in `rows`.

            >>> fb = FactBase()
            >>> fb.add_tuples("edge", [("a", "b"), ("a", "c"), ("b", "c")])
            >>> found = fb.query_rows(Atom("edge", (Const("a"), Var("Y"))))
            >>> found[Var("Y")].tolist()
            ['b', 'c']
        """
        first, rows = self._matches(atom)
        if rows is None:
            rows = np.empty((0, atom.arity), dtype=np.int64)
        if not decode:
            return {v: np.ascontiguousarray(rows[:, i]) for v, i in first.items()}
        return {v: self.symbols.decode(rows[:, i]) for v, i in first.items()}

    def constants(self) -> list[Const]:
        """Every constant interned in this fact base's symbol table."""
        return [value_term(v) for v in self.symbols._values]

    def domain(self, name: str, arity: int, position: int) -> np.ndarray:
        """Sorted ids of the constants that occur at `position` of `name/arity`."""
        return unique_values(self.relation(name, arity)[:, position])

    def types(self) -> dict[Key, tuple[str, ...]]:
        """Inferred argument kinds per predicate: 'number' or 'atom' per column."""
        numeric = self.symbols.numeric
        out: dict[Key, tuple[str, ...]] = {}
        for key in self.predicates():
            rows = self.relation(*key)
            out[key] = tuple(
                "number" if len(rows) and not np.isnan(numeric[rows[:, c]]).any() else "atom"
                for c in range(key[1])
            )
        return out

    def __repr__(self) -> str:
        return f"<FactBase {len(self)} facts in {len(self._rels)} predicates>"
