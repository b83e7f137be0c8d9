"""Databases in and out, and learning tasks from tables.

`read_database` loads each table of a DuckDB or SQLite connection as one
relation (columns converted as in `foilkit.facts.frames`), `write_database` stores
a fact base's relations as tables, and `task_from_tables` is
`Task.from_tables`. These need the `tables` extra (pyarrow; duckdb as you use it).
"""

from __future__ import annotations

import re
import sqlite3
import warnings
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import TypeVar

import numpy as np

from ..facts.factbase import FactBase
from ..facts.frames import (
    TableError,
    add_table,
    as_arrow,
    column_array,
    column_names,
    declared_types,
    drop_nulls,
    intern_frame,
    pyarrow_module,
    to_arrow,
    to_numpy,
)

Key = tuple[str, int]
T = TypeVar("T")

# Rows fetched from SQLite at a time (its API hands out one tuple per row).
_SQLITE_BATCH = 1 << 16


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
        names = column_names(facts, key, None)
        cols = ", ".join(quote_identifier(c) for c in names)
        con.execute(f"CREATE TABLE {name} ({cols})")
        values = facts.symbols.values_by_id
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
    make: Callable[..., T],
    **kwargs: object,
) -> T:
    """The `Task.from_tables` reader (see there); `make` builds the task (the Task class)."""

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
    values = facts.symbols.values_by_id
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
    return make(facts, predicate, table.num_columns, pos=pos, neg=neg, **kwargs)


def _target_table(background: object, target: object, predicate: str):
    if not isinstance(target, str):
        return target
    if isinstance(background, Mapping):
        if target not in background:
            raise TableError(
                f"no target table {target!r}; the tables are {', '.join(background) or 'none'}"
            )
        return background[target]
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
    pa = pyarrow_module()
    rows = cursor.fetchall()
    try:
        return pa.table({n: pa.array([r[i] for r in rows]) for i, n in enumerate(names)})
    except (pa.ArrowInvalid, pa.ArrowTypeError) as err:
        raise TableError(f"target table {target}: a column mixes types ({err})") from None


def _labels(column, where: str) -> np.ndarray:
    pa = pyarrow_module()
    if pa.types.is_boolean(column.type):
        return to_numpy(pa, column_array(column))
    if pa.types.is_integer(column.type):
        values = to_numpy(pa, column_array(column))
        if np.isin(values, [0, 1]).all():
            return values.astype(bool)
    raise TableError(f"{where}: labels are booleans (or 0/1), not {column.type}")
