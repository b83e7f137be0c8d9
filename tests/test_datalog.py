"""foilkit.evaluate against independent oracles, and every error it reports.

Oracles: networkx (transitive closure, depths for same-generation on trees)
and a naive fixpoint written plainly below (`naive_model`) for small random
programs, hand-made and hypothesis-generated.
"""

import itertools
import random

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from foilkit import DatalogError, FactBase, evaluate, parse_program
from foilkit.language.terms import Atom, Clause, Compound, Const, Literal, Program, Var

X, Y, Z, W = Var("X"), Var("Y"), Var("Z"), Var("W")


def atom(pred, *args):
    return Atom(pred, tuple(a if isinstance(a, Var) else Const(a) for a in args))


def lit(pred, *args, negated=False):
    return Literal(atom(pred, *args), negated)


def rows_of(fb: FactBase, name: str, arity: int) -> set[tuple]:
    values = fb.symbols._values
    return {tuple(values[i] for i in row) for row in fb.relation(name, arity).tolist()}


def edges_fb(edges) -> FactBase:
    fb = FactBase()
    fb.add_tuples("edge", edges, arity=2)
    return fb


def nx_closure(edges, nodes) -> set[tuple]:
    nx = pytest.importorskip("networkx")  # an extra's package: these oracles skip without it
    g = nx.DiGraph()
    g.add_nodes_from(nodes)
    g.add_edges_from(edges)
    return set(nx.transitive_closure(g, reflexive=False).edges())


def random_graph(seed, n=40, m=60):
    rng = random.Random(seed)
    return [(rng.randrange(n), rng.randrange(n)) for _ in range(m)]


CLOSURES = {
    "right": [
        Clause(atom("path", X, Y), (lit("edge", X, Y),)),
        Clause(atom("path", X, Y), (lit("edge", X, Z), lit("path", Z, Y))),
    ],
    "left": [
        Clause(atom("path", X, Y), (lit("edge", X, Y),)),
        Clause(atom("path", X, Y), (lit("path", X, Z), lit("edge", Z, Y))),
    ],
    "nonlinear": [
        Clause(atom("path", X, Y), (lit("edge", X, Y),)),
        Clause(atom("path", X, Y), (lit("path", X, Z), lit("path", Z, Y))),
    ],
    # path through alternating relations: odd and even numbers of steps
    "mutual": [
        Clause(atom("odd", X, Y), (lit("edge", X, Y),)),
        Clause(atom("odd", X, Y), (lit("edge", X, Z), lit("even", Z, Y))),
        Clause(atom("even", X, Y), (lit("edge", X, Z), lit("odd", Z, Y))),
        Clause(atom("path", X, Y), (lit("odd", X, Y),)),
        Clause(atom("path", X, Y), (lit("even", X, Y),)),
    ],
}


@pytest.mark.parametrize("shape", sorted(CLOSURES))
@pytest.mark.parametrize("seed", range(4))
def test_transitive_closure_matches_networkx(shape, seed):
    edges = random_graph(seed)
    got = evaluate(Program(tuple(CLOSURES[shape])), edges_fb(edges))
    assert rows_of(got, "path", 2) == nx_closure(edges, range(40))


def test_chain_closure_counts():
    edges = [(i, i + 1) for i in range(300)]
    got = evaluate(Program(tuple(CLOSURES["right"])), edges_fb(edges))
    assert got.count("path", 2) == 300 * 301 // 2


def test_same_generation_on_random_trees_matches_depths():
    rng = random.Random(7)
    for n in (30, 200):
        parent_of = {c: rng.randrange(c) for c in range(1, n)}
        fb = FactBase()
        fb.add_tuples("par", list(parent_of.items()))
        program = parse_program(
            "sg(X,Y) :- par(X,P), par(Y,P), X \\= Y.\nsg(X,Y) :- par(X,A), sg(A,B), par(Y,B).\n"
        )
        got = rows_of(evaluate(program, fb), "sg", 2)
        nx = pytest.importorskip("networkx")
        tree = nx.DiGraph((p, c) for c, p in parent_of.items())
        depth = nx.shortest_path_length(tree, 0)
        want = {(a, b) for a in range(1, n) for b in range(1, n) if a != b and depth[a] == depth[b]}
        assert got == want


