"""FOIL over background predicates that only Prolog runs: binding tables extended through
external relations, fetched in batches and cached."""

from __future__ import annotations

import pytest

from foilkit import FOIL, Task, Theory
from foilkit.datalog.prolog import PrologWarning
from foilkit.facts.bindings import Lit, Store, extend, extension_counts
from foilkit.facts.joins import Table
from foilkit.language.parser import parse_term
from foilkit.language.terms import ground_value
from tests.prolog_support import require_prolog

BK = "head([H|_],H).\ntail([_|T],T).\nempty([]).\nspin(X) :- repeat, fail.\n"
EXS = """\
pos(f([1,2,3],2)).
pos(f([a,b],b)).
pos(f([4,5,6,7],5)).
pos(f([x,y,z],y)).
neg(f([1,2,3],1)).
neg(f([1,2,3],3)).
neg(f([a,b],a)).
neg(f([4,5,6,7],7)).
neg(f([x,y,z],z)).
"""
BIAS = """\
head_pred(f,2).
body_pred(head,2).
body_pred(tail,2).
body_pred(empty,1).
type(f,(list,element)).
type(head,(list,element)).
type(tail,(list,list)).
type(empty,(list,)).
direction(head,(in,out)).
direction(tail,(in,out)).
"""


def v(text):
    return ground_value(parse_term(text))


@pytest.fixture
def task(tmp_path):
    require_prolog()
    (tmp_path / "bk.pl").write_text(BK)
    (tmp_path / "exs.pl").write_text(EXS)
    (tmp_path / "bias.pl").write_text(BIAS)
    return Task.from_directory(tmp_path)


def test_foil_learns_through_prolog_predicates(task):
    model = FOIL().fit(task)
    assert str(model.theory_) == "f(A,B) :- tail(A,C), head(C,B)."
    assert model.theory_.score(task)["accuracy"] == 1.0


def test_covers_asks_prolog_about_values_never_seen(task):
    theory = Theory.from_text("f(A,B) :- tail(A,C), head(C,B).")
    examples = [(v("[p,q,r]"), "q"), (v("[p,q,r]"), "p"), (v("[9,8]"), 8), (v("[1]"), 1)]
    assert theory.covers(examples, task.background).tolist() == [True, False, True, False]


def test_each_distinct_input_is_asked_once_and_cached(task):
    fb = task.background
    store = Store(fb)
    tail = fb.externals[("tail", 2)]
    rows = store.intern([(v("[1,2]"),), (v("[1,2]"),), (v("[3]"),)])
    table = Table.start(rows)
    assert extension_counts(store, table, Lit("tail", (0, 1))).tolist() == [1, 1, 1]
    assert tail.calls == 2
    out = extend(store, table, Lit("tail", (0, 1)))
    assert [fb.symbols.value(i) for i in out.cols[1]] == [v("[2]"), v("[2]"), v("[]")]
    extend(Store(fb), table, Lit("tail", (0, 1)))
    assert tail.calls == 2
    # Both arguments bound: the declared input is what is sent.
    both = store.intern([(v("[1,2]"), v("[2]")), (v("[1,2]"), v("[1]"))])
    assert extension_counts(store, Table.start(both), Lit("tail", (0, 1))).tolist() == [1, 0]
    assert tail.calls == 2


def test_a_predicate_over_budget_counts_as_false_with_a_warning(task):
    fb = task.background
    fb.externals[("spin", 1)].engine.time_limit = 0.2
    theory = Theory.from_text("f(A,B) :- spin(A), head(A,B).")
    with pytest.warns(PrologWarning, match="spin/1 ran past its time budget"):
        assert theory.covers([(v("[1]"), 1)], fb).tolist() == [False]


LENGTH_BK = """\
tail([_|T],T).
empty([]).
zero(0).
succ(0,1).
succ(1,2).
succ(2,3).
succ(3,4).
"""
LENGTH_EXS = """\
pos(f([1],1)).
pos(f([2,2],2)).
pos(f([3,3,1],3)).
pos(f([],0)).
neg(f([3,3,1],2)).
neg(f([4],0)).
neg(f([4],2)).
"""


def test_foilkit_test_scores_a_recursive_theory_popper_prints(tmp_path, capsys):
    from foilkit.cli import main

    require_prolog()
    (tmp_path / "bk.pl").write_text(LENGTH_BK)
    (tmp_path / "exs.pl").write_text(LENGTH_EXS)
    (tmp_path / "bias.pl").write_text(
        "head_pred(f,2).\nbody_pred(tail,2).\nbody_pred(succ,2).\nbody_pred(zero,1).\n"
        "body_pred(empty,1).\ndirection(tail,(in,out)).\n"
    )
    theory = tmp_path / "popper.pl"
    # Popper's layout: V0.., no space after ':-'; succ/2 is the background's facts,
    # not Prolog's built-in.
    theory.write_text(
        "f(V0,V1):- zero(V1),empty(V0).\nf(V0,V1):- tail(V0,V3),f(V3,V2),succ(V2,V1).\n"
    )
    assert main(["test", str(theory), str(tmp_path)]) == 0
    assert "accuracy 1.000" in capsys.readouterr().out
    # An invented predicate, a constant inside a literal and a fresh `V = c`.
    theory.write_text(
        "f(A,B) :- inv(A), B = 0.\nf(A,B) :- tail(A,C), inv(C), succ(0,B).\ninv(X) :- empty(X).\n"
    )
    assert main(["test", str(theory), str(tmp_path)]) == 0
    assert "tp 2, fp 0, tn 3, fn 2" in capsys.readouterr().out


def test_prolog_predicates_without_types_or_directions_are_called_bound(tmp_path):
    from foilkit.learning.problem import build_problem

    require_prolog()
    (tmp_path / "bk.pl").write_text(
        ":- use_module(library(clpfd)).\n"
        "right(w(X1,Y),w(X2,Y)) :- X1 #< 9, X2 #= X1 + 1.\n"
        "at_right(w(9,_)).\n"
    )
    (tmp_path / "exs.pl").write_text(
        "pos(f(w(8,1),w(9,1))).\npos(f(w(2,5),w(3,5))).\n"
        "neg(f(w(8,1),w(8,1))).\nneg(f(w(2,5),w(9,1))).\nneg(f(w(3,5),w(2,5))).\n"
    )
    bias = "head_pred(f,2).\nbody_pred(right,2).\nbody_pred(at_right,1).\n"
    (tmp_path / "bias.pl").write_text(bias)
    task = Task.from_directory(tmp_path)
    problem = build_problem(task)
    sigs = {s.name: s for s in problem.signatures}
    assert sigs["right"].modes == (("in", "in"),)
    assert len(set(problem.head_types) | set(sigs["right"].types)) == 1
    model = FOIL().fit(task)
    assert str(model.theory_) == "f(A,B) :- right(A,B)."
