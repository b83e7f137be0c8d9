"""Tables in and out: data frames, Arrow tables and database tables as relations.

One table is one relation, each column an argument. Columns are converted a
whole column at a time through Arrow: integers and floats stay numbers (so
threshold literals work on them), strings become constants, booleans the
atoms `true` / `false`, dates and times their ISO text. Python objects are
made once per distinct value, never once per row.

    >>> import pyarrow as pa
    >>> from foilkit.facts import FactBase
    >>> fb = FactBase.from_arrow("age", pa.table({"who": ["ann", "bob"], "years": [71, 45]}))
    >>> fb.predicates(), fb.columns[("age", 2)]
    ([('age', 2)], ('who', 'years'))
    >>> fb.to_pandas("age", 2)
       who  years
    0  ann     71
    1  bob     45

pandas, polars and anything speaking the Arrow PyCapsule or DataFrame
interchange protocol are accepted, as are DuckDB relations; SQLite is read
through its own row API. These need the `tables` extra (pyarrow; pandas,
polars and duckdb as you use them).
"""

from __future__ import annotations

import re
import sqlite3
import warnings
from collections.abc import Iterable, Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np

from .errors import FoilkitError

if TYPE_CHECKING:
    from .facts import FactBase, SymbolTable

Key = tuple[str, int]

# Rows fetched from SQLite at a time (its API hands out one tuple per row).
_SQLITE_BATCH = 1 << 16
# Rows converted at a time: bounds the temporary arrays of a big table.
_BATCH = 1 << 18


class TableError(FoilkitError):
    """A table that cannot be read as a relation (or written from one)."""


def _pyarrow():
    try:
        import pyarrow
    except ImportError:
        raise TableError(
            "tables need pyarrow: pip install 'foilkit[tables]'"
        ) from None
    return pyarrow


def arrow_batches(data: object, where: str = "table"):
    """`(schema, batches)`: `data` as an iterator of `pyarrow.RecordBatch`, no row loop.

    Takes a pyarrow Table or RecordBatch, a pandas or polars DataFrame, a
    DuckDB relation (streamed: its rows are never all in Arrow at once), or any
    object with `__arrow_c_stream__` or `__dataframe__`.
    """
    pa = _pyarrow()
    if hasattr(data, "to_arrow_reader") and not isinstance(data, pa.Table):
        reader = data.to_arrow_reader(_BATCH)
        return reader.schema, iter(reader)
    table = _arrow_table(pa, data, where)
    return table.schema, iter(table.to_batches(max_chunksize=_BATCH))


def _arrow_table(pa, data: object, where: str):
    if isinstance(data, pa.Table):
        return data
    if isinstance(data, pa.RecordBatch):
        return pa.Table.from_batches([data])
    module = type(data).__module__.split(".")[0]
    if module == "pandas":
        # The index is not data: a relation is its columns.
        return pa.Table.from_pandas(data, preserve_index=False)
    if module == "polars":
        return data.to_arrow()
    if hasattr(data, "__arrow_c_stream__"):
        return pa.RecordBatchReader.from_stream(data).read_all()
    if hasattr(data, "__dataframe__"):
        return pa.interchange.from_dataframe(data)
    raise TableError(
        f"{where}: expected a data frame or Arrow table (pandas, polars, pyarrow, a DuckDB "
        f"relation), not {type(data).__name__}"
    )


def as_arrow(data: object, where: str = "table"):
    """`data` (as `arrow_batches` takes it) as one `pyarrow.Table`."""
    pa = _pyarrow()
    schema, batches = arrow_batches(data, where)
    return pa.Table.from_batches(list(batches), schema=schema)


def declared_types(
    names: Sequence[str], types: Sequence[str] | Mapping[str, str] | None, where: str
) -> tuple[str, ...] | None:
    """The declared type name of each column, or None, checking `types` fits the columns."""
    names = list(names)
    if types is None:
        return None
    if isinstance(types, Mapping):
        missing = [n for n in names if n not in types]
        extra = [n for n in types if n not in names]
        if extra:
            raise TableError(f"{where}: types name columns it does not have: {', '.join(extra)}")
        if missing:
            raise TableError(
                f"{where}: types must name every column or none; missing {', '.join(missing)}"
            )
        return tuple(str(types[n]) for n in names)
    types = tuple(types)
    if len(types) != len(names) or not all(isinstance(t, str) for t in types):
        raise TableError(
            f"{where}: types give {len(types)} names for {len(names)} columns ({', '.join(names)})"
        )
    return types


