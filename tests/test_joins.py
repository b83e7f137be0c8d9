"""Binding tables and the joins over the kernel's index, checked against a naive join."""

from __future__ import annotations

import numpy as np

from foilkit.facts.index import KeyedIndex, Pattern
from foilkit.facts.joins import Table, antijoin, join, scan_join
from tests.naive_join import naive


def index_of(rows, keys, out):
    index = KeyedIndex(Pattern(keys=keys, out=out), 40)
    index.extend(rows)
    return index


def test_scan_join_matches_join():
    rng = np.random.default_rng(8)
    rows = rng.integers(0, 30, size=(400, 2))
    index = index_of(rows[:0], (0,), (1,))
    for keys in ([3, 5, 7], [4, 4, 9, 31]):  # distinct keys, then repeated ones
        table = Table([np.array(keys)], len(keys))
        got = scan_join(table, rows, index, (0,), None, 10_000)
        expected = naive(rows.tolist(), (0,), (1,), [(k,) for k in keys])
        assert sorted(zip(*(c.tolist() for c in got.cols), strict=True)) == sorted(
            (keys[i], v) for i, (v,) in expected
        )


def test_join_and_antijoin_on_tables():
    edge = np.array([[1, 2], [2, 3], [2, 4]])
    index = index_of(edge, (0,), (1,))
    table = Table([np.array([2, 1, 5])], 3)
    joined = join(table, index, key_slots=(0,))
    assert sorted(zip(*(c.tolist() for c in joined.cols), strict=True)) == [
        (1, 2), (2, 3), (2, 4)
    ]
    assert antijoin(table, index, (0,)).cols[0].tolist() == [5]


def test_table_rows_keep_their_origin_when_there_is_one():
    table = Table.start(np.array([[5, 6], [7, 8], [9, 10]]))
    assert (len(table), table.width, table.origin.tolist()) == (3, 2, [0, 1, 2])
    picked = table.take(np.array([True, False, True]))
    assert (picked.n, picked.cols[1].tolist(), picked.origin.tolist()) == (2, [6, 10], [0, 2])
    assert table.slice(1, 3).origin.tolist() == [1, 2]
    assert table.select_origins(np.array([False, True, False])).cols[0].tolist() == [7]
    plain = Table([np.array([1, 2, 3]), None], 3)
    kept = plain.take(np.array([False, True, True]))
    assert (kept.n, kept.cols[0].tolist(), kept.cols[1], kept.origin) == (2, [2, 3], None, None)
