"""modal.revision: clauses conjoined on revision, their redundant binding literals left out."""

from foilkit import Atom, Const, parse_clause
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