def drop_nulls(table, nulls: str, where: str, dropped: dict[str, int] | None = None):
    """The table without rows holding a NULL (or a float NaN): refused, or dropped and
    counted per column in `dropped` (the caller warns), or warned about here."""
    pa = _pyarrow()
    if nulls not in ("error", "drop"):
        raise TableError(f"nulls must be 'error' or 'drop', not {nulls!r}")
    if not any(column.null_count or _has_nan(pa, column) for column in table.columns):
        return table
    import pyarrow.compute as pc  # only now: its import costs a fifth of a second

    bad: dict[str, int] = {}
    keep = None
    for name, column in zip(table.column_names, table.columns, strict=True):
        missing = column.is_null(nan_is_null=True) if pa.types.is_floating(column.type) else (
            column.is_null()
        )
        count = pc.sum(missing).as_py() or 0
        if count:
            bad[name] = count
            keep = pc.invert(missing) if keep is None else pc.and_(keep, pc.invert(missing))
    if not bad:
        return table
    if nulls == "error":
        raise TableError(
            f"{where}: NULL values in column {', '.join(bad)}; facts have no NULLs: fill "
            "them, or pass nulls='drop' to leave those rows out"
        )
    if dropped is None:
        _warn_dropped(where, bad)
    else:
        for name, count in bad.items():
            dropped[name] = dropped.get(name, 0) + count
    return table.filter(keep)


def _has_nan(pa, column) -> bool:
    if not pa.types.is_floating(column.type):
        return False
    return bool(np.isnan(_numpy(pa, _array(column))).any())


def _numpy(pa, array) -> np.ndarray:
    """A numeric or boolean Arrow array without NULLs as numpy, read from its buffer.

    (`Array.to_numpy` would import pandas, half a second, to check for its types.)
    """
    kind = array.type
    data = array.buffers()[1]
    if data is None or not len(array):
        return np.empty(0, dtype=bool if pa.types.is_boolean(kind) else np.int64)
    if pa.types.is_boolean(kind):
        bits = np.unpackbits(np.frombuffer(data, dtype=np.uint8), bitorder="little")
        return bits[array.offset : array.offset + len(array)].astype(bool)
    code = "f" if pa.types.is_floating(kind) else "i" if pa.types.is_signed_integer(kind) else "u"
    dtype = np.dtype(f"{code}{kind.bit_width // 8}")
    return np.frombuffer(data, dtype=dtype, count=len(array), offset=array.offset * dtype.itemsize)


def _array(column):
    """One Arrow array of a column (its chunks joined; a lone chunk is not copied)."""
    if hasattr(column, "chunks"):
        return column.chunk(0) if column.num_chunks == 1 else column.combine_chunks()
    return column


def _warn_dropped(where: str, dropped: dict[str, int]) -> None:
    listing = ", ".join(f"{name} ({count})" for name, count in dropped.items())
    warnings.warn(f"{where}: dropped rows with NULL in column {listing}", stacklevel=4)


def intern_column(symbols: SymbolTable, column, where: str) -> np.ndarray:
    """The constant ids of one Arrow column (without NULLs), as an int64 array."""
    pa = _pyarrow()
    column = _array(column)
    kind = column.type
    if pa.types.is_dictionary(kind):
        column = column.cast(kind.value_type)
        kind = column.type
    if pa.types.is_temporal(kind):
        column = column.cast(pa.string())
        kind = column.type
    if pa.types.is_decimal(kind):
        column = column.cast(pa.float64())
        kind = column.type
    if pa.types.is_integer(kind):
        values = _numpy(pa, column)
        if values.dtype == np.uint64 and len(values) and values.max() > np.iinfo(np.int64).max:
            raise TableError(f"{where}: integers past the int64 range")
        return symbols.intern_array(values.astype(np.int64, copy=False))
    if pa.types.is_floating(kind):
        values = _numpy(pa, column).astype(np.float64, copy=False)
        if not np.isfinite(values).all():
            raise TableError(f"{where}: infinite values are not constants")
        return symbols.intern_array(values)
    if pa.types.is_boolean(kind):
        ids = symbols.intern_many(["false", "true"])
        return ids[_numpy(pa, column).astype(np.int64)]
    if pa.types.is_string(kind) or pa.types.is_large_string(kind) or _is_string_view(pa, kind):
        # Each distinct string becomes a Python object once: the dictionary, not the rows.
        encoded = column.dictionary_encode()
        ids = symbols.intern_many(encoded.dictionary.to_pylist())
        return ids[_numpy(pa, encoded.indices).astype(np.int64)]
    raise TableError(
        f"{where}: columns of type {kind} are not constants (numbers, strings, booleans, dates)"
    )