def test_same_generation_on_random_graphs_matches_the_naive_fixpoint():
    program = parse_program(
        "sg(X,Y) :- par(X,P), par(Y,P), X \\= Y.\nsg(X,Y) :- par(X,A), sg(A,B), par(Y,B).\n"
    )
    for seed in range(3):
        edges = set(random_graph(seed, n=25, m=40))
        want = naive_model([list(program.clauses)], {("par", 2): edges})[("sg", 2)]
        assert rows_of(evaluate(program, _fb({"par": sorted(edges)})), "sg", 2) == want


# --- a naive fixpoint, the plainest possible oracle -------------------------------------


def _value(term, env):
    return env[term] if isinstance(term, Var) else term.value


def _compare(op, a, b):
    return {
        "=": a == b,
        "\\=": a != b,
        "<": a < b,
        "=<": a <= b,
        ">": a > b,
        ">=": a >= b,
    }[op]


def _bodies(body, facts, env):
    """Every extension of `env` that satisfies `body`, left to right (Prolog order)."""
    if not body:
        yield env
        return
    first, rest = body[0], body[1:]
    a = first.atom
    if a.is_comparison:
        left, right = a.args
        if isinstance(left, Var) and left not in env and a.pred == "=" and not first.negated:
            yield from _bodies(rest, facts, {**env, left: _value(right, env)})
        elif _compare(a.pred, _value(left, env), _value(right, env)) != first.negated:
            yield from _bodies(rest, facts, env)
        return
    matches = []
    for row in facts.get(a.key, ()):
        new = dict(env)
        ok = True
        for arg, v in zip(a.args, row, strict=True):
            if isinstance(arg, Const):
                ok = arg.value == v
            elif arg.name == "_":
                continue
            elif arg in new:
                ok = new[arg] == v
            else:
                new[arg] = v
            if not ok:
                break
        if ok:
            matches.append(new)
    if first.negated:
        if not matches:
            yield from _bodies(rest, facts, env)
    else:
        for new in matches:
            yield from _bodies(rest, facts, new)


def naive_model(strata: list[list[Clause]], facts: dict) -> dict:
    """Apply every rule of a stratum to everything known until nothing changes."""
    facts = {k: set(v) for k, v in facts.items()}
    for rules in strata:
        changed = True
        while changed:
            changed = False
            for rule in rules:
                derived = {
                    tuple(_value(t, env) for t in rule.head.args)
                    for env in _bodies(rule.body, facts, {})
                }
                known = facts.setdefault(rule.head.key, set())
                if not derived <= known:
                    known |= derived
                    changed = True
    return facts


def test_naive_oracle_agrees_on_a_hand_made_stratified_program():
    program = parse_program(
        """
        node(X) :- e(X,_).
        node(Y) :- e(_,Y).
        reach(X,Y) :- e(X,Y).
        reach(X,Y) :- reach(X,Z), e(Z,Y).
        unreach(X,Y) :- node(X), node(Y), \\+ reach(X,Y).
        small(X) :- node(X), X < 3.
        loner(X) :- node(X), \\+ e(X,_), \\+ e(_,X).
        next(X,Y) :- small(X), Y = X.
        """
    )
    edges = [(0, 1), (1, 2), (3, 3), (4, 0)]
    rules = list(program.clauses)
    strata = [rules[:4], rules[4:]]
    want = naive_model(strata, {("e", 2): edges})
    got = evaluate(program, _fb({"e": edges}))
    for key in [("node", 1), ("reach", 2), ("unreach", 2), ("small", 1), ("next", 2)]:
        assert rows_of(got, *key) == want[key], key


def _fb(tables: dict) -> FactBase:
    fb = FactBase()
    for name, rows in tables.items():
        rows = list(rows)
        if rows:
            fb.add_tuples(name, rows)
    return fb


# --- hypothesis: random stratified programs ---------------------------------------------

VARS = [X, Y, Z]
EDB = {"e": 2, "f": 1}


