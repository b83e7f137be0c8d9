"""`least_model` (bottom-up, and goal-directed) and its top-down part `top_down`
against a naive fixpoint on random recursive theories.

The theories mix plain, negated and recursive literals, inequalities and
recursive calls with unbound arguments (which range over the active domain,
top-down, and are projected away bottom-up with `goal=True`), so the call
expansion `top_down` remembers across rounds and the projection are both
exercised.
"""

import itertools
import random

import pytest

from foilkit.facts.bindings import Lit, Store
from foilkit.facts.codec import rows_in
from foilkit.facts.factbase import FactBase
from foilkit.learning.fixpoint import _project_existentials, least_model, top_down

KEY = ("t", 2)


def random_body(rng: random.Random) -> list[Lit]:
    width, body = 2, []
    for _ in range(rng.randint(1, 4)):
        kind = rng.choice(["e", "e", "p", "not_e", "neq", "t", "t", "t"])
        if kind in ("e", "t"):
            args = []
            for _ in range(2):
                if rng.random() < 0.4:
                    args.append(width + len({a for a in args if a >= width}))
                else:
                    args.append(rng.randrange(width))
            body.append(Lit(kind, tuple(args)))
            width += len({a for a in args if a >= width})
        elif kind == "p":
            body.append(Lit("p", (rng.randrange(width),)))
        elif kind == "not_e":
            body.append(Lit("e", (rng.randrange(width), rng.randrange(width)), negated=True))
        else:
            body.append(Lit("\\=", (rng.randrange(width), rng.randrange(width))))
    return body


def naive_model(plans, edges: set, marked: set, domain: list) -> set:
    """The least model over `domain`, by trying every binding of every clause."""
    model: set = set()
    while True:
        grown = set(model)
        for body in plans:
            nvars = 2 + sum(lit.new_vars(w) for lit, w in _widths(body))
            for values in itertools.product(domain, repeat=nvars):
                if _holds(body, values, edges, marked, model):
                    grown.add(values[:2])
        if grown == model:
            return model
        model = grown


def _widths(body):
    width = 2
    for lit in body:
        yield lit, width
        width += lit.new_vars(width)


def _holds(body, v, edges, marked, model) -> bool:
    for lit, width in _widths(body):
        args = tuple(v[a] for a in lit.args)
        if lit.pred == "\\=":
            ok = args[0] != args[1]
        elif lit.pred == "p":
            ok = args in marked
        elif lit.negated:
            # New variables of a negated literal are existential inside it.
            ok = not any(
                all(x == y for x, y, a in zip(e, args, lit.args, strict=True) if a < width)
                for e in edges
            )
        else:
            ok = args in (edges if lit.pred == "e" else model)
        if not ok:
            return False
    return True


def random_case(seed: int):
    rng = random.Random(seed)
    n = rng.randint(3, 5)
    names = [f"c{i}" for i in range(n)]
    edges = {(rng.choice(names), rng.choice(names)) for _ in range(rng.randint(2, 8))}
    marked = {(rng.choice(names),) for _ in range(rng.randint(1, 3))}
    plans = [random_body(rng) for _ in range(rng.randint(1, 4))]
    fb = FactBase()
    fb.add_tuples("e", sorted(edges))
    fb.add_tuples("p", sorted(marked))
    return fb, edges, marked, names, plans


@pytest.mark.parametrize("seed", range(60))
def test_least_model_proves_exactly_the_naive_model_on_the_queries(seed):
    fb, edges, marked, names, plans = random_case(seed)
    truth = naive_model(plans, edges, marked, names)
    # A few queries, so that the answer rests on the calls they lead to.
    queries = random.Random(seed).sample(list(itertools.product(names, repeat=2)), 3)
    store = Store(fb)
    ids = store.intern(queries, 2)
    rows = top_down(plans, KEY, store, ids)
    proved = rows_in(ids, rows)
    assert proved.tolist() == [q in truth for q in queries]
    # Unique rows in key (lexicographic) order, whatever order the calls arrived in.
    assert [tuple(r) for r in rows.tolist()] == sorted({tuple(r) for r in rows.tolist()})
    # least_model (bottom-up where the engine accepts the clauses) agrees on every query.
    derived = least_model(plans, KEY, Store(fb), ids)
    assert rows_in(ids, derived).tolist() == proved.tolist()
    assert least_model(plans, KEY, Store(fb), ids, goal=True).tolist() == proved.tolist()


def test_calls_with_unbound_arguments_reached_in_later_rounds_are_expanded():
    # t(C,D) is called for each C that t(A,C) proves, one more per round; t holds for
    # the paths of odd length.
    fb = FactBase()
    fb.add_tuples("e", [(f"c{i}", f"c{i + 1}") for i in range(6)])
    plans = [
        [Lit("e", (0, 1))],
        [Lit("t", (0, 2)), Lit("t", (2, 3)), Lit("e", (3, 1))],
    ]
    store = Store(fb)
    queries = store.intern([("c0", "c5"), ("c0", "c4")], 2)
    rows = top_down(plans, KEY, store, queries)
    assert rows_in(queries, rows).tolist() == [True, False]


def test_base_tuples_are_true_from_the_start():
    fb = FactBase()
    fb.add_tuples("e", [("a", "b"), ("b", "c")])
    store = Store(fb)
    plans = [[Lit("e", (0, 2)), Lit("t", (2, 1))]]
    base = store.intern([("c", "d")], 2)
    queries = store.intern([("a", "d"), ("a", "c")], 2)
    rows = top_down(plans, KEY, store, queries, base)
    got = {tuple(fb.symbols.value(i) for i in r) for r in rows.tolist()}
    assert got == {("a", "d"), ("b", "d"), ("c", "d")}


def test_projection_reads_unshared_variables_of_recursive_literals_through_a_new_predicate():
    plans = [
        [Lit("e", (0, 1))],
        # t(D,A): D occurs nowhere else; t(C,C) keeps no variable; t(A,C) shares C.
        [Lit("e", (0, 2)), Lit("t", (2, 1)), Lit("t", (3, 0)), Lit("t", (4, 4))],
    ]
    clauses = _project_existentials(plans, KEY, {"e", "t", "t_exists_1"})
    assert [str(c) for c in clauses] == [
        "t(A,B) :- e(A,B).",
        "t_exists_2(A) :- t(B,A).",
        "t(A,B) :- e(A,C), t(C,B), t_exists_2(A), t(D,D).",
    ]


def test_goal_mode_ignores_a_background_predicate_named_like_the_projection():
    fb = FactBase()
    fb.add_tuples("e", [("a", "b"), ("b", "c"), ("c", "d")])
    fb.add_tuples("t_exists_1", [("a",)])
    plans = [[Lit("e", (0, 1))], [Lit("e", (0, 1)), Lit("t", (2, 0))]]
    store = Store(fb)
    queries = store.intern([("a", "b"), ("b", "c"), ("c", "d")], 2)
    # t(D,A) needs some t into A; the background t_exists_1(a) must not count as one.
    assert least_model(plans, KEY, store, queries, goal=True).tolist() == [True, True, True]
    assert least_model(plans[1:], KEY, Store(fb), queries, goal=True).tolist() == [False] * 3
