"""The tight integer fast path of read_facts (tight_facts.tight_integers) reads what
the general reader reads, and declines every block it cannot read exactly."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from foilkit import read_facts
from foilkit.language.parser import parse_program
from foilkit.language.tight_facts import tight_integers, tight_runs


def general(text: str) -> set:
    """The facts as the grammar reads them (one clause object per fact)."""
    return {(c.head.pred, tuple(a.value for a in c.head.args)) for c in parse_program(text).clauses}


def loaded(text: str) -> set:
    fb = read_facts(text)
    return {
        (name, tuple(a.value for a in atom.args))
        for name, arity in fb.predicates()
        for atom in fb.atoms(name, arity)
    }


@pytest.mark.parametrize(
    "text",
    [
        "e(1,2).\ne(3).\n",  # arities differ
        "e(1,2,3).\ne(4).\n",  # comma counts that add up
        "e(1,,2).\ne(3,4).\n",
        "e(,1).\n",
        "e(1,2).\nf(3,4).\n",  # two predicates
        "e(1, 2).\n",  # a space
        "e(-1,2).\n",  # a sign
        "e(1.5,2).\n",
        "e(1,2)).\n",
        "e(1,2).\n\ne(3,4).\n",
        "e(1,2). e(3,4).\n",
        "xe(1,2).\ne(3,4).\n",
        "e(1,2).\nxe(3,4).\n",
        f"e({2**63},1).\n",
        "e(1234567890123456789,1).\n",
        "E(1,2).\n",
        "e().\n",  # no number at all (numpy had raised ValueError on it)
        "e(1,2,).\n",
        "e(1,2)\n",
    ],
)
def test_declines_what_it_cannot_read_exactly(text):
    assert tight_integers(text) is None


def test_a_predicate_name_with_digits_is_not_read_as_numbers():
    name, rows = tight_integers("a1(5,6).\na1(7,80).")
    assert name == "a1" and rows.tolist() == [[5, 6], [7, 80]]


def test_reads_numbers_up_to_eighteen_digits_and_leading_zeros():
    name, rows = tight_integers("p(007,123456789012345678).\np(0,1).")
    assert name == "p" and rows.tolist() == [[7, 123456789012345678], [0, 1]]


@settings(max_examples=80, deadline=None)
@given(
    st.lists(st.tuples(st.integers(0, 10**6), st.integers(0, 99)), min_size=1, max_size=30),
    st.sampled_from(["edge", "p_2", "aB9"]),
    st.booleans(),
)
def test_read_facts_agrees_with_the_grammar(pairs, name, unary):
    arity_text = [f"{name}({a})." if unary else f"{name}({a},{b})." for a, b in pairs]
    text = "\n".join(arity_text) + "\n"
    assert tight_integers(text) is not None
    assert loaded(text) == general(text)


def test_mixed_symbol_tables_keep_one_id_per_constant():
    fb = read_facts("e(a,5).\ne(b,6).\n")
    read_facts("e(5,7).\ne(6,5).\n", fb)
    read_facts("e(7,5).\n", fb)
    ids = fb.symbols
    assert [ids.lookup(v) for v in (5, 6, 7)] == [ids.intern(5), ids.intern(6), ids.intern(7)]
    assert len(ids) == 5
    rows = fb.relation("e", 2)
    assert {tuple(ids.values(r)) for r in rows.tolist()} == {
        ("a", 5),
        ("b", 6),
        (5, 7),
        (6, 5),
        (7, 5),
    }
    assert np.unique(rows, axis=0).shape[0] == 5


@settings(max_examples=60, deadline=None)
@given(
    st.lists(
        st.tuples(
            st.sampled_from(["node", "edge", "e", "ee"]),
            st.lists(st.integers(0, 10**6), min_size=1, max_size=3),
        ),
        min_size=1,
        max_size=30,
    )
)
def test_runs_of_several_predicates_agree_with_the_grammar(lines):
    text = "".join(f"{name}({','.join(map(str, args))}).\n" for name, args in lines)
    runs = tight_runs(text)
    if runs is not None:
        assert sum(len(rows) for _, rows in runs) == len(lines)
    assert loaded(text) == general(text)


def test_a_file_of_several_relations_is_read_in_runs():
    runs = tight_runs("node(0).\nnode(1).\nroot(0).\nedge(0,1).\nedge(1,0).\n")
    assert [(name, rows.shape) for name, rows in runs] == [
        ("node", (2, 1)),
        ("root", (1, 1)),
        ("edge", (2, 2)),
    ]
    assert tight_runs("node(0).\nedge(0, 1).\n") is None
