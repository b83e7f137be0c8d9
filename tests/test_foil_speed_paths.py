"""The fast paths of FOIL's inner loops give what the plain computation gives.

The top-down fixpoint (`least_model`, which keeps each clause's non-recursive
prefix across rounds) against the bottom-up Datalog engine; the join limit
that stops a theory too costly to evaluate; probes that switch to a
direct-address table mid-way.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from foilkit import FoilkitError, evaluate, parse_program
from foilkit.facts.bindings import Lit, Store, extend, extension_counts
from foilkit.facts.codec import rows_in
from foilkit.facts.factbase import FactBase
from foilkit.facts.joins import Table
from foilkit.learning.fixpoint import top_down
from foilkit.learning.theory import _compile
from tests.shared_data import DATA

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
    proved = top_down(plans, ("path", 2), store, queries)
    values = store.symbols.values
    asked = rows_in(proved, queries)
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
    proved = top_down(plans, ("path", 2), store, store.intern([("n0", "n5")], 2), base)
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
    from foilkit.learning import fixpoint

    monkeypatch.setattr(fixpoint, "CALL_LIMIT", 1_000)
    bk, nodes = random_graph(1, nodes=30, edges=200)
    # `path(A,C)` with C unbound joins every pair: past the (lowered) limit.
    program = parse_program(
        "path(A,B) :- edge(A,B).\npath(A,B) :- edge(C,B), path(D,C), path(D,E), edge(A,E)."
    )
    plans = [_compile(c, False) for c in program.clauses]
    store = Store(bk)
    queries = store.intern([(a, b) for a in nodes for b in nodes], 2)
    with pytest.raises(FoilkitError, match="over the limit"):
        top_down(plans, ("path", 2), store, queries)


# -- candidate enumeration and scoring against the literal-by-literal reference ----------

_NEW = -1


def reference_literals(problem, var_types, body, max_vars, negation=True):
    """The candidate predicate literals, one at a time, in FOIL's enumeration order."""
    width = len(var_types)
    head = tuple(range(problem.target[1]))
    start = 1 if problem.hidden else 0
    for sig in problem.signatures:
        options = []
        for pos, tname in enumerate(sig.types):
            if sig.hidden and pos == 0:
                options.append([0])
            else:
                options.append([v for v in range(width) if var_types[v] == tname] + [_NEW])
        for combo in itertools.product(*options):
            visible = combo[start:]
            new = visible.count(_NEW)
            if width + new > max_vars or (visible and new == len(visible)):
                continue
            if not any(
                all(c != _NEW or m != "in" for c, m in zip(combo, pattern, strict=False))
                for pattern in sig.modes
            ):
                continue
            args, nxt = [], width
            for c in combo:
                args.append(nxt if c == _NEW else c)
                nxt += c == _NEW
            args = tuple(args)
            recursive = sig.key == problem.target
            if recursive and args == head:
                continue
            def repeats(lit_args, other):
                return all(a == b if b is not None else a >= width
                           for a, b in zip(lit_args, other, strict=True))

            private = private_args(body, len(problem.head_types))
            same = [private[i] for i, b in enumerate(body) if b.key == sig.key]
            signs = [b.negated for b in body if b.key == sig.key]
            if not any(repeats(args, o) for o, neg in zip(same, signs, strict=True) if not neg):
                yield Lit(sig.name, args)
            if negation and not recursive and not any(
                repeats(args, o) for o, neg in zip(same, signs, strict=True) if neg
            ):
                yield Lit(sig.name, args, negated=True)


def private_args(body, width):
    """Each body literal's arguments, None where nothing else reads the variable: one the
    literal introduces that no later literal uses, or any new one of a negated literal."""
    widths = []
    for lit in body:
        widths.append(width)
        if not lit.negated:
            width += len({a for a in lit.args if a >= width})
    out = []
    for j, lit in enumerate(body):
        row = []
        for a in lit.args:
            read_later = any(a < widths[k] and a in body[k].args for k in range(j + 1, len(body)))
            introduced = a >= widths[j]
            row.append(None if introduced and lit.args.count(a) == 1
                       and (lit.negated or not read_later) else a)
        out.append(tuple(row))
    return out


