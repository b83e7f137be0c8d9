"""Write rows of symbol ids as text, chunk by chunk, without a Python string per row.

`foilkit datalog` prints millions of answers through this. Each distinct
constant is rendered once into a byte buffer; a chunk of rows then becomes
one gather from that buffer (the cells and the literal text around them are
byte ranges, concatenated with one `np.repeat`), written as one bytes object.

    >>> import io
    >>> from foilkit.facts.symbols import SymbolTable
    >>> symbols = SymbolTable()
    >>> rows = symbols.intern_many([1, "a b", 2, "c"]).reshape(2, 2)
    >>> out = io.BytesIO()
    >>> write_rows(out, symbols, "p", [rows], "prolog")
    2
    >>> print(out.getvalue().decode(), end="")
    p(1,'a b').
    p(2,c).
    >>> out = io.BytesIO(); _ = write_rows(out, symbols, "p", [rows], "csv")
    >>> print(out.getvalue().decode(), end="")
    1,a b
    2,c
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import BinaryIO

import numpy as np

from ..facts.rows import unique_values
from ..facts.symbols import SymbolTable, Value
from ..language.terms import Const, quote_atom

FORMATS = ("prolog", "tsv", "csv")
#: Rows per chunk of output: a few MB of text.
CHUNK = 1 << 18


def _plain(value: Value) -> str:
    if isinstance(value, str):
        return value
    return repr(value) if isinstance(value, float) else str(value)


def _tsv(value: Value) -> str:
    text = _plain(value)
    if isinstance(value, str) and any(c in text for c in "\\\t\n\r"):
        text = text.replace("\\", "\\\\").replace("\t", "\\t").replace("\n", "\\n")
        text = text.replace("\r", "\\r")
    return text


def _csv(value: Value) -> str:
    text = _plain(value)
    if isinstance(value, str) and (
        not text or any(c in text for c in ',"\n\r') or text != text.strip()
    ):
        return '"' + text.replace('"', '""') + '"'
    return text


def _prolog(value: Value) -> str:
    return str(Const(value))


_RENDER = {"prolog": _prolog, "tsv": _tsv, "csv": _csv}


class _Texts:
    """The text of each constant met so far, as byte ranges of one buffer."""

    def __init__(self, symbols: SymbolTable, fmt: str) -> None:
        self.symbols = symbols
        self.render = _RENDER[fmt]
        self.start = np.full(len(symbols), -1, dtype=np.int64)
        self.length = np.zeros(len(symbols), dtype=np.int64)
        self.parts: list[bytes] = []
        self.size = 0
        self.buffer = np.empty(0, dtype=np.uint8)
        self._padded: np.ndarray | None = None
        self._padded_size = -1

    def padded(self) -> np.ndarray | None:
        """Each text as a row of NUL-padded bytes (rows of ids without text are
        empty), or None when some text is long or holds a NUL."""
        if self._padded is not None and self._padded_size == self.size:
            return self._padded
        width = int(self.length.max()) if len(self.length) else 0
        if width > _PADDED_MAX or b"\0" in self.buffer.tobytes():
            return None
        padded = np.zeros((len(self.length), width), dtype=np.uint8)
        have = np.flatnonzero(self.length)
        lengths = self.length[have]
        rows = np.repeat(have, lengths)
        ends = np.cumsum(lengths)
        cols = np.arange(int(ends[-1]) if len(ends) else 0) - np.repeat(ends - lengths, lengths)
        padded[rows, cols] = self.buffer[np.repeat(self.start[have], lengths) + cols]
        self._padded, self._padded_size = padded, self.size
        return padded

    def add(self, ids: np.ndarray) -> None:
        """Render the constants of `ids` that have no text yet."""
        fresh = unique_values(ids[self.start[ids] < 0])
        if not len(fresh):
            return
        values = self.symbols.values(fresh.tolist())
        texts = None
        if all(v.__class__ is int for v in values):
            try:
                texts = np.array(values, dtype=np.int64).astype(str).tolist()
            except OverflowError:
                pass
        if texts is None:
            texts = [self.render(v) for v in values]
        data = [t.encode() for t in texts]
        lengths = np.fromiter(map(len, data), dtype=np.int64, count=len(data))
        self.start[fresh] = self.size + np.cumsum(lengths) - lengths
        self.length[fresh] = lengths
        self.parts.append(b"".join(data))
        self.size += int(lengths.sum())
        self.buffer = np.frombuffer(b"".join(self.parts), dtype=np.uint8)
        self.parts = [self.buffer.tobytes()]


def write_rows(
    out: BinaryIO,
    symbols: SymbolTable,
    name: str,
    chunks: Iterable[np.ndarray],
    fmt: str = "prolog",
) -> int:
    """Write the rows of `chunks` ((n, arity) id arrays) as lines of `fmt`; the row count.

    prolog: `name(a,b).` with constants quoted as the parser reads them back;
    tsv: tab-separated values (backslash escapes for tabs and newlines in atoms);
    csv: comma-separated, atoms quoted where CSV needs it.
    """
    if fmt not in FORMATS:
        raise ValueError(f"unknown format {fmt!r}: use one of {', '.join(FORMATS)}")
    texts = _Texts(symbols, fmt)
    total = 0
    for rows in chunks:
        n, arity = rows.shape
        total += n
        if not n:
            continue
        if arity == 0:
            out.write((f"{quote_atom(name)}.\n" if fmt == "prolog" else "\n").encode() * n)
            continue
        if fmt == "prolog":
            literals = [f"{quote_atom(name)}(", *([","] * (arity - 1)), ").\n"]
        else:
            literals = ["", *(["\t" if fmt == "tsv" else ","] * (arity - 1)), "\n"]
        for start in range(0, n, CHUNK):
            out.write(_format(texts, rows[start : start + CHUNK], literals))
    return total


#: Texts up to this many bytes are also kept padded with NULs to one width, for `_format`.
_PADDED_MAX = 24


def _format(texts: _Texts, rows: np.ndarray, literals: list[str]) -> bytes:
    """One chunk of rows as bytes: literal, cell, literal, ..., cell, literal per row.

    Short texts (the usual case) are copied as fixed-width byte blocks, NUL-padded,
    and the padding dropped by one mask: byte arrays, not an index per byte.
    """
    n, arity = rows.shape
    texts.add(rows.reshape(-1))
    padded = texts.padded()
    if padded is None or any("\0" in s for s in literals):
        return _format_gather(texts, rows, literals)
    blocks = []
    for c, lit in enumerate(literals):
        if lit:
            block = np.frombuffer(lit.encode(), dtype=np.uint8)
            blocks.append(np.broadcast_to(block, (n, len(block))))
        if c < arity:
            blocks.append(padded[rows[:, c]])
    out = np.concatenate(blocks, axis=1)
    return out[out != 0].tobytes()


def _format_gather(texts: _Texts, rows: np.ndarray, literals: list[str]) -> bytes:
    n, arity = rows.shape
    lit = [s.encode() for s in literals]
    # The literals sit after the constants' texts in one source buffer.
    base = texts.size
    source = np.concatenate([texts.buffer, np.frombuffer(b"".join(lit), dtype=np.uint8)])
    lit_start = base + np.cumsum([0] + [len(s) for s in lit[:-1]])
    starts = np.empty((n, 2 * arity + 1), dtype=np.int64)
    lengths = np.empty((n, 2 * arity + 1), dtype=np.int64)
    for i, s in enumerate(lit):
        starts[:, 2 * i] = lit_start[i]
        lengths[:, 2 * i] = len(s)
    for c in range(arity):
        ids = rows[:, c]
        starts[:, 2 * c + 1] = texts.start[ids]
        lengths[:, 2 * c + 1] = texts.length[ids]
    starts, lengths = starts.reshape(-1), lengths.reshape(-1)
    keep = lengths > 0
    if not keep.all():
        starts, lengths = starts[keep], lengths[keep]
    ends = np.cumsum(lengths)
    # Output byte j of segment s comes from starts[s] + (j - first byte of s).
    index = np.repeat(starts - (ends - lengths), lengths)
    index += np.arange(int(ends[-1]), dtype=np.int64)
    return source[index].tobytes()


def sorted_chunks(symbols: SymbolTable, chunks: Iterable[np.ndarray], arity: int):
    """The rows of `chunks` in the standard order of terms (column by column),
    again in chunks of at most `CHUNK` rows.

    The rows are packed into one int64 key of their constants' ranks and the
    keys sorted in place; each output chunk is unpacked from them, so the
    sorted rows never exist all at once. Where two constants share a rank (1
    and 1.0) or the ranks do not fit one key, the rows are sorted whole.
    """
    from ..facts.codec import RowCodec

    ranks = symbols.ranks()
    top = int(ranks.max()) + 1 if len(ranks) else 1
    codec = RowCodec(arity, top)
    by_rank = np.empty(top, dtype=np.int64)
    by_rank[ranks] = np.arange(len(ranks))
    if arity == 0 or not codec.positional or top != len(ranks):
        rows = [c for c in chunks]
        if not rows:
            return
        rows = np.concatenate(rows)
        order = np.lexsort(ranks[rows].T[::-1]) if arity else np.arange(len(rows))
        for start in range(0, len(rows), CHUNK):
            yield rows[order[start : start + CHUNK]]
        return
    parts = [codec.encode([ranks[c[:, j]] for j in range(arity)]) for c in chunks]
    if not parts:
        return
    keys = np.concatenate(parts) if len(parts) > 1 else parts[0]
    del parts
    keys.sort()
    for start in range(0, len(keys), CHUNK):
        yield by_rank[codec.decode(keys[start : start + CHUNK], order="C")]
