"""The row codec and row sets through it, checked against numpy and Python sets."""

import numpy as np
import pytest

from foilkit.facts.codec import RowCodec, rows_in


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
    assert rows_in(rows, among).tolist() == [tuple(r) in known for r in rows.tolist()]


def test_exact_codec_packs_in_the_radix_itself():
    codec = RowCodec(3, 100, exact=True)
    assert codec.radix == 100 and codec.space == 100**3 and codec.space_below(70) == 70 * 100**2
    rows = np.random.default_rng(7).integers(0, 100, size=(500, 3))
    keys = codec.encode_rows(rows)
    assert keys.tolist() == (rows[:, 0] * 10_000 + rows[:, 1] * 100 + rows[:, 2]).tolist()
    assert (codec.decode(keys) == rows).all()
    # Too wide for one key in the exact radix: the power-of-two codec, interned prefixes.
    assert not RowCodec(6, 1 << 20, exact=True).exact
