"""Binding-table joins agree with a plain nested-loop join."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from foilkit.facts import bindings, codec
from foilkit.facts.bindings import Lit, Store, covered_examples, extend, extension_counts
from foilkit.facts.factbase import FactBase
from foilkit.facts.joins import Table


def naive(rel: set[tuple], rows: list[tuple], lit: Lit, negated: bool = False) -> list[tuple]:
    """Every extension of every row by a literal, by brute force."""
    width = len(rows[0]) if rows else 0
    out = []
    for row in rows:
        matches = []
        for fact in sorted(rel):
            new: dict[int, object] = {}
            ok = True
            for var, value in zip(lit.args, fact, strict=True):
                if var < width:
                    ok &= row[var] == value
                elif var in new:
                    ok &= new[var] == value
                else:
                    new[var] = value
            if ok:
                matches.append(row + tuple(new[v] for v in sorted(new)))
        if negated:
            out += [row] if not matches else []
        else:
            out += matches
    return out


def table_rows(store: Store, table: Table) -> list[tuple]:
    values = store.symbols.values
    return sorted(zip(*(values(c.tolist()) for c in table.cols), strict=True))


facts_strategy = st.sets(st.tuples(*[st.sampled_from("abcd")] * 3), max_size=30)


@settings(max_examples=60, deadline=None)
@given(
    facts=facts_strategy,
    rows=st.lists(st.tuples(*[st.sampled_from("abcde")] * 2), min_size=1, max_size=12),
    args=st.tuples(*[st.sampled_from([0, 1, 2, 3])] * 3),
    negated=st.booleans(),
)
def test_extend_matches_naive_join(facts, rows, args, negated):
    new_vars = sorted({a for a in args if a >= 2})
    # New variables must be numbered 2, 3, ... in order of first occurrence.
    seen = [a for a in dict.fromkeys(args) if a >= 2]
    if seen != list(range(2, 2 + len(seen))) or (negated and new_vars):
        return
    fb = FactBase()
    fb.declare("r", 3)
    fb.add_tuples("r", sorted(facts), arity=3)
    store = Store(fb)
    table = Table.start(store.intern(rows, 2))
    lit = Lit("r", args, negated=negated)
    expected = naive(facts, rows, lit, negated)
    got = extend(store, table, lit)
    assert table_rows(store, got) == sorted(expected)
    counts = extension_counts(store, table, lit)
    assert counts.sum() == len(expected)
    assert len(got) == len(expected)


def test_origin_follows_rows():
    fb = FactBase()
    fb.add_tuples("parent", [("a", "b"), ("a", "c"), ("c", "d")])
    store = Store(fb)
    table = Table.start(store.intern([("a",), ("b",), ("c",)]))
    out = extend(store, table, Lit("parent", (0, 1)))
    assert out.origin.tolist() == [0, 0, 2]
    assert covered_examples(out, 3).tolist() == [True, False, True]


def test_key_folds_through_interned_prefixes_when_the_radix_overflows(monkeypatch):
    monkeypatch.setattr(codec, "_KEY_BITS", 8)
    fb = FactBase()
    facts = list(itertools.product("abc", "xy", "pq", "uv"))
    fb.add_tuples("q", facts[::3])
    store = Store(fb)
    rows = [f[:3] for f in facts]
    table = Table.start(store.intern(rows, 3))
    lit = Lit("q", (0, 1, 2, 3))
    assert not store.index(lit.key, (0, 1, 2), ()).codec.positional
    assert table_rows(store, extend(store, table, lit)) == sorted(naive(set(facts[::3]), rows, lit))


def test_comparisons_and_constants():
    fb = FactBase()
    fb.add_tuples("size", [("p", 0.2), ("q", 0.5), ("r", 0.9)])
    store = Store(fb)
    table = extend(store, Table.start(store.intern([("p",), ("q",), ("r",)])), Lit("size", (0, 1)))
    assert extension_counts(store, table, Lit("=<", (1,), const=0.5)).tolist() == [1, 1, 0]
    assert extension_counts(store, table, Lit(">", (1,), const=0.5)).tolist() == [0, 0, 1]
    assert extension_counts(store, table, Lit("=", (0,), const="q")).tolist() == [0, 1, 0]
    assert extension_counts(store, table, Lit("=", (0,), const="zz")).tolist() == [0, 0, 0]
    assert extension_counts(store, table, Lit("\\=", (0, 0))).tolist() == [0, 0, 0]
    assert extension_counts(store, table, Lit("=", (0, 1), negated=True)).tolist() == [1, 1, 1]
    copied = extend(store, table, Lit("=", (0, 2)))
    assert np.array_equal(copied.cols[2], copied.cols[0])


def test_override_replaces_relation():
    fb = FactBase()
    fb.add_tuples("t", [("a", "b")])
    store = Store(fb)
    table = Table.start(store.intern([("a",), ("c",)]))
    assert extension_counts(store, table, Lit("t", (0, 1))).tolist() == [1, 0]
    store.set_rows(("t", 2), store.intern([("c", "a"), ("c", "b")]))
    assert extension_counts(store, table, Lit("t", (0, 1))).tolist() == [0, 2]


def test_unbound_comparison_other_than_equality_is_refused():
    fb = FactBase()
    store = Store(fb)
    table = Table.start(store.intern([(1,)]))
    with pytest.raises(ValueError, match="bound"):
        extend(store, table, Lit("<", (0, 1)))


def test_start_from_no_tuples_keeps_the_width():
    table = Table.start(np.empty((0, 3), dtype=np.int64))
    assert len(table) == 0
    assert table.width == 3


def test_remembered_coverage_follows_the_examples_not_the_array():
    fb = FactBase()
    fb.add_tuples("p", [("a", "b"), ("b", "c")])
    store = Store(fb)
    body = [Lit("p", (0, 1))]
    ids = store.intern([("a", "b"), ("a", "c")])
    assert bindings.body_covers(store, ids, body).tolist() == [True, False]
    ids[1] = store.intern([("b", "c")])[0]  # the same array, other examples
    assert bindings.body_covers(store, ids, body).tolist() == [True, True]
    frozen = ids.copy()
    frozen.flags.writeable = False
    assert bindings.body_covers(store, frozen, body).tolist() == [True, True]
    assert bindings.body_covers(store, frozen, [Lit("p", (1, 0))]).tolist() == [False, False]