def _is_string_view(pa, kind) -> bool:
    test = getattr(pa.types, "is_string_view", None)
    return bool(test and test(kind))


def add_table(
    facts: FactBase,
    name: str,
    data: object,
    types: Sequence[str] | Mapping[str, str] | None = None,
    nulls: str = "error",
) -> Key:
    """Add the rows of `data` to `facts` as the relation `name`; returns its key.

    Batch by batch, so the interned ids of a batch are the only copy made.
    """
    pa = _pyarrow()
    where = f"table {name}"
    schema, batches = arrow_batches(data, where)
    if not len(schema):
        raise TableError(f"{where}: no columns")
    declared = declared_types(schema.names, types, where)
    key = (name, len(schema))
    dropped: dict[str, int] = {}
    for batch in batches:
        table = drop_nulls(pa.Table.from_batches([batch]), nulls, where, dropped)
        if not len(table):
            continue
        columns = [
            intern_column(facts.symbols, column, f"{where}, column {cname}")
            for cname, column in zip(table.column_names, table.columns, strict=True)
        ]
        facts.add_rows(key, np.stack(columns, axis=1))
    if dropped:
        _warn_dropped(where, dropped)
    facts.declare(*key)
    facts.columns[key] = tuple(schema.names)
    if declared is not None:
        facts.argument_types[key] = declared
    return key


# -- answers out ------------------------------------------------------------------


def _decoded(facts: FactBase, ids: np.ndarray, where: str, arrow: bool):
    """One column of ids as its values (`SymbolTable.decode`), for Arrow or pandas."""
    values = facts.symbols.decode(ids)
    if not arrow:
        return values
    pa = _pyarrow()
    try:
        return pa.array(values)
    except (pa.ArrowInvalid, pa.ArrowTypeError):
        raise TableError(f"{where} mixes numbers and atoms: Arrow columns hold one type") from None


def _names(facts: FactBase, key: Key, columns: Sequence[str] | None) -> list[str]:
    if columns is not None:
        if len(columns) != key[1]:
            raise TableError(f"{key[0]}/{key[1]}: {len(columns)} column names for {key[1]}")
        return list(columns)
    return list(facts.columns.get(key) or default_columns(key[1]))


def default_columns(arity: int) -> list[str]:
    """`arg0, arg1, ...`: the columns of a relation that came from no table."""
    return [f"arg{i}" for i in range(arity)]


def to_arrow(facts: FactBase, name: str, arity: int, columns: Sequence[str] | None = None):
    """The facts of `name/arity` as a `pyarrow.Table`, one column per argument."""
    pa = _pyarrow()
    rows = facts.relation(name, arity)
    names = _names(facts, (name, arity), columns)
    arrays = [
        _decoded(facts, rows[:, c], f"{name}/{arity} column {names[c]}", arrow=True)
        for c in range(arity)
    ]
    return pa.table(dict(zip(names, arrays, strict=True)))


def to_pandas(facts: FactBase, name: str, arity: int, columns: Sequence[str] | None = None):
    """The facts of `name/arity` as a pandas DataFrame, one column per argument."""
    try:
        import pandas as pd
    except ImportError:
        raise TableError("to_pandas needs pandas: pip install 'foilkit[tables]'") from None
    rows = facts.relation(name, arity)
    names = _names(facts, (name, arity), columns)
    data = {
        names[c]: _decoded(facts, rows[:, c], f"{name}/{arity} column {names[c]}", arrow=False)
        for c in range(arity)
    }
    return pd.DataFrame(data, columns=names)