@st.composite
def programs(draw):
    """Two strata of two derived predicates each; stratum 2 may negate stratum 1."""
    idb = [("p", 2), ("q", 1), ("r", 2), ("s", 1)]
    strata = [[], []]
    for level in (0, 1):
        own = idb[2 * level : 2 * level + 2]
        lower = idb[: 2 * level]
        for head_key in own:
            for _ in range(draw(st.integers(1, 3))):
                positives = []
                for _ in range(draw(st.integers(1, 3))):
                    name, arity = draw(st.sampled_from(list(EDB.items()) + own + lower))
                    args = tuple(
                        draw(st.sampled_from(VARS + [Const(0), Const(1)])) for _ in range(arity)
                    )
                    positives.append(Literal(Atom(name, args)))
                bound = sorted(
                    {a for p in positives for a in p.atom.args if isinstance(a, Var)}, key=str
                )
                if not bound:
                    positives.append(Literal(Atom("f", (X,))))
                    bound = [X]
                body = list(positives)
                if lower and draw(st.booleans()):
                    name, arity = draw(st.sampled_from(lower + list(EDB.items())))
                    args = tuple(draw(st.sampled_from(bound + [Var("_")])) for _ in range(arity))
                    body.append(Literal(Atom(name, args), negated=True))
                if draw(st.booleans()):
                    op = draw(st.sampled_from(["=", "\\=", "<", "=<"]))
                    body.append(
                        Literal(
                            Atom(
                                op,
                                (
                                    draw(st.sampled_from(bound)),
                                    draw(st.sampled_from(bound + [Const(1)])),
                                ),
                            )
                        )
                    )
                head_args = tuple(draw(st.sampled_from(bound)) for _ in range(head_key[1]))
                strata[level].append(Clause(Atom(head_key[0], head_args), tuple(body)))
    e = draw(st.sets(st.tuples(st.integers(0, 4), st.integers(0, 4)), max_size=10))
    f = draw(st.sets(st.tuples(st.integers(0, 4)), max_size=4))
    return strata, {("e", 2): e, ("f", 1): f}


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(programs())
def test_random_programs_match_the_naive_fixpoint(case):
    strata, edb = case
    want = naive_model(strata, edb)
    fb = FactBase()
    for (name, arity), rows in edb.items():
        fb.add_tuples(name, sorted(rows), arity=arity)
    got = evaluate(Program(tuple(strata[0] + strata[1])), fb)
    for key in [("p", 2), ("q", 1), ("r", 2), ("s", 1)]:
        assert rows_of(got, *key) == want.get(key, set()), key


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(programs(), st.integers(1, 4))
def test_joins_cut_into_pieces_give_the_same_model(case, limit):
    """With a tiny row limit every join is cut into pieces (plans.MAX_ROWS)."""
    import foilkit.datalog.plans

    strata, edb = case
    want = naive_model(strata, edb)
    fb = FactBase()
    for (name, arity), rows in edb.items():
        fb.add_tuples(name, sorted(rows), arity=arity)
    saved = foilkit.datalog.plans.MAX_ROWS
    foilkit.datalog.plans.MAX_ROWS = limit
    try:
        got = evaluate(Program(tuple(strata[0] + strata[1])), fb)
    finally:
        foilkit.datalog.plans.MAX_ROWS = saved
    for key in [("p", 2), ("q", 1), ("r", 2), ("s", 1)]:
        assert rows_of(got, *key) == want.get(key, set()), key


def test_a_join_with_a_huge_fan_out_is_cut_and_still_complete(monkeypatch):
    import foilkit.datalog.plans

    monkeypatch.setattr(foilkit.datalog.plans, "MAX_ROWS", 50)
    edges = [(i, i + 1) for i in range(30)]
    fb = edges_fb(edges)
    got = evaluate("tc(X,Y) :- edge(X,Y). tc(X,Z) :- tc(X,Y), tc(Y,Z).", fb)
    assert rows_of(got, "tc", 2) == {(i, j) for i in range(31) for j in range(i + 1, 31)}
    star = evaluate("p(X,Y,Z) :- e(X), e(Y), e(Z).", _fb({"e": [(i,) for i in range(12)]}))
    assert star.count("p", 3) == 12**3


