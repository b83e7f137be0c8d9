"""The fast paths of FOIL's inner loops give what the plain computation gives.

The top-down fixpoint (`least_model`, which keeps each clause's non-recursive
prefix across rounds) against the bottom-up Datalog engine; the join limit
that stops a theory too costly to evaluate; probes that switch to a
direct-address table mid-way.
"""

from __future__ import annotations

import numpy as np
import pytest

from foilkit import FoilkitError, evaluate, parse_program
from foilkit.bindings import Lit, Store, Table, extend, extension_counts
from foilkit.facts import FactBase
from foilkit.theory import _compile, least_model, row_keys

PROGRAMS = [
    "path(A,B) :- edge(A,B).\npath(A,B) :- edge(A,C), path(C,B).",
    "path(A,B) :- edge(A,B).\npath(A,B) :- edge(C,B), path(A,C).",
    "path(A,B) :- edge(A,B).\npath(A,B) :- path(A,C), path(C,B).",
    # Two recursive literals and a non-recursive clause of two joins.
    "path(A,B) :- edge(A,C), edge(C,B).\npath(A,B) :- edge(A,B), \\+ mark(B).\n"
    "path(A,B) :- edge(A,C), mark(C), path(C,D), path(D,B).",
]


def random_graph(seed: int, nodes: int = 12, edges: int = 20) -> tuple[FactBase, list[str]]:
    rng = np.random.default_rng(seed)
    bk = FactBase()
    pairs = {(f"n{a}", f"n{b}") for a, b in rng.integers(0, nodes, size=(edges, 2)).tolist()}
    bk.add_tuples("edge", sorted(pairs))
    bk.add_tuples("mark", [(f"n{i}",) for i in range(nodes) if rng.random() < 0.5])
    return bk, [f"n{i}" for i in range(nodes)]


def closure(program, bk: FactBase, base=()) -> set[tuple]:
    facts = bk.copy()
    facts.declare("path", 2)
    if base:
        facts.add_tuples("path", list(base))
    derived = evaluate(program, facts)
    return {tuple(derived.symbols.values(r.tolist())) for r in derived.relation("path", 2)}


@pytest.mark.parametrize("text", PROGRAMS)
@pytest.mark.parametrize("seed", range(4))
def test_least_model_agrees_with_the_datalog_engine(text, seed):
    bk, nodes = random_graph(seed)
    program = parse_program(text)
    expected = closure(program, bk)
    store = Store(bk)
    queries = store.intern([(a, b) for a in nodes for b in nodes], 2)
    plans = [_compile(c, False) for c in program.clauses]
    proved = least_model(plans, ("path", 2), store, queries)
    values = store.symbols.values
    asked = np.isin(row_keys(proved), row_keys(queries))
    got = {tuple(values(r.tolist())) for r in proved[asked]}
    assert got == {t for t in expected if t[0] in nodes and t[1] in nodes}
    # The target relation is left as what was proved, sorted.
    assert np.array_equal(store.rows(("path", 2)), proved)


def test_least_model_with_base_tuples_and_a_query_batch_added_later():
    bk, nodes = random_graph(7)
    program = parse_program(PROGRAMS[0])
    plans = [_compile(c, False) for c in program.clauses]
    store = Store(bk)
    base = store.intern([("n0", "n1")], 2)
    # Only one query: every other tuple comes from the recursive calls it makes.
    proved = least_model(plans, ("path", 2), store, store.intern([("n0", "n5")], 2), base)
    rows = {tuple(store.symbols.values(r.tolist())) for r in proved}
    assert ("n0", "n1") in rows
    everything = closure(program, bk, [("n0", "n1")])
    assert (("n0", "n5") in rows) == (("n0", "n5") in everything)
    assert rows <= everything


def test_a_join_past_max_rows_raises():
    bk = FactBase()
    bk.add_tuples("r", [("a", f"b{i}") for i in range(50)])
    store = Store(bk)
    table = Table.start(store.intern([("a",)] * 3, 1))
    assert len(extend(store, table, Lit("r", (0, 1)), max_rows=150)) == 150
    with pytest.raises(FoilkitError, match="150 rows, over the limit of 149"):
        extend(store, table, Lit("r", (0, 1)), max_rows=149)


def test_fixpoint_too_costly_to_evaluate_raises_instead_of_exhausting_memory(monkeypatch):
    from foilkit import theory

    monkeypatch.setattr(theory, "_CALL_LIMIT", 1_000)
    bk, nodes = random_graph(1, nodes=30, edges=200)
    # `path(A,C)` with C unbound joins every pair: past the (lowered) limit.
    program = parse_program(
        "path(A,B) :- edge(A,B).\npath(A,B) :- edge(C,B), path(D,C), path(D,E), edge(A,E)."
    )
    plans = [_compile(c, False) for c in program.clauses]
    store = Store(bk)
    queries = store.intern([(a, b) for a in nodes for b in nodes], 2)
    with pytest.raises(FoilkitError, match="over the limit"):
        least_model(plans, ("path", 2), store, queries)


def test_probe_answers_the_same_before_and_after_it_turns_dense():
    bk, nodes = random_graph(3, nodes=40, edges=120)
    store = Store(bk)
    lit = Lit("edge", (0, 1))
    # Few rows per lookup, against a key space of about 40 x 40: dense only after a while.
    table = Table.start(store.intern([(a, b) for a in nodes[:4] for b in nodes[:5]], 2))
    first = extension_counts(store, table, lit)
    probe = store.probe(("edge", 2), (0, 1), ())
    was_dense = probe.dense is not None
    for _ in range(200):
        assert np.array_equal(extension_counts(store, table, lit), first)
    assert not was_dense and probe.dense is not None
    edges = {tuple(r) for r in bk.relation("edge", 2).tolist()}
    expected = [int((a, b) in edges) for a, b in zip(*table.cols, strict=True)]
    assert first.tolist() == expected
