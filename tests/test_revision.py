"""modal.revision: clauses conjoined on revision, their redundant binding literals left out;
clauses left without positives, too inaccurate for FOIL, or adding no positive dropped."""

import dataclasses

import numpy as np

from foilkit import Atom, Const, parse_clause
from modal.classifier import ModeClassifier
from modal.fact_patterns import FactPatterns
from modal.revision import conjoin, specialise


def atom(pred, *args):
    return Atom(pred, tuple(Const(a) for a in args))


TOUCH = [atom("ball", "b"), atom("floor", "f"), atom("intersect", "b", "f")]
RISING = [*TOUCH, atom("rising", "b")]
SMALL = [*TOUCH, atom("small", "b")]
AIR = [atom("ball", "b"), atom("floor", "f")]
PATTERNS = FactPatterns([TOUCH, RISING, SMALL, AIR])


def test_conjoin_renames_the_extra_body_apart():
    clause = parse_clause("mode(A) :- intersect(A,B).")
    extra = parse_clause("mode(A) :- on_top(A,B), \\+ rising(B).")
    assert str(conjoin(clause, extra)) == \
        "mode(A) :- intersect(A,B), on_top(A,C), \\+ rising(C)."


def test_specialise_leaves_out_a_binding_literal_the_clause_makes_redundant():
    clause = parse_clause("mode(A) :- intersect(A,B).")
    extra = parse_clause("mode(A) :- ball(A), \\+ rising(A).")
    assert str(specialise(clause, extra, PATTERNS, "b")) == \
        "mode(A) :- intersect(A,B), \\+ rising(A)."


def test_specialise_keeps_a_first_literal_that_changes_what_the_clause_covers():
    # small(A) has the shape of a binding literal, but FOIL chose it: it holds on one
    # pattern only, so leaving it out would change the clause.
    clause = parse_clause("mode(A) :- intersect(A,B).")
    extra = parse_clause("mode(A) :- small(A), \\+ rising(A).")
    assert str(specialise(clause, extra, PATTERNS, "b")) == \
        "mode(A) :- intersect(A,B), small(A), \\+ rising(A)."


def test_specialise_keeps_a_binding_literal_the_clause_does_not_make_redundant():
    # The kept body names A only in a negation, so it does not bind A.
    clause = parse_clause("mode(A) :- \\+ rising(A).")
    extra = parse_clause("mode(A) :- ball(A), \\+ intersect(A,_).")
    assert str(specialise(clause, extra, PATTERNS, "b")) == \
        "mode(A) :- \\+ rising(A), ball(A), \\+ intersect(A,_)."


def test_conjoin_keeps_anonymous_variables_apart():
    clause = parse_clause("mode(A) :- intersect(A,B).")
    extra = parse_clause("mode(A) :- \\+ between(A,_,_).")
    assert str(conjoin(clause, extra)) == "mode(A) :- intersect(A,B), \\+ between(A,_,_)."


def test_a_clause_left_without_positives_is_dropped_not_grown():
    # Relabelled by the segmenter, the rows the clause covered are all negatives now and
    # the positives stand on a box: FOIL cannot grow the clause on rows without a
    # positive (a TaskError: ball.vx with the Dynamics defaults on the development seeds
    # 0-2 in presentation order 2), and
    # the covering loop adds a clause for the new positives instead.
    box = [atom("ball", "b"), atom("box", "x"), atom("on_top", "b", "x")]
    facts = [TOUCH] * 6 + [AIR] * 12
    X = np.arange(18.0).reshape(-1, 1)
    clf = ModeClassifier().fit(X, facts, np.array([1] * 6 + [0] * 12), focus="b")
    assert [str(c) for c in clf.pairs_[0].clauses] == ["mode(A) :- intersect(A,B)."]
    facts2 = [*facts, *[box] * 6]
    X2 = np.arange(24.0).reshape(-1, 1)
    modes2 = np.array([0] * 18 + [1] * 6)
    clf.revise(X2, facts2, modes2, {(1, 0): clf.pairs_[0]})
    assert clf.revised_ == ["dropped+extended"]
    assert [str(c) for c in clf.pairs_[0].clauses] == ["mode(A) :- on_top(A,B)."]
    assert np.array_equal(clf.predict(X2, facts2), modes2)


def test_a_clause_foil_can_no_longer_accept_is_dropped_as_the_batch_fit_leaves_it_out():
    # New negatives share the positives' facts: FOIL finds no literal to specialise the
    # clause with, and at 6 positives to 12 negatives it is under min_accuracy (0.5), so
    # the batch fit has no clause; kept, its LDA would decide on a few positives.
    facts = [TOUCH] * 6 + [AIR] * 30
    modes = np.array([1] * 6 + [0] * 30)
    clf = ModeClassifier().fit(np.arange(36.0).reshape(-1, 1), facts, modes, focus="b")
    assert [str(c) for c in clf.pairs_[0].clauses] == ["mode(A) :- intersect(A,B)."]
    facts2, modes2 = [*facts, *[TOUCH] * 12], np.concatenate([modes, [0] * 12])
    X2 = np.arange(48.0).reshape(-1, 1)
    clf.revise(X2, facts2, modes2, {(1, 0): clf.pairs_[0]})
    batch = ModeClassifier().fit(X2, facts2, modes2, focus="b")
    assert clf.revised_ == ["dropped"]
    assert clf.pairs_[0].clauses == batch.pairs_[0].clauses == ()
    assert clf.pairs_[0].describe() == batch.pairs_[0].describe()


def test_a_repeated_clause_is_dropped():
    facts = [TOUCH] * 6 + [AIR] * 12
    modes = np.array([1] * 6 + [0] * 12)
    X = np.arange(18.0).reshape(-1, 1)
    clf = ModeClassifier().fit(X, facts, modes, focus="b")
    rule = clf.pairs_[0]
    twice = dataclasses.replace(rule, clauses=rule.clauses * 2, ldas=rule.ldas * 2)
    clf.revise(X, facts, modes, {(1, 0): twice})
    assert clf.revised_ == ["dropped"]
    assert clf.pairs_[0].clauses == rule.clauses
