"""Theory: printing, coverage (recursive ones to their fixpoint), scores and files."""

from __future__ import annotations

import pytest

from foilkit import FoilkitError, Task, Theory, parse_program
from foilkit.facts.bindings import Lit
from foilkit.facts.factbase import FactBase
from foilkit.language.terms import Atom, Const
from foilkit.learning.clauses import clause_from_lits, var_name


def chain(n: int) -> FactBase:
    bk = FactBase()
    bk.add_tuples("edge", [(f"n{i}", f"n{i + 1}") for i in range(n)])
    return bk


PATH = "path(A,B) :- edge(A,B).\npath(A,B) :- edge(A,C), path(C,B)."


def test_recursive_theory_reaches_its_fixpoint():
    theory = Theory.from_text(PATH)
    assert theory.recursive
    covered = theory.covers([("n0", "n30"), ("n30", "n0"), ("n5", "n6"), ("n2", "n2")], chain(30))
    assert covered.tolist() == [True, False, True, False]


def test_recursive_call_with_an_unbound_argument():
    bk = FactBase()
    bk.add_tuples("succ", [(i, i + 1) for i in range(6)])
    theory = Theory.from_text(
        "double(A,B) :- A = 0, B = 0.\n"
        "double(A,B) :- succ(C,A), double(C,D), succ(D,E), succ(E,B)."
    )
    covered = theory.covers([(2, 4), (3, 6), (2, 3), (3, 5)], bk)
    assert covered.tolist() == [True, True, False, False]


def test_head_constants_repeats_anonymous_and_local_negation():
    bk = FactBase()
    bk.add_tuples("q", [("a",), ("b",)])
    bk.add_tuples("r", [("b", "z")])
    theory = Theory.from_text("p(X,X) :- q(X), \\+ r(X,_).\np(c,Y) :- q(Y).")
    examples = [("a", "a"), ("b", "b"), ("a", "b"), ("c", "b"), ("c", "c")]
    assert theory.covers(examples, bk).tolist() == [True, False, False, True, False]


def test_comparisons_either_way_round():
    bk = FactBase()
    bk.add_tuples("size", [("p", 0.2), ("q", 0.7)])
    theory = Theory.from_text("small(A) :- size(A,B), 0.5 > B.")
    assert theory.covers([("p",), ("q",), ("r",)], bk).tolist() == [True, False, False]


def test_printed_clauses_parse_back_and_rename_variables_in_order():
    clause = clause_from_lits("p", 2, False, [Lit("q", (1, 2)), Lit("=<", (2,), const=0.5)])
    assert str(clause) == "p(A,B) :- q(B,C), C =< 0.5."
    hidden = clause_from_lits("p", 1, True, [Lit("q", (0, 1, 2)), Lit("r", (0, 2), negated=True)])
    assert str(hidden) == "p(A) :- q(A,B), \\+ r(B)."
    theory = Theory([clause, clause], "p", 2)
    assert parse_program(str(theory)).clauses == theory.clauses
    assert [var_name(i) for i in (0, 25, 26, 27)] == ["A", "Z", "A1", "B1"]


def test_save_and_load(tmp_path):
    theory = Theory.from_text("falls(A) :- red(A), on(A,B).")
    theory = Theory(theory.clauses, "falls", 1, interpretations=True)
    path = tmp_path / "theory.pl"
    theory.save(path)
    assert [p.name for p in tmp_path.iterdir()] == ["theory.pl"]
    loaded = Theory.load(path)
    assert loaded.clauses == theory.clauses
    assert (loaded.target, loaded.arity, loaded.interpretations) == ("falls", 1, True)
    red = [Atom("red", (Const("b"),)), Atom("on", (Const("b"), Const("k")))]
    assert loaded.covers([(red, ("b",)), (red[:1], ("b",))]).tolist() == [True, False]


def test_empty_theory_round_trips_through_its_header(tmp_path):
    path = tmp_path / "empty.pl"
    Theory([], "p", 3).save(path)
    loaded = Theory.load(path)
    assert (loaded.target, loaded.arity, len(loaded)) == ("p", 3, 0)
    assert loaded.covers([(1, 2, 3)], FactBase()).tolist() == [False]


def test_score_counts_the_confusion_matrix():
    bk = chain(4)
    task = Task(bk, "path", 2, pos=[("n0", "n2"), ("n1", "n3")], neg=[("n2", "n0"), ("n0", "n1")])
    score = Theory.from_text("path(A,B) :- edge(A,C), edge(C,B).").score(task)
    assert score == {
        "accuracy": 1.0,
        "precision": 1.0,
        "recall": 1.0,
        "tp": 2,
        "fp": 0,
        "tn": 2,
        "fn": 0,
    }
    score = Theory.from_text("path(A,B) :- edge(A,B).").score(task)
    assert (score["tp"], score["fp"], score["tn"], score["fn"]) == (0, 1, 1, 2)
    assert score["precision"] == 0.0 and score["accuracy"] == 0.25


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("", "no clauses"),
        ("% target: p\n", "bad target"),
        ("p(X) :- q(X).\nr(X) :- q(X).", "not a clause for p/1"),
        ("p(X) :- q(X), \\+ p(X).", "negates its own target"),
        ("p(X) :- q(X), Y < X.", "unbound"),
        ("p(X) :- q(f(X)).", "not a variable"),
    ],
)
def test_bad_theories(text, message):
    with pytest.raises(FoilkitError, match=message):
        Theory.from_text(text)


def test_covers_needs_the_background():
    with pytest.raises(FoilkitError, match="background"):
        Theory.from_text(PATH).covers([("a", "b")])


def test_score_refuses_another_target():
    task = Task(chain(2), "path", 2, pos=[("n0", "n1")])
    with pytest.raises(FoilkitError, match="cannot score"):
        Theory.from_text("q(A) :- edge(A,B).").score(task)


def test_theories_other_systems_print_constants_fresh_equalities_invented_predicates():
    from foilkit import FoilkitError
    from foilkit.language.parser import parse_term
    from foilkit.language.terms import ground_value

    bk = FactBase()
    bk.add_tuples("succ", [(0, 1), (1, 2), (2, 3)])
    bk.add_tuples("p", [("a",), ("b",)])
    theory = Theory.from_text(
        "f(A,B) :- succ(0,B), p(A).\n"
        "f(A,B) :- C = 2, succ(C,B), A = b.\n"
        "f(A,B) :- B = [1,2], inv(A).\n"
        "inv(X) :- p(X), X \\= a.\n"
    )
    lists = ground_value(parse_term("[1,2]"))
    examples = [("a", 1), ("b", 3), ("a", 3), ("b", lists), ("a", lists), ("a", 2)]
    assert theory.covers(examples, bk).tolist() == [True, True, False, True, False, False]
    assert str(theory).splitlines()[-1] == "inv(X) :- p(X), X \\= a."
    assert Theory.from_text(theory.to_text()).covers(examples, bk).tolist() == [
        True, True, False, True, False, False,
    ]
    with pytest.raises(FoilkitError, match="invented predicate inv/1 is recursive"):
        Theory.from_text("f(A) :- inv(A).\ninv(X) :- inv(X).\n")
    with pytest.raises(FoilkitError, match="invented predicate inv/1 is negated"):
        Theory.from_text("f(A) :- p(A), \\+ inv(A).\ninv(X) :- p(X).\n")
