"""The kernel's index (`KeyedIndex`) and joins, checked against a naive join of Python tuples."""

from __future__ import annotations

import numpy as np
import pytest

from foilkit.facts.joins import KeyedIndex, Pattern, Table, antijoin, join, scan_join

RADIX = 40


def naive(rows, keys, out, probe):
    """(probe row, output values) of every match, probe rows in order, matches in row order."""
    return [
        (i, tuple(r[p] for p in out))
        for i, q in enumerate(probe)
        for r in rows
        if tuple(r[p] for p in keys) == q
    ]


def index_of(rows, keys, out, static, chunks=1):
    index = KeyedIndex(Pattern(keys=keys, out=out), RADIX, static=static)
    for part in np.array_split(rows, chunks):
        index.extend(part)
    return index


def matched(index, probe_cols, n):
    rep, cols = index.lookup(index.probe_keys(probe_cols, n))
    values = list(zip(*(c.tolist() for c in cols), strict=True)) if cols else [()] * len(rep)
    return sorted(zip(rep.tolist(), values, strict=True))


@pytest.mark.parametrize("keys", [(0,), (0, 1), (1, 2, 0), ()])
@pytest.mark.parametrize("static, chunks", [(True, 1), (False, 1), (False, 5)])
def test_lookup_counts_and_contains_match_a_naive_join(keys, static, chunks):
    rng = np.random.default_rng(len(keys) + chunks)
    rows = rng.integers(0, 6, size=(300, 3))
    out = tuple(p for p in range(3) if p not in keys)
    index = index_of(rows, keys, out, static, chunks)
    probe = rng.integers(0, 7, size=(200, len(keys)))
    cols = [probe[:, j] for j in range(len(keys))]
    expected = naive(rows.tolist(), keys, out, [tuple(q) for q in probe.tolist()])
    assert matched(index, cols, len(probe)) == sorted(expected)
    per_row = np.bincount([i for i, _ in expected], minlength=len(probe))
    keyed = index.probe_keys(cols, len(probe))
    assert index.counts(keyed).tolist() == per_row.tolist()
    assert index.contains(keyed).tolist() == (per_row > 0).tolist()


def test_a_static_index_keeps_the_rows_order_and_turns_dense_with_the_same_answers():
    rng = np.random.default_rng(7)
    radix = 1000
    rows = rng.integers(0, radix, size=(500, 3))
    rows[250:, :2] = rows[:250, :2]  # keys of two rows each
    index = KeyedIndex(Pattern(keys=(0, 1), out=(2,)), radix, static=True)
    index.extend(rows)
    (run,) = index.runs
    probe = np.concatenate([rows[:1000, :2], rng.integers(0, radix, size=(1000, 2))])
    cols = [probe[:, 0], probe[:, 1]]
    first = index.matches(cols, len(probe))
    counts = index.match_counts(cols, len(probe))
    # A key space of 1000 x 1000: binary search until as many keys have been looked up.
    assert run.keys is not None
    while run.keys is not None:
        assert np.array_equal(index.match_counts(cols, len(probe)), counts)
    assert run.count is not None
    again = index.matches(cols, len(probe))
    assert np.array_equal(again[0], first[0]) and np.array_equal(again[1][0], first[1][0])
    assert np.array_equal(index.match_counts(cols, len(probe)), counts)
    # Within one binding, matches come in the relation's order.
    expected = naive(rows.tolist(), (0, 1), (2,), [tuple(q) for q in probe.tolist()])
    assert list(zip(again[0].tolist(), again[1][0].tolist(), strict=True)) == [
        (i, v) for i, (v,) in expected
    ]


def test_probe_keys_past_the_radix_match_nothing():
    rows = np.array([[1, 2], [3, 4]])
    index = index_of(rows, (0, 1), (), static=False)
    cols = [np.array([1, 3, 1 << 20]), np.array([2, 4, 2])]
    assert index.contains(index.probe_keys(cols, 3)).tolist() == [True, True, False]
    assert not index.fits(np.array([[RADIX + 100, 0]]))
    assert index_of(rows, (0,), (1,), static=False).fits(np.array([[RADIX + 100, 0]]))


def test_scan_join_matches_join():
    rng = np.random.default_rng(8)
    rows = rng.integers(0, 30, size=(400, 2))
    index = index_of(rows[:0], (0,), (1,), static=False)
    for keys in ([3, 5, 7], [4, 4, 9, 31]):  # distinct keys, then repeated ones
        table = Table([np.array(keys)], len(keys))
        got = scan_join(table, rows, index, (0,), None, 10_000)
        expected = naive(rows.tolist(), (0,), (1,), [(k,) for k in keys])
        assert sorted(zip(*(c.tolist() for c in got.cols), strict=True)) == sorted(
            (keys[i], v) for i, (v,) in expected
        )


def test_join_and_antijoin_on_tables():
    edge = np.array([[1, 2], [2, 3], [2, 4]])
    index = index_of(edge, (0,), (1,), static=False)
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