@pytest.mark.parametrize("limit", [1 << 19, 3])
def test_a_few_bindings_join_a_large_relation_by_a_scan(monkeypatch, limit):
    """A one-off join of few bindings reads the relation instead of indexing it
    (plans.Join.scan); past the row limit it falls back to the index and its pieces."""
    import foilkit.datalog.plans

    monkeypatch.setattr(foilkit.datalog.plans, "MAX_ROWS", limit)
    rng = random.Random(11)
    r = {(rng.randrange(300), rng.randrange(300)) for _ in range(2_000)}
    t = {(z, rng.randrange(5)) for z in range(300)}
    fb = _fb({"r": sorted(r), "t": sorted(t)})
    got = evaluate("q(X,Y,W) :- t(Y,3), r(X,Y), r(Y,W), X \\= W.", fb)
    keep = {y for y, c in t if c == 3}
    want = {(x, y, w) for x, y in r if y in keep for y2, w in r if y2 == y and x != w}
    assert rows_of(got, "q", 3) == want


# --- semantics -------------------------------------------------------------------------


def test_family_example_reads_as_expected():
    got = evaluate(open("foilkit/examples/datalog/family.pl").read())
    assert rows_of(got, "childless", 1) == {("dora",), ("eve",)}
    assert ("ann", "eve") in rows_of(got, "ancestor", 2)
    assert rows_of(got, "sibling", 2) == {("bob", "beth"), ("beth", "bob")}


def test_input_facts_are_never_changed_and_symbols_are_shared():
    fb = _fb({"e": [(1, 2), (2, 3)]})
    got = evaluate(Program(tuple(CLOSURES["right"])), fb)
    assert fb.predicates() == [("e", 2)] and fb.count("e", 2) == 2
    assert got.symbols is fb.symbols
    assert got.count("e", 2) == 2


def test_program_facts_of_derived_predicates_are_kept():
    got = evaluate(
        "path(z, a). edge(a,b). path(X,Y) :- edge(X,Y). path(X,Y) :- path(X,Z), edge(Z,Y)."
    )
    assert rows_of(got, "path", 2) == {("z", "a"), ("a", "b"), ("z", "b")}


def test_anonymous_variables_are_distinct():
    got = evaluate("q(a,b,c). q(d,e,e). p(X) :- q(X,_,_). r(X) :- q(X,Y,Y).")
    assert rows_of(got, "p", 1) == {("a",), ("d",)}
    assert rows_of(got, "r", 1) == {("d",)}


def test_negation_with_a_local_variable_means_there_is_none():
    got = evaluate(
        "person(a). person(b). parent(a,b). "
        "c1(X) :- person(X), \\+ parent(X,_). c2(X) :- person(X), not parent(X,Y)."
    )
    assert rows_of(got, "c1", 1) == rows_of(got, "c2", 1) == {("b",)}


def test_comparisons_numbers_by_value_others_by_standard_order():
    got = evaluate(
        "v(1). v(1.0). v(2). v(a). v(b). v(-3). "
        "lt(X,Y) :- v(X), v(Y), X < Y. "
        "eq(X,Y) :- v(X), v(Y), X = Y. "
        "le(X,Y) :- v(X), v(Y), X =< Y, Y =< X."
    )
    # Python's 1 == 1.0 would blur the test: compare the printed facts.
    lt = {str(a) for a in got.atoms("lt", 2)}
    assert {"lt(1,2)", "lt(-3,1.0)", "lt(2,a)", "lt(a,b)"} <= lt
    assert not {"lt(1,1.0)", "lt(1.0,1)", "lt(b,a)", "lt(a,2)"} & lt
    eq = {str(a) for a in got.atoms("eq", 2)}
    assert "eq(1,1)" in eq and "eq(1.0,1.0)" in eq and "eq(1,1.0)" not in eq
    assert "le(1,1.0)" in {str(a) for a in got.atoms("le", 2)}


def test_order_of_integers_beyond_float_precision():
    big = 2**60
    got = evaluate(f"v({big}). v({big + 1}). lt(X,Y) :- v(X), v(Y), X < Y.")
    assert rows_of(got, "lt", 2) == {(big, big + 1)}


def test_equality_binds_and_arithmetic_is_exact():
    got = evaluate(
        "n(3). n(10). big(12345678901234567890). "
        "same(Y) :- n(X), Y = X. "
        "three(X) :- X = 3. "
        "succ(X,Y) :- n(X), Y = X + 1. "
        "half(X,Y) :- n(X), Y = X / 2. "
        "sq(Y) :- big(X), Y = X * X - 1. "
    )
    assert rows_of(got, "same", 1) == {(3,), (10,)}
    assert rows_of(got, "three", 1) == {(3,)}
    assert rows_of(got, "succ", 2) == {(3, 4), (10, 11)}
    assert rows_of(got, "half", 2) == {(3, 1.5), (10, 5)}
    assert rows_of(got, "sq", 1) == {(12345678901234567890**2 - 1,)}


