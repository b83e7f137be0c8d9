"""Reading bk.pl: Datalog for foilkit's engine, the rest handed whole to SWI-Prolog."""

from __future__ import annotations

import pytest

from foilkit import DatalogError, TaskError
from foilkit.language.parser import parse_term
from foilkit.language.terms import ground_value
from foilkit.learning.task import Task
from tests.prolog_support import require_prolog

BK = """\
:- use_module(library(clpfd)).
parent(ann,bob).
parent(bob,cid).
tail([_|T],T).
head([H|_],H).
empty([]).
even(A) :- 0 is A mod 2.
element([X|_],X) :- !.
element([_|T],X) :- element(T,X).
right(w(X1,Y),w(X2,Y)) :- X1 #< 10, X2 #= X1 + 1.
small(A) :- A >= 3 -> fail ; true.
increment(A,B) :- succ(A,B).
gp(X,Z) :- parent(X,Y), parent(Y,Z).
kid(X) :- parent(_,X), \\+ head([ann],X).
"""
EXS = "pos(f([1,2],2)).\nneg(f([1,2],1)).\n"
BIAS = """\
head_pred(f,2).
body_pred(head,2).
body_pred(tail,2).
body_pred(last,2).
direction(head,(in,out)).
direction(tail,(in,out)).
direction(last,(in,out)).
"""


def make(tmp_path, bk=BK, exs=EXS, bias=BIAS):
    (tmp_path / "bk.pl").write_text(bk)
    (tmp_path / "exs.pl").write_text(exs)
    if bias is not None:
        (tmp_path / "bias.pl").write_text(bias)
    return tmp_path


def v(text):
    return ground_value(parse_term(text))


def test_prolog_predicates_become_external_and_datalog_stays_in_foilkit(tmp_path):
    require_prolog()
    task = Task.from_directory(make(tmp_path))
    fb = task.background
    external = set(fb.externals)
    assert {("tail", 2), ("head", 2), ("even", 1), ("element", 2), ("right", 2),
            ("small", 1), ("increment", 2), ("kid", 1), ("last", 2)} <= external
    # Plain Datalog is evaluated by foilkit; a rule calling a Prolog predicate is not.
    assert ("gp", 2) not in external and ("parent", 2) not in external
    assert [str(a) for a in fb.atoms("gp", 2)] == ["gp(ann,cid)"]
    assert [str(a) for a in fb.atoms("empty", 1)] == ["empty([])"]
    assert task.pos == [(v("[1,2]"), 2)] and task.neg == [(v("[1,2]"), 1)]
    assert fb.externals[("head", 2)].inputs == (0,)
    assert fb.externals[("even", 1)].inputs is None


def test_external_relations_answer_through_prolog(tmp_path):
    require_prolog()
    fb = Task.from_directory(make(tmp_path)).background
    ask = {key: rel for key, rel in fb.externals.items()}
    engine = ask[("tail", 2)].engine
    assert engine.call("element", 2, (0,), [(v("[a,b]"),)]) == [[("a",)]]
    assert engine.call("right", 2, (0,), [(v("w(3,4)"),), (v("w(10,1)"),)]) == [
        [(v("w(4,4)"),)],
        [],
    ]
    assert engine.call("kid", 1, (0,), [("cid",)]) == [[()]]
    assert engine.call("last", 2, (0,), [(v("[1,2,3]"),)]) == [[(3,)]]
    assert engine.call("small", 1, (0,), [(1,), (5,)]) == [[()], []]


def test_without_prolog_the_error_names_the_construct_and_line(tmp_path, monkeypatch):
    monkeypatch.setenv("FOILKIT_SWIPL", "")
    with pytest.raises(TaskError, match=r"bk.pl:4: tail/2 is Prolog .*SWI-Prolog"):
        Task.from_directory(make(tmp_path))
    bk = "parent(ann,bob).\neven(A) :- 0 is A mod 2.\n"
    with pytest.raises(TaskError, match=r"bk.pl:2: even/1 is Prolog .*'is'.*apt-get"):
        Task.from_directory(make(tmp_path, bk=bk, bias=None, exs="pos(f(ann)).\n"))


def test_an_unsafe_rule_needs_prolog_and_says_so_without_it(tmp_path, monkeypatch):
    monkeypatch.setenv("FOILKIT_SWIPL", "")
    with pytest.raises(DatalogError, match=r"geq.*would need SWI-Prolog"):
        Task.from_directory(
            make(tmp_path, bk="geq(A,B) :- A >= B.\n", bias=None, exs="pos(f(1)).\n")
        )


def test_a_pure_datalog_background_never_starts_prolog(tmp_path, monkeypatch):
    monkeypatch.setenv("FOILKIT_SWIPL", "")
    task = Task.from_directory(
        make(tmp_path, bk=":- dynamic p/1.\nparent(ann,bob).\nlen([a],1).\n", bias=None,
             exs="pos(parent(ann,bob)).\n")
    )
    assert not task.background.externals
    assert any("ignored 1 directive" in w for w in task.warnings)


def test_what_prolog_refuses_to_load_is_a_warning(tmp_path):
    require_prolog()
    bk = "tail([_|T],T).\nbroken(X) :- X is 1 + .\n"
    task = Task.from_directory(make(tmp_path, bk=bk))
    assert any("SWI-Prolog" in w and "Syntax error" in w for w in task.warnings)


def test_a_bad_head_is_a_parse_error_at_its_line(tmp_path):
    from foilkit import ParseError

    with pytest.raises(ParseError, match=r"bk.pl:3:"):
        Task.from_directory(make(tmp_path, bk="p(a).\nq(X) :- X is 1.\n3(x) :- !.\n"))