def intern_frame(symbols: SymbolTable, data: object, arity: int, where: str) -> np.ndarray:
    """The rows of a frame of `arity` columns as an (n, arity) id array."""
    table = drop_nulls(as_arrow(data, where), "error", where)
    if table.num_columns != arity:
        raise TableError(
            f"{where}: {table.num_columns} columns ({', '.join(table.column_names)}) for "
            f"{arity} arguments"
        )
    columns = [
        intern_column(symbols, column, f"{where}, column {cname}")
        for cname, column in zip(table.column_names, table.columns, strict=True)
    ]
    if not columns:
        return np.empty((len(table), 0), dtype=np.int64)
    return np.stack(columns, axis=1)


def like(data: object, values: np.ndarray, name: str):
    """A boolean column `values` in the library of `data` (pandas, polars, Arrow)."""
    module = type(data).__module__.split(".")[0]
    if module == "pandas":
        import pandas as pd

        return pd.Series(values, index=data.index, name=name)
    if module == "polars":
        import polars as pl

        return pl.Series(name, values)
    pa = _pyarrow()
    return pa.array(values)


# -- databases ------------------------------------------------------------------


def read_database(
    con: object,
    tables: Iterable[str] | None = None,
    nulls: str = "error",
    types: Mapping[str, Sequence[str] | Mapping[str, str]] | None = None,
    facts: FactBase | None = None,
) -> FactBase:
    """A fact base holding each table of a DuckDB or SQLite connection (or `tables`).

    Views count as tables; relations are named after their tables. `types` maps
    a table to its columns' type names, `nulls="drop"` leaves out rows with a
    NULL (with a warning) instead of refusing them; `facts` is added to instead
    of a new fact base.

        >>> import sqlite3, foilkit
        >>> con = sqlite3.connect(":memory:")
        >>> _ = con.execute("CREATE TABLE parent (p TEXT, c TEXT)")
        >>> _ = con.execute("INSERT INTO parent VALUES ('ann', 'bob')")
        >>> [str(a) for a in foilkit.read_database(con)]
        ['parent(ann,bob)']
    """
    types = types or {}
    from .facts import FactBase

    out = facts if facts is not None else FactBase()
    kind = _database_kind(con)
    available = _table_names(con, kind)
    wanted = available if tables is None else list(tables)
    unknown = [t for t in wanted if t not in available]
    if unknown:
        raise TableError(
            f"no table {', '.join(unknown)} in the database; it has "
            f"{', '.join(available) or 'no tables'}"
        )
    for table in wanted:
        if kind == "duckdb":
            query = con.sql(f"SELECT * FROM {quote_identifier(table)}")
            add_table(out, table, query, types=types.get(table), nulls=nulls)
        else:
            key = _add_sqlite_table(out, con, table, nulls)
            declared = declared_types(out.columns[key], types.get(table), f"table {table}")
            if declared is not None:
                out.argument_types[key] = declared
    return out


def write_database(con: object, facts: FactBase, keys: Iterable[Key] | None = None) -> None:
    """Write relations of `facts` (all, or `keys`) as tables of a DuckDB or SQLite
    connection, named after their predicates, columns as in `FactBase.to_arrow`."""
    kind = _database_kind(con)
    for key in facts.predicates() if keys is None else list(keys):
        name = quote_identifier(key[0])
        if kind == "duckdb":
            table = to_arrow(facts, *key)
            con.register("foilkit_upload", table)
            try:
                con.execute(f"CREATE TABLE {name} AS SELECT * FROM foilkit_upload")
            finally:
                con.unregister("foilkit_upload")
            continue
        names = _names(facts, key, None)
        cols = ", ".join(quote_identifier(c) for c in names)
        con.execute(f"CREATE TABLE {name} ({cols})")
        values = facts.symbols._values
        rows = ([values[i] for i in row] for row in facts.relation(*key).tolist())
        marks = ", ".join("?" for _ in names)
        con.executemany(f"INSERT INTO {name} VALUES ({marks})", rows)
    if kind == "sqlite":
        con.commit()


def quote_identifier(name: str) -> str:
    """`name` as a SQL identifier: bare when it is a plain lower-case word that is no
    keyword, else in double quotes (as DuckDB and SQLite both read them)."""
    if _PLAIN.fullmatch(name) and name not in _KEYWORDS:
        return name
    return '"' + name.replace('"', '""') + '"'


