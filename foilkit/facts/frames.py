"""Frames in and out: data frames and Arrow tables as relations of a fact base.

One table is one relation, each column an argument. Columns are converted a
whole column at a time through Arrow: integers and floats stay numbers (so
threshold literals work on them), strings become constants, booleans the
atoms `true` / `false`, dates and times their ISO text. Python objects are
made once per distinct value, never once per row.

    >>> import pyarrow as pa
    >>> from foilkit.facts.factbase import FactBase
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

import warnings
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np

from ..errors import FoilkitError

if TYPE_CHECKING:
    from .factbase import FactBase
    from .symbols import SymbolTable

Key = tuple[str, int]

# Rows converted at a time: bounds the temporary arrays of a big table.
_BATCH = 1 << 18


class TableError(FoilkitError):
    """A table that cannot be read as a relation (or written from one)."""


def pyarrow_module():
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
    pa = pyarrow_module()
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
    pa = pyarrow_module()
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
    pa = pyarrow_module()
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
    return bool(np.isnan(to_numpy(pa, column_array(column))).any())


def to_numpy(pa, array) -> np.ndarray:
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


def column_array(column):
    """One Arrow array of a column (its chunks joined; a lone chunk is not copied)."""
    if hasattr(column, "chunks"):
        return column.chunk(0) if column.num_chunks == 1 else column.combine_chunks()
    return column


def _warn_dropped(where: str, dropped: dict[str, int]) -> None:
    listing = ", ".join(f"{name} ({count})" for name, count in dropped.items())
    warnings.warn(f"{where}: dropped rows with NULL in column {listing}", stacklevel=4)


def intern_column(symbols: SymbolTable, column, where: str) -> np.ndarray:
    """The constant ids of one Arrow column (without NULLs), as an int64 array."""
    pa = pyarrow_module()
    column = column_array(column)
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
        values = to_numpy(pa, column)
        if values.dtype == np.uint64 and len(values) and values.max() > np.iinfo(np.int64).max:
            raise TableError(f"{where}: integers past the int64 range")
        return symbols.intern_array(values.astype(np.int64, copy=False))
    if pa.types.is_floating(kind):
        values = to_numpy(pa, column).astype(np.float64, copy=False)
        if not np.isfinite(values).all():
            raise TableError(f"{where}: infinite values are not constants")
        return symbols.intern_array(values)
    if pa.types.is_boolean(kind):
        ids = symbols.intern_many(["false", "true"])
        return ids[to_numpy(pa, column).astype(np.int64)]
    if pa.types.is_string(kind) or pa.types.is_large_string(kind) or _is_string_view(pa, kind):
        # Each distinct string becomes a Python object once: the dictionary, not the rows.
        encoded = column.dictionary_encode()
        ids = symbols.intern_many(encoded.dictionary.to_pylist())
        return ids[to_numpy(pa, encoded.indices).astype(np.int64)]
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
    pa = pyarrow_module()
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
    pa = pyarrow_module()
    try:
        return pa.array(values)
    except (pa.ArrowInvalid, pa.ArrowTypeError):
        raise TableError(f"{where} mixes numbers and atoms: Arrow columns hold one type") from None


def column_names(facts: FactBase, key: Key, columns: Sequence[str] | None) -> list[str]:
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
    pa = pyarrow_module()
    rows = facts.relation(name, arity)
    names = column_names(facts, (name, arity), columns)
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
    names = column_names(facts, (name, arity), columns)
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
    pa = pyarrow_module()
    return pa.array(values)
