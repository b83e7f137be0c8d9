"""FactBase and SymbolTable: interning, storage, lookups, lazily decoded row keys."""

import numpy as np
import pytest

from foilkit.facts.codec import RowCodec
from foilkit.facts.factbase import FactBase
from foilkit.facts.rows import unique_rows
from foilkit.facts.symbols import SymbolTable
from foilkit.language.terms import Atom, Const, Var


def family() -> FactBase:
    fb = FactBase()
    fb.add_tuples("parent", [("ann", "bob"), ("bob", "cid"), ("bob", "dan"), ("ann", "bob")])
    fb.add(Atom("person", (Const("ann"),)))
    return fb


def test_add_deduplicates_and_counts():
    fb = family()
    assert len(fb) == 4
    assert fb.count("parent", 2) == 3
    assert fb.relation("parent", 2).shape == (3, 2)
    assert fb.predicates() == [("parent", 2), ("person", 1)]


def test_contains_closed_world():
    fb = family()
    assert fb.contains(Atom("parent", (Const("ann"), Const("bob"))))
    assert not fb.contains(Atom("parent", (Const("bob"), Const("ann"))))
    assert not fb.contains(Atom("parent", (Const("zed"), Const("ann"))))
    assert not fb.contains(Atom("unknown", (Const("ann"),)))
    assert Atom("person", (Const("ann"),)) in fb


def test_contains_needs_a_ground_atom():
    with pytest.raises(TypeError, match="ground"):
        family().contains(Atom("parent", (Var("X"), Const("bob"))))


def test_query_binds_variables_and_respects_repeats_and_anonymous():
    fb = family()
    got = list(fb.query(Atom("parent", (Const("bob"), Var("X")))))
    assert sorted(b[Var("X")].value for b in got) == ["cid", "dan"]
    fb.add_tuples("r", [(1, 1), (1, 2)])
    assert [b[Var("X")] for b in fb.query(Atom("r", (Var("X"), Var("X"))))] == [Const(1)]
    assert list(fb.query(Atom("r", (Var("_"), Var("_"))))) == [{}, {}]
    assert list(fb.query(Atom("parent", (Const("nobody"), Var("X"))))) == []


def test_rows_gives_one_array_per_column_decoded_or_as_ids():
    fb = family()
    fb.add_tuples("m", [(1, 2.5, "x"), (2**70, 0.5, "y"), (-3, 1.0, "x")])
    parents, children = fb.rows("parent", 2)
    assert sorted(zip(parents.tolist(), children.tolist(), strict=True)) == [
        ("ann", "bob"),
        ("bob", "cid"),
        ("bob", "dan"),
    ]
    big, weight, tag = fb.rows("m", 3)
    # An int beyond int64 makes its column an object column; floats stay float64.
    assert big.dtype == object and weight.dtype == np.float64 and tag.dtype == object
    assert sorted(zip(big.tolist(), weight.tolist(), tag.tolist(), strict=True)) == [
        (-3, 1.0, "x"),
        (1, 2.5, "x"),
        (2**70, 0.5, "y"),
    ]
    ids = fb.rows("m", 3, decode=False)
    assert all(c.dtype == np.int64 for c in ids)
    assert fb.symbols.values(ids[2].tolist()) == tag.tolist()
    fb.add_tuples("n", [(5,), (7,)])
    assert fb.rows("n", 1)[0].dtype == np.int64
    assert [c.shape for c in fb.rows("nobody", 2)] == [(0,), (0,)]


def test_rows_agree_with_atoms_on_derived_relations():
    from foilkit import evaluate

    fb = evaluate("e(1,2). e(2,3). e(3,a). p(X,Y) :- e(X,Y). p(X,Y) :- e(X,Z), p(Z,Y).")
    cols = fb.rows("p", 2)
    got = sorted(map(str, zip(*(c.tolist() for c in cols), strict=True)))
    want = sorted(str(tuple(a.value for a in atom.args)) for atom in fb.atoms("p", 2))
    assert got == want and len(got) == 6


def test_query_rows_is_the_bulk_form_of_query():
    fb = family()
    fb.add_tuples("r", [(1, 1, 5), (1, 2, 6), (3, 3, 7)])
    for atom in [
        Atom("parent", (Const("bob"), Var("X"))),
        Atom("parent", (Var("X"), Var("Y"))),
        Atom("r", (Var("X"), Var("X"), Var("Z"))),
        Atom("r", (Var("_"), Var("X"), Var("_"))),
        Atom("parent", (Const("nobody"), Var("X"))),
        Atom("nothing", (Var("X"),)),
    ]:
        bulk = fb.query_rows(atom)
        one_by_one = list(fb.query(atom))
        names = sorted(bulk, key=str)
        assert names == sorted(
            {v for a in atom.args for v in [a] if isinstance(v, Var) and v.name != "_"}, key=str
        )
        got = sorted(zip(*(bulk[v].tolist() for v in names), strict=True)) if names else []
        assert got == sorted(tuple(b[v].value for v in names) for b in one_by_one)
    ids = fb.query_rows(Atom("parent", (Const("ann"), Var("X"))), decode=False)
    assert fb.symbols.values(ids[Var("X")].tolist()) == ["bob"]