def reference_scores(problem, table, pos_rows, lits):
    """(gain, extensions, determinate) of each literal from its own extension counts."""
    p0 = int(pos_rows.sum())
    n0 = len(pos_rows) - p0
    out = []
    for lit in lits:
        counts = extension_counts(problem.store, table, lit)
        p1, n1 = int(counts[pos_rows].sum()), int(counts[~pos_rows].sum())
        t = int(np.count_nonzero(counts[pos_rows]))
        gain = t * (math.log2(p1 / (p1 + n1)) - math.log2(p0 / (p0 + n0))) if p1 else 0.0
        new = lit.new_vars(table.width) if not lit.is_comparison else 0
        if new and t and gain / t < 1e-3:
            gain = 0.0009 + 0.0001 * new  # FOIL 6's token gain for new variables
        det = bool(np.all(counts[pos_rows] == 1) and np.all(counts[~pos_rows] <= 1))
        out.append((round(gain, 9), p1 + n1, det))
    return out


def foil6_problem(name: str):
    from foilkit import Task
    from foilkit.learning.problem import build_problem

    task = Task.from_foil6(DATA / "foil6" / f"{name}.d")[0]
    return build_problem(task)


def interpretation_problem():
    from foilkit import Task
    from foilkit.language.terms import Atom, Const
    from foilkit.learning.problem import build_problem

    rng = np.random.default_rng(5)
    examples = []
    for i in range(12):
        pieces = [f"p{j}" for j in range(rng.integers(1, 4))]
        facts = [Atom("has", (Const(f"s{i}"), Const(p))) for p in pieces]
        facts += [Atom("red", (Const(p),)) for p in pieces if rng.random() < 0.4]
        facts += [Atom("on", (Const(a), Const(b))) for a in pieces for b in pieces
                  if a != b and rng.random() < 0.5]
        examples.append((facts, (f"s{i}",), bool(rng.random() < 0.5)))
    return build_problem(Task.from_interpretations("scene", 1, examples))


@pytest.mark.parametrize("which", ["ncm", "hinton", "member", "interpretations"])
def test_grouped_candidates_and_scores_match_the_reference(which):
    from foilkit.learning.scoring import score_candidates

    if which == "interpretations":
        problem = interpretation_problem()
    else:
        if not (DATA / "foil6").is_dir():
            pytest.fail(f"shared data not found at {DATA}")
        problem = foil6_problem(which)
    rng = np.random.default_rng(0)
    store = problem.store
    store.set_rows(problem.target, problem.examples[problem.is_pos])
    table = Table.start(problem.examples)
    var_types = list(problem.head_types)
    body: list[Lit] = []
    max_vars = len(var_types) + 4
    steps = 0
    for _ in range(4):
        pos_rows = problem.is_pos[table.origin]
        if pos_rows.all() or not pos_rows.any():
            break  # FOIL stops growing here
        expected = list(reference_literals(problem, var_types, body, max_vars))
        scored, bits = score_candidates(problem, body, var_types, table, pos_rows,
                                         max_vars=max_vars, thresholds=False)
        relational = sorted((s for s in scored if not s.lit.is_comparison), key=lambda s: s.order)
        # Scoring keeps the candidates that gain or are determinate, in enumeration order.
        reference = reference_scores(problem, table, pos_rows, expected)
        useful = [i for i, (gain, _, det) in enumerate(reference) if gain > 0 or det]
        assert [s.lit for s in relational] == [expected[i] for i in useful]
        assert [s.order for s in relational] == useful
        got = [(round(s.gain, 9), s.extensions, s.determinate) for s in relational]
        assert got == [reference[i] for i in useful]
        comparisons = [s for s in scored if s.lit.is_comparison]
        assert [(round(s.gain, 9), s.extensions) for s in comparisons] == [
            r[:2] for r in reference_scores(problem, table, pos_rows, [s.lit for s in comparisons])
        ]
        width = table.width
        for s in relational:
            assert s.new_vars == s.lit.new_vars(width)
            assert s.newest == max((a for a in s.lit.args if a < width), default=0)
            assert s.rank == (round(s.gain, 9), s.new_vars, not s.lit.negated, -s.newest,
                              -s.order)
        # Without thresholds every candidate costs the same: its choice among them all.
        assert {s.bits for s in scored} <= {bits} and 2**bits >= len(scored)
        # Grow the clause by a random positive literal that keeps both labels.
        options = [lit for lit, (_, ext, _) in zip(expected, reference, strict=True)
                   if not lit.negated and 0 < ext < 5000]
        for k in rng.permutation(len(options)).tolist():
            grown = extend(store, table, options[k])
            labels = problem.is_pos[grown.origin]
            if labels.any() and not labels.all():
                break
        else:
            break
        lit = options[k]
        sig = next(g for g in problem.signatures if g.key == lit.key)
        var_types += [t for a, t in zip(lit.args, sig.types, strict=True) if a >= width]
        table = grown
        body.append(lit)
        steps += 1
    assert steps >= 2