def test_integer_division_and_remainders_round_toward_zero():
    # The parser reads + - * /; the other functions come as terms built in code.
    def expr(functor, *args):
        return Compound(functor, tuple(a if isinstance(a, Var) else Const(a) for a in args))

    fb = _fb({"n": [(7,), (-7,)]})
    rules = [
        Clause(atom(name, X, Y), (lit("n", X), Literal(Atom("=", (Y, expr(name, X, 2))))))
        for name in ("//", "mod", "rem", "min", "max")
    ]
    rules.append(Clause(atom("abs", X, Y), (lit("n", X), Literal(Atom("=", (Y, expr("abs", X)))))))
    got = evaluate(Program(tuple(rules)), fb)
    assert rows_of(got, "//", 2) == {(7, 3), (-7, -3)}
    assert rows_of(got, "mod", 2) == {(7, 1), (-7, 1)}
    assert rows_of(got, "rem", 2) == {(7, 1), (-7, -1)}
    assert rows_of(got, "min", 2) == {(7, 2), (-7, -7)}
    assert rows_of(got, "max", 2) == {(7, 7), (-7, 2)}
    assert rows_of(got, "abs", 2) == {(7, 7), (-7, 7)}


def test_arithmetic_in_heads_and_atoms_souffle_dialect():
    got = evaluate(
        "R(1,2). R(2,3). A(a, b, a+b) :- R(a,b). B(y) :- R(y, _), R(y - 1, _).", dialect="souffle"
    )
    assert rows_of(got, "A", 3) == {(1, 2, 3), (2, 3, 5)}
    assert rows_of(got, "B", 1) == {(2,)}


def test_recursion_that_creates_new_constants():
    got = evaluate("count(0). count(N) :- count(M), M < 300, N = M + 1.")
    assert rows_of(got, "count", 1) == {(i,) for i in range(301)}


def test_zero_arity_predicates():
    got = evaluate("p(a). ok :- p(a). bad :- p(b). fine :- \\+ bad. worse :- \\+ ok.")
    assert rows_of(got, "ok", 0) == {()} and rows_of(got, "fine", 0) == {()}
    assert rows_of(got, "bad", 0) == set() and rows_of(got, "worse", 0) == set()
    assert ("bad", 0) in got.predicates()


def test_constants_and_repeated_variables_in_rule_bodies():
    got = evaluate("e(a,a). e(a,b). e(b,b). loop(X) :- e(X,X). from_a(Y) :- e(a,Y), \\+ e(Y,a).")
    assert rows_of(got, "loop", 1) == {("a",), ("b",)}
    assert rows_of(got, "from_a", 1) == {("b",)}


def test_undefined_predicates_are_empty_and_directives_ignored():
    got = evaluate(":- dynamic foo/1.\np(a). q(X) :- p(X), \\+ foo(X). r(X) :- foo(X).")
    assert rows_of(got, "q", 1) == {("a",)} and rows_of(got, "r", 1) == set()


def test_prolog_dialect_allows_one_name_with_two_arities():
    got = evaluate("p(a). p(a,b). q(X) :- p(X). q(X) :- p(X,_).")
    assert rows_of(got, "q", 1) == {("a",)}


def test_wide_relations_with_many_constants():
    # 2**14 constants and arity 5: keys do not fit one int64 positionally.
    rng = np.random.default_rng(0)
    fb = FactBase()
    fb.add_tuples("c", [(i,) for i in range(1 << 14)])
    rows = [tuple(r) for r in rng.integers(0, 1 << 14, size=(300, 5)).tolist()]
    fb.add_tuples("w", rows + rows[:50])
    got = evaluate("v(A,B,C,D,E) :- w(A,B,C,D,E). v(E,D,C,B,A) :- v(A,B,C,D,E).", fb)
    assert rows_of(got, "v", 5) == set(rows) | {r[::-1] for r in rows}


def test_evaluating_a_result_again():
    first = evaluate(Program(tuple(CLOSURES["right"])), edges_fb([(1, 2), (2, 3)]))
    second = evaluate("twice(X,Z) :- path(X,Y), path(Y,Z).", first)
    assert rows_of(second, "twice", 2) == {(1, 3)}


