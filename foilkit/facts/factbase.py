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
from itertools import islice

import numpy as np

from ..language.terms import Atom, Const, Var, value_term
from .codec import RowCodec
from .index import KeyedIndex
from .rows import unique_values
from .stored import StoredRelation
from .symbols import SymbolTable, Value

Key = tuple[str, int]


_CHUNK = 1 << 14


class FactBase:
    """A set of ground atoms stored as interned integer rows.

    Closed world: `contains` is False for anything not stored.
    """

    def __init__(self, facts: Iterable[Atom] = (), symbols: SymbolTable | None = None) -> None:
        self.symbols = symbols if symbols is not None else SymbolTable()
        self._rels: dict[Key, StoredRelation] = {}
        #: Column names of the relations read from tables (`add_table`), for writing back.
        self.columns: dict[Key, tuple[str, ...]] = {}
        #: Argument type names declared with a table's `types`.
        self.argument_types: dict[Key, tuple[str, ...]] = {}
        #: Relations an outside engine computes on demand (foilkit/datalog/external.py), by key.
        self.externals: dict[Key, object] = {}
        self.add_all(facts)

    # -- building -----------------------------------------------------------

    def _relation(self, key: Key) -> StoredRelation:
        rel = self._rels.get(key)
        if rel is None:
            rel = self._rels[key] = StoredRelation(key[1])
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

    def index(self, name: str, arity: int, columns: tuple[int, ...]) -> KeyedIndex | None:
        """The facts of `name/arity` keyed on `columns` (the kernel's `KeyedIndex`,
        every position an output column), built on first use; None for an unknown
        predicate."""
        rel = self._rels.get((name, arity))
        return None if rel is None else rel.index(columns, len(self.symbols) + 1)

    def _lookup(self, name: str, arity: int, columns: tuple[int, ...], ids: Sequence[int]):
        """The rows of `name/arity` whose `columns` hold `ids`, None for an unknown
        predicate."""
        index = self.index(name, arity, columns)
        if index is None or not arity:
            return None if index is None else self.relation(name, arity)
        keys = index.probe_keys([np.array([i], dtype=np.int64) for i in ids], 1)
        _, cols = index.lookup(keys)
        return np.stack(cols, axis=1)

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
        values = self.symbols.values_by_id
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
        found = self._lookup(name, len(values), tuple(range(len(values))), ids)
        return found is not None and len(found) > 0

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
        values = self.symbols.values_by_id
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
        if bound_cols:
            rows = self._lookup(atom.pred, atom.arity, tuple(bound_cols), ids)
            if rows is None:
                return first, None
        else:
            rows = self.relation(atom.pred, atom.arity)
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
        return [value_term(v) for v in self.symbols.values_by_id]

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