_PLAIN = re.compile(r"[a-z_][a-z0-9_]*")
# Reserved in DuckDB or SQLite (or the SQL standard), so never left bare.
_KEYWORDS = frozenset(
    "abort action add after all alter analyze and any array as asc attach autoincrement before "
    "begin between both by cascade case cast check collate column commit conflict constraint "
    "create cross current current_date current_time current_timestamp database default "
    "deferrable deferred delete desc detach distinct do drop each else end escape except "
    "exclude exclusive exists explain fail false fetch filter first following for foreign from "
    "full glob group groups having if ignore immediate in index indexed initially inner insert "
    "instead intersect into is isnull join key last lateral leading left like limit match "
    "natural no not nothing notnull null nulls of offset on only or order others outer over "
    "partition pivot plan pragma preceding primary qualify query raise range recursive "
    "references regexp reindex release rename replace restrict returning right rollback row "
    "rows savepoint select set some table temp temporary then ties to trailing transaction "
    "trigger true unbounded union unique unpivot update user using vacuum values view virtual "
    "when where window with without".split()
)


def _database_kind(con: object) -> str:
    if isinstance(con, sqlite3.Connection):
        return "sqlite"
    if type(con).__module__.split(".")[0].lstrip("_") == "duckdb" and hasattr(con, "sql"):
        return "duckdb"
    raise TableError(
        f"expected a DuckDB or SQLite connection, not {type(con).__name__} "
        "(for a data frame use FactBase.from_dataframe)"
    )


def _table_names(con, kind: str) -> list[str]:
    if kind == "duckdb":
        query = (
            "SELECT table_name FROM information_schema.tables "
            "WHERE table_schema = current_schema() ORDER BY table_name"
        )
        return [row[0] for row in con.execute(query).fetchall()]
    query = (
        "SELECT name FROM sqlite_master WHERE type IN ('table', 'view') "
        "AND name NOT LIKE 'sqlite_%' ORDER BY name"
    )
    return [row[0] for row in con.execute(query).fetchall()]


def _add_sqlite_table(facts: FactBase, con, table: str, nulls: str) -> Key:
    # SQLite's columns may hold values of several types, so each batch is interned as
    # Python values (SQLite's API gives one tuple per row anyway).
    where = f"table {table}"
    cursor = con.execute(f"SELECT * FROM {quote_identifier(table)}")
    names = tuple(d[0] for d in cursor.description)
    key = (table, len(names))
    if not names:
        raise TableError(f"{where}: no columns")
    dropped: dict[str, int] = {}
    while batch := cursor.fetchmany(_SQLITE_BATCH):
        for c, cname in enumerate(names):
            count = sum(1 for row in batch if row[c] is None)
            if count:
                dropped[cname] = dropped.get(cname, 0) + count
        if dropped:
            if nulls == "error":
                listing = ", ".join(dropped)
                raise TableError(
                    f"{where}: NULL values in column {listing}; facts have no NULLs: fill "
                    "them, or pass nulls='drop' to leave those rows out"
                )
            batch = [row for row in batch if None not in row]
        flat = [_sqlite_value(v, where) for row in batch for v in row]
        ids = facts.symbols.intern_many(flat)
        facts.add_rows(key, ids.reshape(len(batch), len(names)))
    if dropped:
        listing = ", ".join(f"{n} ({c})" for n, c in dropped.items())
        warnings.warn(f"{where}: dropped rows with NULL in column {listing}", stacklevel=3)
    facts.declare(*key)
    facts.columns[key] = names
    return key


def _sqlite_value(value: object, where: str):
    if isinstance(value, str | int | float):
        return value
    raise TableError(f"{where}: {type(value).__name__} values are not constants")


def open_database(path: str):
    """A read-only connection to a DuckDB or SQLite file, told apart by its header."""
    from pathlib import Path

    file = Path(path)
    if not file.is_file():
        raise TableError(f"{path}: no such database file")
    with open(file, "rb") as fh:
        header = fh.read(16)
    if header.startswith(b"SQLite format 3"):
        return sqlite3.connect(f"file:{file}?mode=ro", uri=True)
    try:
        import duckdb
    except ImportError:
        raise TableError(
            f"{path}: DuckDB files need duckdb: pip install 'foilkit[tables]'"
        ) from None
    try:
        return duckdb.connect(str(file), read_only=True)
    except duckdb.Error as err:
        raise TableError(f"{path}: not a DuckDB or SQLite database ({err})") from None


# -- tasks ------------------------------------------------------------------------