def test_ints_floats_and_strings_are_different_constants():
    fb = FactBase()
    fb.add_tuples("v", [(1,), (1.0,), ("1",), (1,)])
    assert fb.count("v", 1) == 3
    assert sorted(map(str, fb.atoms("v", 1))) == ["v('1')", "v(1)", "v(1.0)"]
    assert fb.symbols.lookup(1.0) != fb.symbols.lookup(1)


def test_booleans_and_other_objects_are_refused():
    fb = FactBase()
    with pytest.raises(TypeError, match="str, int or float"):
        fb.add_tuples("b", [(True,)])
    with pytest.raises(TypeError, match="str, int or float"):
        fb.add_tuples("b", [(None,)])


def test_numpy_scalars_are_plain_constants():
    table = SymbolTable()
    assert table.intern(np.int64(3)) == table.intern(3)
    assert table.value(table.intern(np.float64(2.5))) == 2.5


def test_tuples_of_the_wrong_length_are_refused_with_the_tuple():
    with pytest.raises(ValueError, match=r"\('a',\) does not fit p/2"):
        FactBase().add_tuples("p", [("a", "b"), ("a",)])


def test_add_rows_checks_shape():
    with pytest.raises(ValueError, match=r"shape \(n, 2\)"):
        FactBase().add_rows(("p", 2), np.zeros((3, 3), dtype=np.int64))


def test_non_ground_fact_is_refused():
    with pytest.raises(TypeError, match="not ground"):
        FactBase().add(Atom("p", (Var("X"),)))


def test_generators_load_in_chunks():
    fb = FactBase()
    fb.add_tuples("e", ((i, i + 1) for i in range(200_000)))
    assert fb.count("e", 2) == 200_000
    assert fb.contains_tuple("e", (199_999, 200_000))


def test_put_unique_keys_decodes_lazily_and_counts_without_decoding():
    fb = FactBase()
    fb.symbols.intern_many(range(10))
    codec = RowCodec(2, 10)
    keys = codec.encode([np.array([1, 2, 3]), np.array([4, 5, 6])])
    fb.put_unique_keys(("p", 2), keys, codec)
    rel = fb._rels[("p", 2)]
    assert fb.count("p", 2) == 3 and rel.encoded is not None
    assert fb.relation("p", 2).tolist() == [[1, 4], [2, 5], [3, 6]]
    assert rel.encoded is None
    copy = fb.copy()
    copy.add_tuples("p", [(1, 4), (9, 9)])
    assert copy.count("p", 2) == 4 and fb.count("p", 2) == 3


def test_copy_shares_symbols_and_never_changes_the_original():
    fb = family()
    other = fb.copy()
    other.add_tuples("parent", [("cid", "eve")])
    assert other.symbols is fb.symbols
    assert fb.count("parent", 2) == 3 and other.count("parent", 2) == 4


def test_relations_are_read_only():
    rows = family().relation("parent", 2)
    with pytest.raises(ValueError):
        rows[0, 0] = 7


def test_types_and_domain():
    fb = family()
    fb.add_tuples("age", [("ann", 40), ("bob", 12.5)])
    assert fb.types()[("age", 2)] == ("atom", "number")
    domain = fb.symbols.values(fb.domain("parent", 2, 0))
    assert sorted(domain) == ["ann", "bob"]


def test_ranks_follow_the_standard_order_of_terms():
    table = SymbolTable()
    ids = table.intern_many(["b", 2, "a", 1.5, 1, 1.0, -3])
    ranks = dict(zip(table.values(ids), table.ranks()[ids].tolist(), strict=True))
    assert ranks[-3] < ranks[1] == ranks[1.0] < ranks[1.5] < ranks[2] < ranks["a"] < ranks["b"]


def test_unique_rows_sorts_and_deduplicates():
    rows = np.array([[2, 1], [1, 3], [2, 1], [1, 2]])
    assert unique_rows(rows).tolist() == [[1, 2], [1, 3], [2, 1]]


def test_unique_rows_of_parts_and_of_wide_rows():
    parts = [np.array([[3, 1], [1, 2]]), np.empty((0, 2), dtype=np.int64), np.array([[1, 2]])]
    assert unique_rows(parts).tolist() == [[1, 2], [3, 1]]
    assert parts == []
    wide = np.array([[2**40, 1, 2**40], [5, 5, 5], [2**40, 1, 2**40]])
    assert unique_rows(wide).tolist() == [[5, 5, 5], [2**40, 1, 2**40]]
    assert unique_rows(np.zeros((3, 0), dtype=np.int64)).shape == (1, 0)


