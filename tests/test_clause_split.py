"""Splitting a contact clause by direction so that its LDA can separate bounce from separation."""

from __future__ import annotations

import numpy as np

from foilkit import Atom, Const, parse_clause
from modal.classifier import FactPatterns, ModeClassifier, clause_coverage
from modal.clause_split import candidates, split_clauses
from modal.pair_rule import waterfall


def atom(pred: str, *args: str) -> Atom:
    return Atom(pred, tuple(Const(a) for a in args))


# A ball between a wall on its left (l) and one on its right (r), as in the room:
# the directional facts hold throughout, intersect only in contact.
BASE = [atom("ball", "b"), atom("wall", "l"), atom("wall", "r"), atom("east_of", "b", "l"),
        atom("west_of", "b", "r")]
LEFT = [*BASE, atom("intersect", "b", "l")]
RIGHT = [*BASE, atom("intersect", "b", "r")]


def two_walls(n=40, free=120, seed=0, away=None):
    """Mode 1 (bounce) when touching a wall and moving toward it; mode 0 otherwise.

    Touching the right wall, the ball bounces when vx > 0 and separates when vx < 0;
    on the left wall the other way round: no single linear test of vx tells them apart.
    `away` separating steps a wall (n, as many as the bounces, by default).
    """
    rng = np.random.default_rng(seed)
    m = n if away is None else away
    speed = rng.uniform(0.05, 0.3, size=2 * (n + m))
    vx = np.concatenate([speed[:n], -speed[n:n + m], -speed[n + m:2 * n + m],
                         speed[2 * n + m:]])
    facts = [RIGHT] * (n + m) + [LEFT] * (n + m) + [BASE] * free
    modes = np.array([1] * n + [0] * m + [1] * n + [0] * m + [0] * free)
    vx = np.concatenate([vx, rng.uniform(-0.3, 0.3, free)])
    X = np.c_[vx, rng.uniform(-0.2, 0.2, len(vx))]
    return X, facts, modes


def test_candidates_add_each_direction_and_its_negation():
    clause = parse_clause("mode(A) :- intersect(A,B), wall(B).")
    pairs = candidates(clause)
    assert len(pairs) == 4
    texts = {str(a) for a, _ in pairs} | {str(b) for _, b in pairs}
    assert "mode(A) :- intersect(A,B), wall(B), west_of(A,B)." in texts
    assert "mode(A) :- intersect(A,B), wall(B), \\+ west_of(A,B)." in texts
    assert candidates(parse_clause("mode(A) :- ball(A).")) == []


def test_split_keeps_clauses_that_make_no_errors():
    calls = []

    def errors(clauses, covered):
        calls.append(len(clauses))
        return 0, 0

    clause = parse_clause("mode(A) :- intersect(A,B).")
    out = split_clauses([clause], lambda cs: np.ones((3, len(cs)), dtype=bool), errors)
    assert out == (clause,) and calls == [1]


def test_a_clause_mixing_both_walls_is_split_by_side():
    X, facts, modes = two_walls()
    Xt, facts_t, modes_t = two_walls(seed=1)
    # The contact clause is 50% right on its own: FOIL must keep such clauses.
    keep = {"max_fp_rate": 0.8, "min_accuracy": 0.2}
    split = ModeClassifier(**keep).fit(X, facts, modes, "b")
    plain = ModeClassifier(split=False, **keep).fit(X, facts, modes, "b")
    # The nearest-point LDA memorises its training rows; on new rows it guesses.
    assert int((plain.predict(Xt, facts_t) != modes_t).sum()) > 10
    assert (split.predict(Xt, facts_t) == modes_t).all()
    (rule,) = split.pairs_
    text = " ".join(map(str, rule.clauses))
    assert "west_of(A,B)" in text or "east_of(A,B)" in text
    assert all(lda is not None for lda in rule.ldas)
    # New steps: toward the right wall is a bounce, away from it is not.
    new = split.predict(np.array([[0.2, 0.0], [-0.2, 0.0], [-0.2, 0.0]]), [RIGHT, RIGHT, LEFT])
    assert new.tolist() == [1, 0, 1]


def test_clauses_that_accept_the_same_separating_steps_are_each_split():
    # Two contact clauses cover the same rows (the corner clauses of the room's vx
    # model: a wall and the floor at once). Splitting either alone leaves the other
    # accepting the separating steps, so the rule's errors do not fall; each clause's
    # own errors on the rows it covers do.
    # Fewer separating steps than bounces: accepting all a clause covers errs least.
    X, facts, modes = two_walls(away=10)
    touch = [[*f, *(Atom("touch", a.args) for a in f if a.pred == "intersect")] for f in facts]
    patterns = FactPatterns(touch)
    clauses = [parse_clause("mode(A) :- intersect(A,B)."), parse_clause("mode(A) :- touch(A,B).")]
    clf = ModeClassifier(max_fp_rate=0.8, min_accuracy=0.2)
    clf.focus_ = "b"
    rows = np.arange(len(modes))
    rule = clf.complete_rule(1, 0, clauses, X, patterns, rows, modes == 1)
    assert len(rule.clauses) == 4
    Xt, facts_t, modes_t = two_walls(seed=1, away=10)
    new = FactPatterns(facts_t)
    cover = clause_coverage(rule.clauses, new, "b")[new.row]
    accepted, _ = waterfall(rule, cover, Xt, clf.cascade)
    assert (accepted == (modes_t == 1)).all()