def task_from_tables(
    background: object,
    target: object,
    label: str | None = None,
    *,
    predicate: str | None = None,
    types: Mapping[str, Sequence[str] | Mapping[str, str]] | None = None,
    nulls: str = "error",
    **kwargs: object,
):
    """The `Task.from_tables` reader (see there)."""
    from .facts import FactBase
    from .task import Task

    types = dict(types or {})
    target_name = target if isinstance(target, str) else None
    if target_name is not None:
        predicate = predicate or target_name
    elif predicate is None:
        raise TableError("a target given as a table needs predicate=NAME, the relation to learn")
    if isinstance(background, FactBase):
        facts = background
    elif isinstance(background, Mapping):
        facts = FactBase()
        for name, table in background.items():
            if name != target_name:
                add_table(facts, name, table, types=types.get(name), nulls=nulls)
    else:
        kind = _database_kind(background)
        names = [t for t in _table_names(background, kind) if t != target_name]
        facts = read_database(background, tables=names, nulls=nulls, types=types)
    table = _target_table(background, target, predicate)
    where = f"target table {predicate}"
    table = drop_nulls(as_arrow(table, where), nulls, where)
    names = list(table.column_names)
    labels = None
    if label is not None:
        if label not in names:
            raise TableError(f"{where}: no label column {label!r}; it has {', '.join(names)}")
        labels = _labels(table.column(label), f"{where}, label column {label}")
        table = table.drop_columns([label])
    if not table.num_columns:
        raise TableError(f"{where}: no argument columns")
    ids = intern_frame(facts.symbols, table, table.num_columns, where)
    values = facts.symbols._values
    rows = [tuple(values[i] for i in row) for row in ids.tolist()]
    if labels is None:
        pos, neg = list(dict.fromkeys(rows)), None
    else:
        pos = list(dict.fromkeys(r for r, ok in zip(rows, labels, strict=True) if ok))
        neg = list(dict.fromkeys(r for r, ok in zip(rows, labels, strict=True) if not ok))
    target_types = types.get(predicate)
    if isinstance(target_types, Mapping):
        target_types = {k: v for k, v in target_types.items() if k != label}
    declared_target = declared_types(table.column_names, target_types, where)
    declared = dict(facts.argument_types)
    if declared_target is not None:
        declared[(predicate, table.num_columns)] = declared_target
    facts.columns[(predicate, table.num_columns)] = tuple(table.column_names)
    kwargs.setdefault("name", predicate)
    if declared and "types" not in kwargs:
        kwargs["types"] = declared
    return Task(facts, predicate, table.num_columns, pos=pos, neg=neg, **kwargs)


def _target_table(background: object, target: object, predicate: str):
    if not isinstance(target, str):
        return target
    if isinstance(background, Mapping):
        if target not in background:
            raise TableError(
                f"no target table {target!r}; the tables are {', '.join(background) or 'none'}"
            )
        return background[target]
    from .facts import FactBase

    if isinstance(background, FactBase):
        raise TableError(
            f"target {target!r} names a table, but the background is a FactBase: "
            "pass the target's table itself (with predicate=)"
        )
    kind = _database_kind(background)
    if target not in _table_names(background, kind):
        raise TableError(
            f"no target table {target!r} in the database; it has "
            f"{', '.join(_table_names(background, kind)) or 'no tables'}"
        )
    if kind == "duckdb":
        return background.sql(f"SELECT * FROM {quote_identifier(target)}")
    cursor = background.execute(f"SELECT * FROM {quote_identifier(target)}")
    names = [d[0] for d in cursor.description]
    pa = _pyarrow()
    rows = cursor.fetchall()
    try:
        return pa.table({n: pa.array([r[i] for r in rows]) for i, n in enumerate(names)})
    except (pa.ArrowInvalid, pa.ArrowTypeError) as err:
        raise TableError(f"target table {target}: a column mixes types ({err})") from None


def _labels(column, where: str) -> np.ndarray:
    pa = _pyarrow()
    if pa.types.is_boolean(column.type):
        return _numpy(pa, _array(column))
    if pa.types.is_integer(column.type):
        values = _numpy(pa, _array(column))
        if np.isin(values, [0, 1]).all():
            return values.astype(bool)
    raise TableError(f"{where}: labels are booleans (or 0/1), not {column.type}")
