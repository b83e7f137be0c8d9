"""Key sets and the key interner, checked against Python sets and dicts."""

import numpy as np
import pytest

from foilkit.facts import keysets
from foilkit.facts.keysets import (
    DenseKeySet,
    HashKeySet,
    KeyInterner,
    KeySet,
    MarkKeySet,
    SortedKeySet,
)

SETS = [
    lambda: MarkKeySet(5000),
    lambda: DenseKeySet(5000),
    HashKeySet,
    SortedKeySet,
    lambda: KeySet(5000),
]


@pytest.mark.parametrize("make", SETS)
@pytest.mark.parametrize("return_index", [False, True])
def test_add_new_returns_sorted_unique_absent_keys(make, return_index):
    rng = np.random.default_rng(1)
    keys, seen = make(), set()
    for _ in range(40):
        batch = rng.integers(0, 5000, size=int(rng.integers(0, 700)))
        out = keys.add_new(batch, return_index=return_index)
        new = out[0] if return_index else out
        if return_index:
            assert (batch[out[1]] == new).all()
        assert sorted(new.tolist()) == sorted(set(batch.tolist()) - seen)
        assert len(new) == len(set(new.tolist()))
        seen |= set(batch.tolist())
    probe = rng.integers(0, 6000, size=1000)
    assert keys.contains(probe).tolist() == [int(k) in seen for k in probe]


def test_hash_set_grows_and_keeps_every_key():
    keys = HashKeySet()
    rng = np.random.default_rng(2)
    batch = rng.integers(0, 2**60, size=50_000)
    keys.add_new(batch)
    assert keys.count == len(set(batch.tolist()))
    assert keys.contains(batch).all()
    assert sorted(keys.keys().tolist()) == sorted(set(batch.tolist()))


def test_sorted_set_keeps_its_keys_when_the_caller_reuses_the_batch():
    keys = SortedKeySet()
    batch = np.arange(0, 100, 3)
    keys.add_new(batch)
    batch[:] = -1
    assert keys.contains(np.arange(0, 100, 3)).all() and keys.count == 34


def test_keyset_switches_to_a_bitmap_when_that_is_smaller(monkeypatch):
    monkeypatch.setattr(keysets, "MARKS_MAX", 1 << 8)
    monkeypatch.setattr(keysets, "DENSE_START", 1 << 10)
    keys = KeySet(space=1 << 16)
    assert not keys.dense
    keys.add_new(np.arange(0, 1 << 15, 1 << 7))
    assert not keys.dense
    keys.add_new(np.arange(0, 1 << 16, 1 << 4))
    assert keys.dense
    assert len(keys) == 1 << 12
    assert keys.contains(np.array([0, 16, 17])).tolist() == [True, True, False]


def test_interner_gives_dense_stable_ids():
    interner = KeyInterner()
    ids = interner.ids(np.array([50, 7, 50]))
    assert ids[0] == ids[2] != ids[1] and set(ids.tolist()) == {0, 1}
    ids = interner.ids(np.array([7, 9, 50, -1]), insert=False)
    assert ids[-1] == -1 and ids[1] == -1
    again = interner.ids(np.array([50, 7]))
    assert len(set(again.tolist())) == 2 and len(interner) == 2
    big = np.arange(10_000) * 1_000_003
    first = interner.ids(big)
    assert (interner.ids(big[::-1]) == first[::-1]).all()
    assert len(set(first.tolist())) == 10_000
