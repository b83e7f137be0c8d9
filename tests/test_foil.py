"""FOIL learns the intended definitions, recursive ones included, and copes with noise."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from bench.foil import flip_labels
from foilkit import FOIL, Task, TaskError, evaluate, parse_program
from foilkit.commands.examples import find_example
from foilkit.facts.bindings import extension_counts
from foilkit.facts.factbase import FactBase
from foilkit.facts.joins import Table
from foilkit.language.terms import Atom, Const
from foilkit.learning import mdl
from foilkit.learning.problem import build_problem
from foilkit.learning.scoring import score_candidates
from foilkit.learning.task import parse_foil6
from tests.shared_data import DATA, require

ILP = DATA / "ilp"
FOIL6 = DATA / "foil6"
TASKS = ["ancestor", "aunt", "eastbound", "grandparent", "path", "zendo"]
RECURSIVE = {"ancestor", "path"}


def load(name: str, split: str) -> Task:
    return Task.from_directory(ILP / name / split)


def recursive_clauses(theory) -> int:
    return sum(
        any(lit.atom.key == (theory.target, theory.arity) for lit in c.body)
        for c in theory.clauses
    )


@pytest.mark.parametrize("name", TASKS)
def test_learns_each_shared_task_exactly(name):
    model = FOIL().fit(load(name, "train"))
    assert model.theory_.score(load(name, "test"))["accuracy"] == 1.0
    assert model.theory_.score(load(name, "train"))["accuracy"] == 1.0
    if name in RECURSIVE:
        assert recursive_clauses(model.theory_) >= 1
        assert len(model.theory_) == 2
    else:
        assert len(model.theory_) == 1
    # What is printed parses back to the same clauses.
    assert parse_program(str(model.theory_)).clauses == model.theory_.clauses


def test_path_is_the_textbook_recursion():
    theory = FOIL().fit(load("path", "train")).theory_
    text = set(str(theory).splitlines())
    assert "path(A,B) :- edge(A,B)." in text
    assert text & {"path(A,B) :- edge(A,C), path(C,B).", "path(A,B) :- edge(C,B), path(A,C)."}


def test_numeric_threshold_on_zendo():
    theory = FOIL().fit(load("zendo", "train")).theory_
    (clause,) = theory.clauses
    comparisons = [lit.atom for lit in clause.body if lit.atom.is_comparison]
    assert len(comparisons) == 1 and comparisons[0].pred == "=<"
    assert 0.3 < comparisons[0].args[1].value <= 0.45


GROWS = "S: continuous.\n\ngrows(S,S)\n1,2\n2,5\n0.5,3\n4,7\n;\n2,1\n5,2\n3,0.5\n7,4\n.\n"


def test_order_between_two_continuous_variables():
    # FOIL 6's `A > B` (GTVAR): no threshold on either argument alone separates these.
    (task,) = parse_foil6(GROWS)
    assert str(FOIL().fit(task).theory_) == "grows(A,B) :- A =< B."
    assert len(FOIL(thresholds=False).fit(task).theory_) == 0


def test_a_threshold_pays_for_its_cut_once_chosen():
    # FOIL 6 (evaluatelit.c): a continuous variable is one choice among the candidates
    # for each side of its threshold; naming the cut adds log2(possible cuts) to that
    # literal alone, and only once it is chosen.
    (task,) = parse_foil6(GROWS)
    problem = build_problem(task, recursion=False)
    table = Table.start(problem.examples)
    scored, bits = score_candidates(problem, [], list(problem.head_types), table,
                                    problem.is_pos[table.origin], max_vars=4)
    thresholds = [s for s in scored if s.lit.const is not None]
    assert thresholds and any(s.lit.args == (0, 1) for s in scored)
    # 2 x (A > B, A =< B) and two sides of two thresholds: 6 candidates.
    assert bits == pytest.approx(math.log2(6))
    assert all(s.test_bits == bits for s in scored)
    # 7 distinct values of A (and of B) on the 8 bindings, so 6 possible cuts.
    assert all(s.cut_bits == pytest.approx(math.log2(6)) for s in thresholds)


def test_order_literals_are_counted_as_one_literal_at_a_time():
    # Thresholds and `X > Y` are scored together from one comparison matrix; each must
    # count what extending the bindings by that literal alone gives.
    (task,) = parse_foil6(GROWS)
    problem = build_problem(task, recursion=False)
    table = Table.start(problem.examples)
    pos_rows = problem.is_pos[table.origin]
    scored, _ = score_candidates(problem, [], list(problem.head_types), table, pos_rows,
                                 max_vars=4)
    compared = [s for s in scored if s.lit.pred in ("=<", ">")]
    assert len(compared) == 6
    for s in compared:
        counts = extension_counts(problem.store, table, s.lit)
        assert s.extensions == counts.sum()
        assert (s.kept_pos, s.kept_neg) == (int((counts > 0)[pos_rows].sum()),
                                            int((counts > 0)[~pos_rows].sum()))


def test_clause_bits_discount_each_literal_by_its_place():
    # FOIL 6's CodingCost: the k-th paid literal costs log2(k) less, never below 0;
    # determinate literals (0) are free and take no place.
    assert mdl.clause_bits([5.0, 0, 5.0, 1.0]) == pytest.approx(5.0 + 4.0 + 0.0)
    assert mdl.added_bits([5.0, 0, 5.0], 3.0) == pytest.approx(3.0 - math.log2(3))


@pytest.mark.parametrize("name", TASKS)
def test_five_percent_label_noise(name):
    # The learner's target: test accuracy >= 0.95 in at least 9 of 10 seeds of flipped
    # labels (one seed may flip the few examples a clause rests on: aunt seed 6).
    train, test = load(name, "train"), load(name, "test")
    accuracies = []
    for seed in range(10):
        theory = FOIL().fit(flip_labels(train, 0.05, seed=seed)).theory_
        accuracies.append(theory.score(test)["accuracy"])
        if seed == 0:
            assert 1 <= len(theory) <= 3
            assert sum(len(c.body) for c in theory.clauses) <= 8
    assert sum(a >= 0.95 for a in accuracies) >= 9, accuracies


def test_near_ties_go_to_the_literal_that_separates_examples():
    # With these two labels flipped, `parent(D,B)` (B has some parent) gains 0.06 bits
    # more than `parent(C,B)` by counting bindings, since people have one or two parents.
    noisy = flip_labels(load("aunt", "train"), 0.05, seed=3)
    theory = FOIL().fit(noisy).theory_
    assert str(theory) == "aunt(A,B) :- sibling(A,C), parent(C,B)."
    assert theory.score(load("aunt", "test"))["accuracy"] == 1.0


def test_member_learns_foil6_definition():
    (task,) = Task.from_foil6(FOIL6 / "member.d")
    theory = FOIL().fit(task).theory_
    assert set(str(theory).splitlines()) == {
        "member(A,B) :- components(B,A,C).",
        "member(A,B) :- components(B,C,D), member(A,D).",
    }
    test = dataclasses.replace(task, pos=task.test_pos, neg=task.test_neg)
    assert theory.score(test)["accuracy"] == 1.0


def test_hinton_kinship_targets():
    tasks = Task.from_foil6(FOIL6 / "hinton.d")
    assert len(tasks) == 12
    for task in tasks:
        theory = FOIL().fit(task).theory_
        assert theory.score(task)["accuracy"] == 1.0, task.target
        assert len(theory) <= 2, task.target
    father = next(t for t in tasks if t.target == "Father")
    assert str(FOIL().fit(father).theory_) == "'Father'(A,B) :- 'Mother'(C,B), 'Husband'(A,C)."


def test_weather_keeps_a_literal_that_drops_every_false_positive():
    # `\+ rain(A)` loses the rainy low-humidity days but removes the clause's four
    # false positives; a later clause picks those days up, so it pays its bits.
    with find_example("weather").path() as path:
        (task,) = Task.from_foil6(path)
    theory = FOIL().fit(task).theory_
    assert "play(A) :- humidity(A,B), B =< 75.5, \\+ rain(A)." in str(theory).splitlines()
    assert theory.score(task)["accuracy"] == 1.0
    test = dataclasses.replace(task, pos=task.test_pos, neg=task.test_neg)
    assert theory.score(test)["accuracy"] == 1.0


def test_ncm_choose_is_learned_with_the_multiplicative_recursion():
    (task,) = [t for t in Task.from_foil6(FOIL6 / "ncm.d") if t.target == "choose"]
    theory = FOIL().fit(task).theory_
    assert theory.score(task)["accuracy"] == 1.0
    recursive = [c for c in theory.clauses if any(lit.atom.pred == "choose" for lit in c.body)]
    assert len(recursive) == 1
    # Beyond the data (n <= 5, products <= 100): with the true base case and wider
    # tables, the learned recursive clause alone derives every n choose k up to n = 9.
    top = 9
    largest = max(math.comb(top, k) for k in range(top + 1)) * top
    facts = [f"num({i})." for i in range(top + 1)]
    facts += [f"dec({i + 1},{i})." for i in range(top)]
    facts += [
        f"mult({a},{b},{a * b})." for a in range(top + 1) for b in range(largest + 1)
        if a * b <= largest
    ]
    program = "\n".join([str(recursive[0]), "choose(N,0,1) :- num(N).", *facts])
    derived = {tuple(a.args) for a in evaluate(program).atoms("choose", 3)}
    expected = {
        (Const(n), Const(k), Const(math.comb(n, k))) for n in range(top + 1) for k in range(n + 1)
    }
    assert derived == expected


def family(n: int = 4) -> FactBase:
    bk = FactBase()
    bk.add_tuples("parent", [(f"{x}0", f"{x}1") for x in "abcdefgh"[:n]])
    bk.add_tuples("parent", [(f"{x}1", f"{x}2") for x in "abcdefgh"[:n]])
    return bk


def test_closed_world_negatives_are_generated():
    task = Task(family(), "grandparent", 2, pos=[(f"{x}0", f"{x}2") for x in "abcd"])
    model = FOIL().fit(task)
    # 12 people: every other ordered pair is a negative.
    assert model.n_examples_ == 12 * 12
    assert str(model.theory_) == "grandparent(A,B) :- parent(C,B), parent(A,C)."


def test_closed_world_negatives_are_sampled_with_a_seed():
    task = Task(family(8), "grandparent", 2, pos=[(f"{x}0", f"{x}2") for x in "abcdefgh"])
    a = FOIL(max_negatives=50, seed=1).fit(task)
    b = FOIL(max_negatives=50, seed=1).fit(task)
    assert a.n_examples_ == 8 + 50
    assert str(a.theory_) == str(b.theory_)


def test_interpretations_share_the_code_path():
    scenes = []
    rng = np.random.default_rng(0)
    for _ in range(40):
        red = bool(rng.integers(2))
        on_blue = bool(rng.integers(2))
        facts = [Atom("ball", (Const("b"),)), Atom("block", (Const("k"),))]
        if red:
            facts.append(Atom("red", (Const("b"),)))
        if on_blue:
            facts.append(Atom("on", (Const("b"), Const("k"))))
            facts.append(Atom("blue", (Const("k"),)))
        scenes.append((facts, ("b",), red and on_blue))
    task = Task.from_interpretations("falls", 1, scenes)
    theory = FOIL().fit(task).theory_
    assert theory.interpretations
    assert str(theory) in {"falls(A) :- red(A), on(A,B).", "falls(A) :- on(A,B), red(A)."}
    assert theory.score(task)["accuracy"] == 1.0
    covered = theory.covers([(facts, args) for facts, args, _ in scenes[:10]])
    assert covered.tolist() == [label for _, _, label in scenes[:10]]


def test_max_body_bounds_every_clause():
    theory = FOIL(max_body=1).fit(load("grandparent", "train")).theory_
    assert all(len(c.body) <= 1 for c in theory.clauses)


def test_time_limit_returns_what_was_found():
    model = FOIL(time_limit=0.0).fit(load("grandparent", "train"))
    assert model.timed_out_
    assert len(model.theory_) == 0


def test_grow_and_prune_split_with_false_positive_cap():
    model = FOIL(prune_split=0.25, max_fp_rate=0.1, max_body=5, seed=3)
    theory = model.fit(load("grandparent", "train")).theory_
    assert theory.score(load("grandparent", "test"))["accuracy"] >= 0.95


def test_same_seed_same_theory():
    noisy = flip_labels(load("aunt", "train"), 0.05, seed=2)
    assert str(FOIL(seed=4).fit(noisy).theory_) == str(FOIL(seed=4).fit(noisy).theory_)


@pytest.mark.parametrize(
    ("params", "message"),
    [
        ({"max_body": 0}, "max_body"),
        ({"max_vars": -2}, "max_vars"),
        ({"min_accuracy": 2.0}, "min_accuracy"),
        ({"prune_split": 1.0}, "prune_split"),
        ({"negatives": "some"}, "negatives"),
        ({"max_negatives": 0}, "max_negatives"),
        ({"max_tuples": 2.5}, "max_tuples"),
        ({"determinate_ratio": 1.5}, "determinate_ratio"),
        ({"max_fp_rate": -0.1}, "max_fp_rate"),
        ({"time_limit": -1}, "time_limit"),
        ({"time_limit": float("nan")}, "time_limit"),
        ({"verbose": -1}, "verbose"),
        ({"negation": "some"}, "negation"),
        ({"backups": -1}, "backups"),
        ({"max_weak": 1.5}, "max_weak"),
        ({"max_depth": 0}, "max_depth"),
        ({"min_alt_frac": 1.2}, "min_alt_frac"),
        ({"allowance": 0}, "allowance"),
        ({"allowance": True}, "allowance"),
        ({"prune": "mdl"}, "prune"),
        ({"mdl": "yes"}, "mdl"),
    ],
)
def test_bad_hyperparameters(params, message):
    with pytest.raises(TaskError, match=message):
        FOIL(**params).fit(load("grandparent", "train"))


def test_given_negatives_required_when_asked_for():
    task = Task(family(), "grandparent", 2, pos=[("a0", "a2")])
    with pytest.raises(TaskError, match="negatives='given'"):
        FOIL(negatives="given").fit(task)


def childless_task(seed: int = 0) -> Task:
    rng = np.random.default_rng(seed)
    people = [f"p{i}" for i in range(40)]
    pairs = [(people[i], people[j]) for i in range(40) for j in range(i + 1, 40)
             if rng.random() < 0.04]
    bk = FactBase()
    bk.add_tuples("parent", pairs)
    bk.add_tuples("person", [(p,) for p in people])
    parents = {a for a, _ in pairs}
    return Task(bk, "childless", 1, pos=[(p,) for p in people if p not in parents],
                neg=[(p,) for p in people if p in parents])


def test_negated_literal_over_an_anonymous_variable():
    task = childless_task()
    theory = FOIL().fit(task).theory_
    assert theory.score(task)["accuracy"] == 1.0
    assert any(lit.negated and "_" in str(lit) for c in theory.clauses for lit in c.body)
    assert parse_program(str(theory)).clauses == theory.clauses
    # Without FOIL 6's anonymous negation the same data need another definition.
    bound = FOIL(negation="bound").fit(task).theory_
    assert "_" not in str(bound)


def test_repeated_predicate_with_a_fresh_variable():
    # Two cars of one train, each with its own property: FOIL 6 allows
    # has_car(A,C) after has_car(A,B) once B is used by another literal.
    rng = np.random.default_rng(3)
    bk = FactBase()
    cars, pos, neg = [], [], []
    props: dict[str, list] = {"long": [], "closed": []}
    for t in range(60):
        train = f"t{t}"
        features = []
        for c in range(3):
            car = f"{train}c{c}"
            cars.append((train, car))
            long, closed = bool(rng.random() < 0.4), bool(rng.random() < 0.5)
            features.append((long, closed))
            if long:
                props["long"].append((car,))
            if closed:
                props["closed"].append((car,))
        # A long car that is open, and a closed car.
        east = any(lg and not cl for lg, cl in features) and any(cl for _, cl in features)
        (pos if east else neg).append((train,))
    bk.add_tuples("has_car", cars)
    for name, rows in props.items():
        bk.add_tuples(name, rows)
    task = Task(bk, "east", 1, pos=pos, neg=neg)
    theory = FOIL().fit(task).theory_
    assert theory.score(task)["accuracy"] == 1.0
    assert any(sum(lit.atom.pred == "has_car" for lit in c.body) == 2 for c in theory.clauses)


def test_foil6_preset_has_foil6_defaults():
    model = FOIL.foil6()
    assert (model.determinate_ratio, model.max_depth, model.backups, model.min_alt_frac,
            model.max_vars, model.max_weak, model.search) == (0.8, 4, 20, 0.8, 52, 3, "greedy")
    assert (model.allowance, model.prune) == (1.1, "foil6")
    assert (FOIL().search, FOIL().allowance, FOIL().prune) == ("auto", 1.0, True)
    assert FOIL.foil6(max_depth=2).max_depth == 2
    assert FOIL.foil6().fit(load("grandparent", "train")).theory_.score(
        load("grandparent", "test"))["accuracy"] == 1.0


def test_variable_depth_limit():
    # ancestor at depth 3 needs a chain of new variables: with depth 1, only literals on
    # the head's variables (and one step from them) are possible.
    task = load("grandparent", "train")
    shallow = FOIL(max_depth=1, recursion=False).fit(task).theory_
    deep = FOIL(recursion=False).fit(task).theory_
    assert deep.score(task)["accuracy"] == 1.0
    for clause in shallow.clauses:
        names = {str(a) for lit in clause.body for a in lit.atom.args}
        head = {str(a) for a in clause.head.args}
        # Every variable is the head's or introduced by a literal on head variables only.
        assert len(names - head) <= len(clause.body)


def test_unread_determinate_literals_do_not_use_up_max_vars():
    # iggp-rps-next-score's bias allows 7 variables. Determinate literals added while no
    # literal gains (every player's score, the other player) named 4 of them before
    # anything was read, so the clause ran out of variables one literal short (0.849).
    # Until a later literal reads them they cost nothing; the learned clauses still keep
    # to 7 variables.
    task = Task.from_directory(require(DATA / "popper" / "iggp-rps-next-score"))
    assert task.max_vars == 7
    theory = FOIL().fit(task).theory_
    assert theory.score(task)["accuracy"] == 1.0
    for clause in theory.clauses:
        names = {str(a) for lit in clause.body for a in lit.atom.args} | {
            str(a) for a in clause.head.args}
        assert len(names - {"_"}) <= 7


def test_printed_theories_run_as_datalog_programs():
    # A head variable that only a negated literal mentions gets the literal that binds
    # it first (person(A)); the printed theory then runs in the Datalog engine and
    # derives exactly the covered examples.
    task = childless_task()
    theory = FOIL().fit(task).theory_
    assert str(theory).startswith("childless(A) :- person(A), \\+ parent(A,_).")
    derived = {a.args[0].value for a in evaluate(str(theory), task.background)
               .atoms("childless", 1)}
    assert derived == {p for (p,) in task.pos}
    for name in ("grandparent", "aunt", "eastbound"):
        train = load(name, "train")
        theory = FOIL().fit(train).theory_
        derived = {tuple(a.value for a in atom.args)
                   for atom in evaluate(str(theory), train.background)
                   .atoms(theory.target, theory.arity)}
        covered = theory.covers(train.pos + (train.neg or []), train.background)
        assert derived >= {t for t, c in zip(train.pos + (train.neg or []), covered,
                                             strict=True) if c}


def test_beam_search_finds_what_greedy_growing_misses():
    zendo2 = Task.from_directory(DATA / "popper" / "zendo2")
    # Under the encoding's stopping (mdl=True): "auto" would fall back on the greedy fit
    # without it, which explains every example with clauses that do not pay for themselves.
    greedy = FOIL(search="greedy", mdl=True).fit(zendo2).theory_.score(zendo2)["accuracy"]
    auto = FOIL().fit(zendo2).theory_.score(zendo2)["accuracy"]
    assert greedy < 0.9 and auto == 1.0
    # The rule needs `piece(A,C)`, which keeps every example, before `coord1(C,D)` can
    # say that two pieces share a coordinate: the beam keeps it beside clauses that keep
    # the same examples with other bindings.
    beam = FOIL(search="beam").fit(zendo2).theory_
    assert beam.score(zendo2)["accuracy"] == 1.0
    assert any(sum(lit.atom.pred == "piece" for lit in clause.body) == 2
               and sum(lit.atom.pred == "coord1" for lit in clause.body) == 2
               for clause in beam.clauses)
    with pytest.raises(TaskError, match="search"):
        FOIL(search="complete").fit(load("grandparent", "train"))


def test_free_determinate_variables_count_once_read():
    from foilkit.facts.bindings import Lit
    from foilkit.learning.clause_state import Clause

    # f(A,B) :- p(A,C), q(C,D), r(B,E): p and q free determinate literals, r chosen.
    body = [Lit("p", (0, 2)), Lit("q", (2, 3)), Lit("r", (1, 4))]
    clause = Clause(body, ["t"] * 5, [0] * 5, None, [0, 0, 9], free=[True, True, False])
    budget = clause.var_budget(head=2)
    assert budget.count == 3  # A, B and E: C and D go when p and q are dropped
    assert budget.with_literal(Lit("s", (0, 5))) == 4
    assert budget.with_literal(Lit("s", (2, 5))) == 5  # reading C keeps p
    assert budget.with_literal(Lit("s", (3, 5))) == 6  # reading D keeps q, and q reads C
    assert budget.with_literal(Lit("s", (3,), negated=True)) == 5


def test_too_few_examples_for_the_encoding_fall_back_on_consistency():
    # Three objects a part of which is red and a part big, against three that lack one:
    # listing 3 positives among 6 takes 7 bits, fewer than any clause that separates
    # them, so the encoding-length stopping leaves no clause; "auto" then takes the fit
    # without it, which explains every example.
    bk = FactBase()
    parts = {"a": ("r", "b"), "b": ("rb", "x"), "c": ("x", "rb"),
             "d": ("r", "x"), "e": ("x", "b"), "f": ("x", "y")}
    for obj, kinds in parts.items():
        for i, kind in enumerate(kinds):
            bk.add_tuples("part", [(obj, f"{obj}{i}")])
            for pred, letter in (("red", "r"), ("big", "b")):
                if letter in kind:
                    bk.add_tuples(pred, [(f"{obj}{i}",)])
    task = Task(bk, "t", 1, pos=[("a",), ("b",), ("c",)], neg=[("d",), ("e",), ("f",)])
    assert len(FOIL(mdl=True).fit(task).theory_) == 0
    assert FOIL().fit(task).score(task) == 1.0
    assert str(FOIL().fit(task).theory_) == str(FOIL(mdl=False).fit(task).theory_)


def test_foil6_allowance_is_its_encode():
    # FOIL 6.4's Encode(p) = 1.1 * (log2 N + log2 C(N, p)), N all the training tuples.
    from foilkit.learning import mdl

    bits = mdl.clause_allowance(3, 20, mdl.FOIL6_ALLOWANCE)
    assert bits == pytest.approx(1.1 * (math.log2(20) + math.log2(math.comb(20, 3))))
    assert mdl.clause_allowance(3, 20) == pytest.approx(mdl.explicit_bits(3, 20))


def test_sift_clauses_drops_the_latest_clause_no_positive_needs():
    from foilkit.facts.bindings import Lit
    from foilkit.learning.clause_state import Clause
    from foilkit.learning.problem import build_problem
    from foilkit.learning.pruning import sift_clauses

    bk = FactBase()
    bk.add_tuples("p", [("a",), ("b",)])
    bk.add_tuples("q", [("b",), ("c",)])
    bk.add_tuples("r", [("a",), ("c",)])
    task = Task(bk, "t", 1, pos=[("a",), ("b",), ("c",)], neg=[("d",)])
    problem = build_problem(task)

    def clause(pred: str) -> Clause:
        return Clause([Lit(pred, (0,))], ["_"], [0], None)

    grow = np.ones(len(problem.examples), bool)
    # Each positive is covered twice: r goes first (the latest), then p and q cover one
    # positive each alone, so both stay.
    kept = sift_clauses(problem, [clause("p"), clause("q"), clause("r")], grow)
    assert [c.body[0].pred for c in kept] == ["p", "q"]
    # With p twice, r goes, then q is needed (c), the second p goes, and the first p
    # is needed (a).
    kept = sift_clauses(problem, [clause("p"), clause("p"), clause("q"), clause("r")], grow)
    assert [c.body[0].pred for c in kept] == ["p", "q"]