def test_numeric_values_extend_and_survive_huge_integers():
    table = SymbolTable()
    table.intern_many(["a", 2, 1.5])
    assert np.isnan(table.numeric[0]) and table.numeric[1:].tolist() == [2.0, 1.5]
    table.intern(10**400)
    assert table.numeric.tolist()[1:] == [2.0, 1.5, float("inf")]


def test_intern_array_into_an_empty_table_then_lookups_and_more_interning():
    symbols = SymbolTable()
    first = symbols.intern_array(np.array([[30, 10], [10, 20]]))
    assert first.tolist() == [[2, 0], [0, 1]]
    # The index of the first batch is built on the first lookup, and stays consistent.
    assert symbols.lookup(20) == 1 and symbols.lookup(20.0) is None
    assert symbols.intern("a") == 3 and symbols.intern(30) == 2
    assert symbols.intern_array(np.array([20, 40, 30])).tolist() == [1, 4, 2]
    assert symbols.intern_many([40, "a", 10, 50]).tolist() == [4, 3, 0, 5]
    assert symbols.values(range(len(symbols))) == [10, 20, 30, "a", 40, 50]


@pytest.mark.parametrize(
    "values",
    [
        [5, 3, 5, -2, 9, 3],  # compact range: the presence map
        [10**12, 3, 10**12, -(10**15)],  # sparse: the sort
        [7],
        [2.5, 1.0, 2.5],
    ],
)
def test_intern_array_matches_interning_one_by_one(values):
    array = np.array(values)
    symbols, reference = SymbolTable(), SymbolTable()
    reference.intern_many(sorted(set(values)))
    ids = symbols.intern_array(array)
    assert [symbols.value(i) for i in ids.tolist()] == values
    assert symbols.values(range(len(symbols))) == reference.values(range(len(reference)))


def test_ground_lists_and_compounds_are_values():
    from foilkit.language.parser import parse_term
    from foilkit.language.terms import ground_value

    table = SymbolTable()
    a = table.intern(parse_term("[1,2,3]"))
    assert table.intern(ground_value(parse_term("[1|[2,3]]"))) == a
    assert table.intern(parse_term("[1,2,3.0]")) != a
    w = table.intern(parse_term("w(1,[a])"))
    assert table.lookup(ground_value(parse_term("w(1,[a])"))) == w
    for ident in (a, w):
        value = table.value(ident)
        assert ground_value(parse_term(str(value))) == value
    assert np.isnan(table.numeric[[a, w]]).all()
    with pytest.raises(TypeError, match="must be ground"):
        table.intern(parse_term("[X]"))
    # Standard order: numbers, atoms, then compounds by arity, name and arguments.
    texts = ["f(b)", "[]", "z", "7", "f(a)", "g(a,a)"]
    ids = [table.intern(ground_value(parse_term(t))) for t in texts]
    ranks = table.ranks()[ids].tolist()
    assert sorted(range(6), key=ranks.__getitem__) == [3, 1, 2, 4, 0, 5]


def test_unique_values_is_np_unique():
    import numpy as np

    from foilkit.facts.rows import unique_values

    rng = np.random.default_rng(0)
    for values in (rng.integers(0, 5, size=40), np.array([], dtype=np.int64), np.array([3]),
                   rng.random(10)):
        assert unique_values(values).tolist() == np.unique(values).tolist()


def test_intern_many_keeps_ints_floats_and_new_values_apart():
    table = SymbolTable()
    first = table.intern_many([1, 1.0, "a"]).tolist()
    assert len(set(first)) == 3
    # Strings and ints only: one pass of lookups, new values (repeated) interned once.
    again = table.intern_many(["a", 1, "b", 7, "b"]).tolist()
    assert again[:2] == [first[2], first[0]] and again[2] == again[4]
    assert table.values(again) == ["a", 1, "b", 7, "b"]
    assert table.intern_many(v for v in [1.0]).tolist() == [first[1]]
    assert table.intern_many([]).tolist() == []


def test_intern_many_numbers_new_values_in_order_of_first_appearance():
    table = SymbolTable()
    table.intern("x")
    assert table.intern_many(["b", "x", "a", "b", 5, "a", 5]).tolist() == [1, 0, 2, 1, 3, 2, 3]
    assert table.values([1, 2, 3]) == ["b", "a", 5]


@pytest.mark.parametrize(
    "values",
    [[5, 7, -3, 0], [5, 2**70, -3], [5, "a", 1.5, -3], [1, 2.0], [2**63 - 1, -(2**63)]],
)
def test_symbols_decode_each_kind_as_interned(values):
    table = SymbolTable()
    ids = table.intern_many(values)
    decoded = table.decode(ids).tolist()
    assert decoded == table.values(ids.tolist())
    assert [type(v) for v in decoded] == [type(v) for v in table.values(ids.tolist())]
