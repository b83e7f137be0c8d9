"""The kernel's index (`KeyedIndex`), checked against a naive join of Python tuples."""

from __future__ import annotations

import numpy as np
import pytest

from foilkit.facts.index import KeyedIndex, Pattern
from tests.naive_join import naive

RADIX = 40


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
