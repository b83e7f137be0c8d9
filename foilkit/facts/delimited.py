"""Facts from delimited text: CSV, TSV and Soufflé's `.facts` files, one fact a row.

A file holds the facts of one predicate, one row each, one argument a field.
A field written as a number is that number (`7`, `-2`, `0.5`), anything else
a constant as it is written. Files of unsigned integers (graphs, exported id
tables) are checked and parsed as byte arrays by numpy, a block at a time,
with no Python code per row; other files go through the `csv` module.

    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "edge.facts"
    >>> _ = path.write_text("1\\t2\\n2\\t3\\n")
    >>> read_delimited(path).relation("edge", 2).shape
    (2, 2)
"""

from __future__ import annotations

import csv
import os
import re
from collections.abc import Iterable, Iterator
from pathlib import Path

import numpy as np

from ..errors import FileError, ParseError
from ..fileio import text_blocks
from .factbase import FactBase
from .symbols import Value

#: File endings read as facts, with their field delimiter and whether a header row
#: comes first: Soufflé's `.facts` (tab, no header), TSV, and CSV (comma, a header).
KINDS = {".facts": ("\t", False), ".tsv": ("\t", False), ".csv": (",", True)}

_INT = re.compile(r"[-+]?\d+\Z")
_FLOAT = re.compile(r"[-+]?(\d+\.\d*|\.\d+|\d+)([eE][-+]?\d+)?\Z")
#: Digits of the widest number the byte path reads (below 2**63).
_DIGITS = 18
#: What each byte is to the integer path: a digit, a line end, the delimiter (set per
#: file) or anything else (0), which sends the block to the general path.
_DIGIT, _END, _SEP = 1, 2, 3
_BYTE_KINDS = np.zeros(256, dtype=np.uint8)
_BYTE_KINDS[ord("0") : ord("9") + 1] = _DIGIT
_BYTE_KINDS[ord("\n")] = _END


def read_delimited(
    path: str | os.PathLike,
    name: str | None = None,
    factbase: FactBase | None = None,
    *,
    delimiter: str | None = None,
    header: bool | None = None,
    arity: int | None = None,
) -> FactBase:
    """Add the rows of one delimited file as facts of `name` (the file's stem unless
    given) to `factbase` (a new one unless given), and return it.

    `delimiter` and `header` default by the file's ending (`KINDS`): tab and no
    header for `.facts` and `.tsv`, comma and a header row for `.csv`. Every row
    must have as many fields as the first (or as `arity`, or the header row, when
    there is one); an empty field, a ragged row or a file that is not UTF-8 text
    is an error naming the file and line. A file without rows is an empty
    relation when its arity is known, else an error.
    """
    path = Path(path)
    kind = KINDS.get(path.suffix.lower(), (",", False))
    delimiter = kind[0] if delimiter is None else delimiter
    header = kind[1] if header is None else header
    if len(delimiter) != 1 or delimiter in "\r\n\"":
        raise ValueError(f"delimiter must be one character other than a quote or line end, "
                         f"not {delimiter!r}")
    name = path.stem if name is None else name
    facts = factbase if factbase is not None else FactBase()
    shown = os.fspath(path)
    reader = _Rows(shown, delimiter)
    blocks = text_blocks(path, error=FileError, what="facts")
    for block in _after_header(blocks, reader) if header else blocks:
        if arity is None:
            arity = reader.header_width
        numbers = None if reader.quoted else _integer_rows(block, delimiter, arity)
        if numbers is not None:
            arity = numbers.shape[1]
            facts.add_rows((name, arity), facts.symbols.intern_array(numbers))
            reader.line += len(numbers)
            continue
        arity = _add(facts, name, reader.rows(block, arity), arity)
    if reader.pending:
        arity = _add(facts, name, reader.rows("", arity, final=True), arity)
    arity = reader.header_width if arity is None else arity
    if arity is None:
        raise ParseError(f"no rows of {name}: an empty facts file needs its arity given "
                         "(arity=) or a header row", filename=shown)
    facts.declare(name, arity)
    return facts


def _add(facts: FactBase, name: str, rows: Iterator[tuple], arity: int | None) -> int | None:
    """Add `rows` as facts of `name`; the arity they have (`arity` when none)."""
    tuples = list(rows)
    if not tuples:
        return arity
    facts.add_tuples(name, tuples, arity=len(tuples[0]))
    return len(tuples[0])


def read_facts_files(
    paths: Iterable[str | os.PathLike], factbase: FactBase | None = None
) -> FactBase:
    """`read_delimited` for every file given, and every `.facts`, `.tsv` and `.csv`
    file of each folder given, each the facts of the predicate its stem names.

    Two files of one folder that name one predicate (`edge.csv` and `edge.facts`)
    are an error: which to read is the caller's choice, so name the file.
    """
    facts = factbase if factbase is not None else FactBase()
    for path in map(Path, paths):
        if path.is_dir():
            found = facts_files(path)
            stems: dict[str, Path] = {}
            for p in found:
                if p.stem in stems:
                    raise FileError(f"{os.fspath(stems[p.stem])} and {os.fspath(p)} both hold "
                                    f"facts of {p.stem}: name the one to read")
                stems[p.stem] = p
            for p in found:
                read_delimited(p, factbase=facts)
        elif path.exists() or path.suffix.lower() in KINDS:
            read_delimited(path, factbase=facts)
        else:
            raise FileError(f"{os.fspath(path)}: no such facts file or folder")
    return facts


