"""Sorted distinct values and rows of id arrays.

    >>> import numpy as np
    >>> unique_rows(np.array([[2, 1], [0, 5], [2, 1]])).tolist()
    [[0, 5], [2, 1]]
"""

from __future__ import annotations

import numpy as np

from .codec import RowCodec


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
