"""Reading and writing the files of all three packages: one way each.

`read_text` reads a UTF-8 text file (a byte-order mark is dropped) and fails
on the first NUL byte or invalid sequence, so a binary file is refused after
one block, not after reading it whole; `text_blocks` gives the same text in
blocks cut at line ends, for readers that stream a big file. `atomic_write` writes a whole file or
nothing: a temporary file beside the target, flushed to disk, given the mode
the umask allows (as `open` would), then renamed over the target; on any
failure the temporary file is removed and the old file stays as it was.
Both raise a package error (`FileError` unless the caller names its own
subclass of FoilkitError) whose message names the path the caller was given,
never the temporary file.

    >>> import tempfile, os
    >>> path = os.path.join(tempfile.mkdtemp(), "out.txt")
    >>> atomic_write(path, "p(a).\\n")
    >>> read_text(path)
    'p(a).\\n'
"""

from __future__ import annotations

import codecs
import os
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import IO

from .errors import FileError, FoilkitError

__all__ = ["atomic_write", "read_text", "text_blocks", "check_writable"]

_CHUNK = 1 << 20  # bytes read at a time: a binary file fails within the first megabyte


def _reason(err: OSError) -> str:
    if isinstance(err, IsADirectoryError):
        return "it is a directory, not a file"
    return err.strerror or str(err)


def text_blocks(
    path: str | os.PathLike,
    *,
    size: int = _CHUNK,
    error: type[FoilkitError] = FileError,
    what: str = "",
) -> Iterator[str]:
    """The text of a UTF-8 file in blocks of about `size` characters, each ending
    at a line end (the last may not); `error` naming `path` if it is missing or
    not text. A big file is never held whole; a binary one fails on its first block."""
    shown = os.fspath(path)
    decoder = codecs.getincrementaldecoder("utf-8-sig")()
    offset = 0
    pending = ""
    try:
        with open(path, "rb") as f:
            while chunk := f.read(size):
                nul = chunk.find(b"\0")
                if nul >= 0:
                    raise error(
                        f"{shown}: not a text file (a NUL byte at byte {offset + nul + 1})"
                    )
                try:
                    text = pending + decoder.decode(chunk)
                except UnicodeDecodeError as err:
                    raise error(
                        f"{shown}: not a text file (byte {offset + err.start + 1} is not "
                        f"UTF-8: {err.reason}); save it as UTF-8"
                    ) from None
                offset += len(chunk)
                cut = text.rfind("\n") + 1
                pending = text[cut:]
                if cut:
                    yield text[:cut]
            pending += decoder.decode(b"", final=True)
    except UnicodeDecodeError as err:
        raise error(f"{shown}: not a text file (it ends inside a UTF-8 sequence: "
                    f"{err.reason})") from None
    except OSError as err:
        raise error(f"{shown}: cannot read{' ' + what if what else ''}: {_reason(err)}") from None
    if pending:
        yield pending


def read_text(
    path: str | os.PathLike, *, error: type[FoilkitError] = FileError, what: str = ""
) -> str:
    """The text of a UTF-8 file; `error` naming `path` if it is missing or not text."""
    return "".join(text_blocks(path, error=error, what=what))


def check_writable(
    path: str | os.PathLike, *, error: type[FoilkitError] = FileError, what: str = "file"
) -> Path:
    """`path` as a Path after the checks that need no writing: not a directory,
    and its folder exists. `error` names `path` otherwise."""
    target = Path(path)
    shown = os.fspath(path)
    if target.is_dir():
        raise error(f"cannot write {what} {shown}: it is a directory; give a file name")
    folder = target.parent
    if not folder.exists():
        raise error(f"cannot write {what} {shown}: no such directory {os.fspath(folder)}")
    if not folder.is_dir():
        raise error(f"cannot write {what} {shown}: {os.fspath(folder)} is not a directory")
    return target


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write(
    path: str | os.PathLike,
    data: str | bytes | Callable[[IO[bytes]], object],
    *,
    error: type[FoilkitError] = FileError,
    what: str = "file",
) -> None:
    """Write `data` (text as UTF-8, bytes, or a function writing to a binary file)
    to `path` completely or not at all; `error` naming `path` when that fails."""
    target = check_writable(path, error=error, what=what)
    shown = os.fspath(path)
    try:
        fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    except OSError as err:
        raise error(f"cannot write {what} {shown}: {_reason(err)}") from None
    try:
        with os.fdopen(fd, "wb") as out:
            # mkstemp makes the file private; give it the mode open() would.
            os.fchmod(out.fileno(), 0o666 & ~_umask())
            if callable(data):
                data(out)
            else:
                out.write(data.encode("utf-8") if isinstance(data, str) else data)
            out.flush()
            os.fsync(out.fileno())
        os.replace(tmp, target)
    except OSError as err:
        Path(tmp).unlink(missing_ok=True)
        raise error(f"cannot write {what} {shown}: {_reason(err)}") from None
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
