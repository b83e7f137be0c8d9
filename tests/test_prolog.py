"""The SWI-Prolog bridge: batches, values both ways, and the budget of every call."""

from __future__ import annotations

import time

import pytest

import foilkit.datalog.prolog as bridge
from foilkit.datalog.prolog import Prolog, PrologError, PrologWarning, value_text
from foilkit.language.parser import parse_term
from foilkit.language.terms import Compound, Const, ListTerm, ground_value
from tests.prolog_support import require_prolog

BK = """
tail([_|T],T).
head([H|_],H).
w(X, w(X,[a,'B c',1.5])).
loop(X) :- loop(X).
nat(0).
nat(N) :- nat(M), N is M+1.
bad(X) :- X is foo+1.
stubborn :- catch(sleep(30), _, stubborn).
"""


@pytest.fixture(scope="module")
def engine():
    require_prolog()
    with Prolog(time_limit=0.5, max_answers=50) as p:
        p.load_text(BK)
        yield p


def v(text: str):
    return ground_value(parse_term(text))


def test_a_batch_of_bound_inputs_gets_one_answer_list_each(engine):
    assert engine.call("succ", 2, (0,), [(1,), (41,)]) == [[(2,)], [(42,)]]
    assert engine.call("succ", 2, (1,), [(1,), (0,)]) == [[(0,)], []]
    rows = [(v("[1,2,3]"),), (v("[]"),), (v("[x]"),)]
    assert engine.call("tail", 2, (0,), rows) == [[(v("[2,3]"),)], [], [(v("[]"),)]]


def test_values_come_back_as_the_terms_foilkit_reads(engine):
    (answers,) = engine.call("w", 2, (0,), [("k",)])
    assert answers == [(v("w(k,[a,'B c',1.5])"),)]
    value = answers[0][0]
    assert isinstance(value, Compound) and parse_term(str(value)) == value
    assert engine.call("w", 2, (0, 1), [("k", value), ("j", value)]) == [[()], []]


def test_value_text_is_prolog_that_reads_back():
    for value in ["ann", "B c", "it's", 3, -2.5, v("[1,[a],f(b)]"), v("[a|b]"), v("p(q)")]:
        text = value_text(value)
        term = parse_term(text)
        assert ground_value(term) == value, text


def test_partial_lists_come_back_with_their_tail(engine):
    engine.load_text("half(X, [X|rest]).\n")
    assert engine.call("half", 2, (0,), [(1,)]) == [[(ListTerm((Const(1),), Const("rest")),)]]


def test_a_call_over_its_time_budget_fails_with_a_warning(engine):
    with pytest.warns(PrologWarning, match=r"loop/1 ran past its time budget of 0.5 s"):
        assert engine.call("loop", 1, (0,), [(1,), (2,)]) == [[], []]
    assert engine.overruns[("loop/1", "time")] == 2
    assert engine.call("succ", 2, (0,), [(7,)]) == [[(8,)]]


def test_too_many_answers_an_error_or_an_unbound_output_fail_with_warnings(engine):
    with pytest.warns(PrologWarning, match=r"nat/1 had more than 50 answers"):
        assert engine.call("nat", 1, (), [()]) == [[]]
    with pytest.warns(PrologWarning, match=r"bad/1 raised an error \(.*not a function"):
        assert engine.call("bad", 1, (), [()]) == [[]]
    with pytest.warns(PrologWarning, match=r"tail/2 left an output argument unbound"):
        assert engine.call("tail", 2, (1,), [(1,)]) == [[]]


def test_a_call_that_ignores_its_time_limit_is_killed_not_waited_for(monkeypatch):
    require_prolog()
    monkeypatch.setattr(bridge, "_SLACK", 1.0)
    with Prolog(time_limit=0.2) as p:
        p.load_text(BK)
        start = time.monotonic()
        with pytest.warns(PrologWarning, match="stubborn/0 ran past"):
            assert p.call("stubborn", 0, (), [()]) == [[]]
        assert time.monotonic() - start < 10
        # The restarted child has the background again.
        assert p.call("tail", 2, (0,), [(v("[1]"),)]) == [[(v("[]"),)]]


def test_load_reports_what_prolog_refused_and_keeps_the_rest(engine):
    messages = engine.load_text("foo(X) :- X is 1 + .\nbar(1).\n", name="extra.pl")
    assert any("extra.pl:1" in m and "Syntax error" in m for m in messages)
    assert engine.call("bar", 1, (), [()]) == [[(1,)]]
    assert engine.defined([("bar", 1), ("last", 2), ("no_such", 3)]) == [True, True, False]


def test_missing_swipl_is_a_clear_error(monkeypatch):
    monkeypatch.setenv("FOILKIT_SWIPL", "")
    assert not bridge.prolog_available()
    with pytest.raises(PrologError, match="apt-get install swi-prolog-nox"):
        Prolog()


def test_bad_inputs_positions_are_refused(engine):
    with pytest.raises(ValueError, match="increasing positions"):
        engine.call("succ", 2, (1, 0), [(1, 2)])
