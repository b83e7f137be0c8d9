"""Key sets, the key interner and row codecs, checked against Python sets and dicts."""

import numpy as np
import pytest

from foilkit.facts import keysets
from foilkit.facts.keysets import (
    DenseKeySet,
    HashKeySet,
    KeyInterner,
    KeySet,
    MarkKeySet,
    RowCodec,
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


def test_row_codec_round_trip_and_radix_as_power_of_two():
    codec = RowCodec(3, 100)
    assert codec.radix == 128 and codec.decodable and codec.space == 128**3
    rows = np.random.default_rng(3).integers(0, 100, size=(500, 3))
    assert (codec.decode(codec.encode_rows(rows)) == rows).all()


def test_wide_rows_fold_through_interned_prefixes():
    codec = RowCodec(6, 1 << 20)
    assert not codec.decodable and codec.space is None
    rows = np.random.default_rng(4).integers(0, 3, size=(2000, 6)) * 300_000
    keys = codec.encode_rows(rows)
    assert len(np.unique(keys)) == len(np.unique(rows, axis=0))
    same = codec.encode_rows(rows[::-1])[::-1]
    assert (same == keys).all()
    unseen = codec.encode_rows(np.full((1, 6), 7), insert=False)
    assert unseen.tolist() == [-1]
    with pytest.raises(ValueError, match="cannot be decoded"):
        codec.decode(keys)


def test_zero_arity_codec():
    codec = RowCodec(0, 10)
    assert codec.space == 1
    assert codec.decode(np.zeros(1, dtype=np.int64)).shape == (1, 0)


def test_one_column_is_its_own_key_at_any_radix():
    codec = RowCodec(1, 4)
    col = np.array([3, 900, 0])
    assert codec.encode([col]).tolist() == [3, 900, 0]
    assert codec.lookup_keys([col]) is col


def test_space_below_bounds_the_keys_of_smaller_ids():
    codec = RowCodec(3, 100)
    rows = np.random.default_rng(5).integers(0, 70, size=(2000, 3))
    rows[0] = 69
    assert codec.encode_rows(rows).max() < codec.space_below(70) < codec.space
    assert RowCodec(6, 1 << 20).space_below(5) is None


@pytest.mark.parametrize("top", [5, 1 << 40])
def test_rows_in_matches_python_sets(top):
    rng = np.random.default_rng(6)
    among = rng.integers(0, 4, size=(50, 3)) * (top // 4 + 1)
    rows = np.concatenate([among[::2], rng.integers(0, 4, size=(50, 3)) * (top // 4 + 1)])
    known = {tuple(r) for r in among.tolist()}
    assert RowCodec.for_rows(rows, among).decodable == (top < 1 << 20)
    assert keysets.rows_in(rows, among).tolist() == [tuple(r) in known for r in rows.tolist()]


def test_exact_codec_packs_in_the_radix_itself():
    codec = RowCodec(3, 100, exact=True)
    assert codec.radix == 100 and codec.space == 100**3 and codec.space_below(70) == 70 * 100**2
    rows = np.random.default_rng(7).integers(0, 100, size=(500, 3))
    keys = codec.encode_rows(rows)
    assert keys.tolist() == (rows[:, 0] * 10_000 + rows[:, 1] * 100 + rows[:, 2]).tolist()
    assert (codec.decode(keys) == rows).all()
    # Too wide for one key in the exact radix: the power-of-two codec, interned prefixes.
    assert not RowCodec(6, 1 << 20, exact=True).exact