def _after_header(blocks: Iterator[str], reader: _Rows) -> Iterator[str]:
    """The blocks with the first line (the column names) left out."""
    for block in blocks:
        if reader.line == 0:
            end = block.find("\n")
            first = block if end < 0 else block[:end]
            reader.header_width = len(next(csv.reader([first], delimiter=reader.delimiter), []))
            reader.line = 1
            if end < 0:
                continue
            block = block[end + 1 :]
        yield block


def _integer_rows(block: str, delimiter: str, arity: int | None) -> np.ndarray | None:
    """The rows of `block` as an int64 array when every line is unsigned integers
    between single delimiters (each line `arity` fields, when known), else None.

        >>> _integer_rows("1,2\\n30,4\\n", ",", None).tolist()
        [[1, 2], [30, 4]]
        >>> _integer_rows("1,2\\n3\\n", ",", None) is None
        True
    """
    if not block:
        return np.empty((0, arity or 0), dtype=np.int64) if arity else None
    if not block.endswith("\n"):
        block += "\n"
    if not block.isascii():
        return None
    data = block.encode()
    kinds = _BYTE_KINDS.copy()
    kinds[ord(delimiter)] = _SEP
    kind = kinds[np.frombuffer(data, dtype=np.uint8)]
    if not kind.all():
        return None
    bounds = np.flatnonzero(kind >= _END)
    # No field is empty or wider than int64 holds.
    gaps = np.diff(bounds, prepend=-1)
    if int(gaps.min()) < 2 or int(gaps.max()) > _DIGITS + 1:
        return None
    ends = kind[bounds] == _END
    n_lines = int(np.count_nonzero(ends))
    if len(bounds) % n_lines:
        return None
    width = len(bounds) // n_lines
    # Every line has `width` fields exactly when each width-th bound is a line end.
    if arity is not None and width != arity or not ends[width - 1 :: width].all():
        return None
    if delimiter != "\t":
        # Tabs and line ends are both whitespace to numpy; other delimiters are not.
        data = data.replace(delimiter.encode(), b" ")
    numbers = np.fromstring(data, dtype=np.int64, sep=" ")
    if numbers.size != n_lines * width:
        return None
    return numbers.reshape(n_lines, width)


class _Rows:
    """The general reader: `csv` rows of a file's blocks, as tuples of values, with
    the file's line numbers for errors. A block ending inside a quoted field is
    finished with the next."""

    def __init__(self, filename: str, delimiter: str) -> None:
        self.filename = filename
        self.delimiter = delimiter
        self.line = 0
        self.pending = ""
        self.quoted = False
        #: Fields of the header row, when the file has one.
        self.header_width: int | None = None

    def rows(self, block: str, arity: int | None, final: bool = False) -> Iterator[tuple]:
        text = self.pending + block
        self.pending = ""
        if '"' in text:
            self.quoted = True
            if not final and _open_quote(text):
                self.pending = text
                return
        lines = text.splitlines(keepends=True)
        reader = csv.reader(lines, delimiter=self.delimiter, strict=True)
        first = self.line
        try:
            for fields in reader:
                self.line = first + reader.line_num
                if not fields:
                    continue
                if arity is None:
                    arity = len(fields)
                if len(fields) != arity:
                    raise self.error(f"{_fields(len(fields))} where the relation has "
                                     f"{_fields(arity)}")
                yield tuple(_value(f, self) for f in fields)
        except csv.Error as err:
            self.line = first + max(reader.line_num, 1)
            raise self.error(str(err)) from None
        self.line = first + len(lines)

    def error(self, message: str) -> ParseError:
        return ParseError(message, line=self.line, filename=self.filename)


def _fields(n: int) -> str:
    return f"{n} field" + ("" if n == 1 else "s")


def _open_quote(text: str) -> bool:
    # Quotes pair up inside a field ("" is an escaped quote), so an odd count means
    # the text ends inside one.
    return text.count('"') % 2 == 1


def _value(field: str, rows: _Rows) -> Value:
    if not field:
        raise rows.error("an empty field: every argument of a fact needs a value")
    if _INT.match(field):
        return int(field)
    if _FLOAT.match(field):
        return float(field)
    return field


def facts_files(folder: str | os.PathLike) -> list[Path]:
    """The files of `folder` that `read_facts_files` reads, sorted by name."""
    return sorted(p for p in Path(folder).iterdir() if p.suffix.lower() in KINDS and p.is_file())