def test_remembered_coverage_follows_the_relations_it_reads():
    from foilkit.facts.bindings import body_covers

    bk = FactBase()
    bk.add_tuples("edge", [("a", "b"), ("b", "c")])
    bk.add_tuples("mark", [("b",)])
    store = Store(bk)
    store.set_rows(("t", 1), store.intern([("a",)], 1))
    tuples = store.intern([("a",), ("b",), ("c",)], 1)
    via_mark = [Lit("edge", (0, 1)), Lit("mark", (1,))]
    via_t = [Lit("edge", (1, 0)), Lit("t", (1,))]
    first = body_covers(store, tuples, via_mark)
    assert first.tolist() == [True, False, False]
    first[:] = False  # the caller's copy: the remembered answer stays
    assert body_covers(store, tuples, via_mark).tolist() == [True, False, False]
    assert body_covers(store, tuples, via_t).tolist() == [False, True, False]
    store.set_rows(("t", 1), store.intern([("b",)], 1))
    assert body_covers(store, tuples, via_t).tolist() == [False, False, True]
    assert body_covers(store, tuples, via_mark).tolist() == [True, False, False]
    # Other examples, same body: answered for those examples.
    assert body_covers(store, tuples[::-1], via_mark).tolist() == [False, False, True]


def test_remembered_coverages_stay_within_their_budget(monkeypatch):
    from foilkit.facts import bindings

    monkeypatch.setattr(bindings, "_COVERS_KEPT", 10)
    bk = FactBase()
    bk.add_tuples("mark", [("a",)])
    store = Store(bk)
    tuples = store.intern([("a",), ("b",), ("c",), ("d",)], 1)
    bodies = [[Lit("mark", (0,))], [Lit("mark", (0,), negated=True)], [Lit("=", (0,), const="b")]]
    answers = [bindings.body_covers(store, tuples, b).tolist() for b in bodies]
    assert sum(v.size for v in store._covers.values()) <= 10
    assert [bindings.body_covers(store, tuples, b).tolist() for b in bodies] == answers
    assert answers[0] == [True, False, False, False] and answers[1] == [False, True, True, True]


def test_info_on_scalars_has_the_bits_of_info_on_arrays():
    from foilkit.learning.gain import info

    p = np.arange(0, 300)
    n = np.arange(0, 41)
    grid = info(p[:, None], n[None, :])
    scalars = np.array([[info(int(a), int(b)) for b in n] for a in p])
    assert np.array_equal(grid, scalars, equal_nan=True)
    assert info(2.5, 1.0) == float(info(np.array([2.5]), np.array([1.0]))[0])


@pytest.mark.parametrize("per_example", [1, 3])
def test_examples_kept_with_one_binding_each_is_the_reduction(per_example):
    from foilkit.learning.scoring import _Examples

    rng = np.random.default_rng(per_example)
    origin = np.repeat(np.arange(30), per_example)
    pos_rows = np.repeat(rng.random(30) < 0.4, per_example)
    examples = _Examples(origin, pos_rows)
    assert examples.one_each == (per_example == 1)
    hits = rng.random((5, len(origin))) < 0.3
    reduced = np.logical_or.reduceat(hits, examples.starts, axis=1)
    want = (np.count_nonzero(reduced[:, : examples.n_pos], axis=1),
            np.count_nonzero(reduced[:, examples.n_pos :], axis=1))
    got = examples.kept(hits)
    assert got[0].tolist() == want[0].tolist() and got[1].tolist() == want[1].tolist()