def test_text_and_objects_give_the_same_model():
    text = "".join(f"{c}\n" for c in CLOSURES["mutual"])
    edges = random_graph(11)
    a = evaluate(text, edges_fb(edges))
    b = evaluate(Program(tuple(CLOSURES["mutual"])), edges_fb(edges))
    assert rows_of(a, "even", 2) == rows_of(b, "even", 2)


# --- errors ----------------------------------------------------------------------------


def error_of(text, **kw) -> DatalogError:
    with pytest.raises(DatalogError) as info:
        evaluate(text, **kw)
    return info.value


def test_head_variable_not_in_the_body():
    err = error_of("p(X) :- q(Y).", filename="bk.pl")
    assert err.code == "unbound_variable"
    assert str(err).startswith("bk.pl: head variable X")
    assert "p(X) :- q(Y)." in str(err)
    assert err.rule == parse_program("p(X) :- q(Y).").clauses[0]


def test_non_ground_fact():
    assert error_of("p(X).").code == "unbound_variable"


def test_anonymous_variable_in_a_head():
    err = error_of("ok(_) :- ok(_).")
    assert err.code == "safety_violations" and "anonymous" in str(err)


def test_comparison_on_an_unbound_variable():
    err = error_of("p(X) :- q(X), Y < 3.")
    assert err.code == "unbound_variable" and "comparison on unbound variable Y" in str(err)


def test_variable_shared_only_by_negations():
    err = error_of("p(X) :- q(X), \\+ r(Y), \\+ s(Y).")
    assert err.code == "unbound_variable" and "only under negation" in str(err)


def test_negation_through_recursion_names_the_cycle():
    err = error_of("p(X) :- q(X), \\+ r(X).\nr(X) :- p(X).")
    assert err.code == "cyclic_negation"
    assert "p/1 -> not r/1 -> p/1" in str(err)
    assert "p(X) :- q(X), \\+ r(X)." in str(err)


def test_negation_of_itself():
    err = error_of("Ok() :- not Ok()", dialect="souffle")
    assert err.code == "cyclic_negation" and "Ok/0 -> not Ok/0" in str(err)


def test_arity_mismatch_in_the_souffle_dialect():
    err = error_of("p(x) :- q(x). p(x, y) :- q(x), q(y).", dialect="souffle")
    assert err.code == "arity_mismatch" and "p is used with 2 arguments" in str(err)
    fb = FactBase()
    fb.add_tuples("F", [(0, 0, 2)])
    fb.add_tuples("F", [(1, 1)])
    with pytest.raises(DatalogError, match="F has facts of arity 2 and 3") as info:
        evaluate(Program(), fb, dialect="souffle")
    assert info.value.code == "arity_mismatch"


def test_lists_and_compound_terms_are_refused():
    assert error_of("p(X) :- q(X, [a]).").code == "unsupported_term"
    err = error_of("p(X) :- q(f(X)).")
    assert err.code == "unsupported_term" and "f(X)" in str(err)
    assert error_of("p(f(a)).").code == "unsupported_term"


def test_arithmetic_on_atoms_and_division_by_zero():
    err = error_of("n(a). m(Y) :- n(X), Y = X + 1.")
    assert err.code == "type_error" and "atom 'a'" in str(err) and "m(Y) :- n(X)" in str(err)
    assert error_of("n(0). m(Y) :- n(X), Y = 1 / X.").code == "evaluation_error"


def test_unknown_dialect():
    with pytest.raises(ValueError, match="dialect"):
        evaluate(Program(), dialect="datalog")


def test_errors_carry_a_line_when_known():
    program = parse_program("q(a).\np(X) :- q(Y).")
    lines = {program.clauses[1]: 2}
    with pytest.raises(DatalogError, match=r"^bk\.pl:2: head variable X"):
        evaluate(program, filename="bk.pl", lines=lines)


def test_every_error_is_a_foilkit_error():
    from foilkit import FoilkitError

    assert isinstance(error_of("p(X) :- q(Y)."), FoilkitError)


def test_product_of_disconnected_atoms():
    got = evaluate("a(1). a(2). b(x). b(y). ab(X,Y) :- a(X), b(Y).")
    assert rows_of(got, "ab", 2) == set(itertools.product([1, 2], ["x", "y"]))
