"""The one-against-one mode classifier: FOIL clauses, LDAs, the waterfall, votes, files."""

from __future__ import annotations

import numpy as np
import pytest

from foilkit import Atom, Const, Task, parse_clause
from modal.classifier import FactPatterns, ModeClassifier, PairRule
from modal.errors import ModalError, NotFittedError
from modal.lda import FisherLDA
from modal.revision import rule_bits


def atom(pred: str, *args: str) -> Atom:
    return Atom(pred, tuple(Const(a) for a in args))


BASE = [atom("ball", "b"), atom("floor", "f"), atom("wall", "w")]
FREE = BASE
ON_FLOOR = [*BASE, atom("intersect", "b", "f")]
ON_WALL = [*BASE, atom("intersect", "b", "w")]


def world(n_free=60, n_floor=50, n_wall=45, separating=0, seed=0):
    """Rows of (state, facts, mode): 0 free, 1 floor contact, 2 wall contact.

    `separating` floor-contact rows moving up (state column 1 > 0) are mode 0:
    the facts are those of a bounce, only the velocity tells them apart.
    """
    rng = np.random.default_rng(seed)
    facts = [FREE] * n_free + [ON_FLOOR] * n_floor + [ON_WALL] * n_wall + [ON_FLOOR] * separating
    modes = np.array([0] * n_free + [1] * n_floor + [2] * n_wall + [0] * separating)
    X = rng.uniform(-1, 1, size=(len(modes), 3))
    X[n_free:n_free + n_floor, 1] = -rng.uniform(0.1, 1, n_floor)
    if separating:
        X[-separating:, 1] = rng.uniform(0.1, 1, separating)
    return X, facts, modes


def test_clauses_name_the_contact_and_predict_the_modes():
    X, facts, modes = world()
    clf = ModeClassifier().fit(X, facts, modes, focus="b")
    assert clf.classes_.tolist() == [0, 1, 2]
    assert [(r.positive, r.negative) for r in clf.pairs_] == [(1, 0), (2, 0), (2, 1)]
    text = "\n".join(r.describe() for r in clf.pairs_)
    assert "floor(B)" in text or "intersect(A,B)" in text
    assert "wall(B)" in text
    assert (clf.predict(X, facts) == modes).all()
    new = clf.predict(np.zeros((3, 3)), [ON_WALL, FREE, ON_FLOOR])
    assert new.tolist() == [2, 0, 1]


def test_lda_separates_bounce_from_separating_step():
    X, facts, modes = world(n_free=100, n_wall=0, separating=20)
    clf = ModeClassifier(max_fp_rate=None).fit(X, facts, modes, "b")
    (rule,) = clf.pairs_
    assert (rule.positive, rule.negative) == (1, 0)
    assert len(rule.clauses) == 1 and rule.ldas[0] is not None
    assert rule.stats["clauses"][0] == {"tp": 50, "fp": 20}
    assert (clf.predict(X, facts) == modes).all()
    without = ModeClassifier(max_fp_rate=None, lda_fp_rate=1.0)
    without.fit(X, facts, modes, "b")
    assert without.pairs_[0].ldas == (None,)
    assert (without.predict(X, facts) != modes).sum() == 20


def test_the_final_lda_catches_what_no_clause_describes():
    rng = np.random.default_rng(3)
    X = rng.uniform(-1, 1, size=(120, 2))
    modes = (X[:, 0] > 0.3).astype(np.int64)
    facts = [FREE] * 120
    clf = ModeClassifier(decision="best").fit(X, facts, modes, "b")
    (rule,) = clf.pairs_
    assert rule.clauses == () and rule.fn_lda is not None
    assert (clf.predict(X, facts) == modes).mean() > 0.95
    assert "lda[" in rule.describe()


def _rule(pos, neg, clauses, ldas=None, fn=None):
    clauses = tuple(parse_clause(c) for c in clauses)
    return PairRule(pos, neg, clauses, tuple(ldas or [None] * len(clauses)), fn)


def _handmade(rules, classes, cascade="next"):
    clf = ModeClassifier(cascade=cascade)
    clf.classes_ = np.array(classes)
    clf.pairs_ = rules
    clf.focus_ = "b"
    clf.n_features_in_ = 1
    clf.feature_names_ = ("v",)
    return clf


def test_votes_tie_to_the_lower_mode():
    # a beats b, b beats c, c beats a: one vote each.
    rules = [
        _rule(0, 1, ["mode(A) :- ball(A)."]),
        _rule(1, 2, ["mode(A) :- ball(A)."]),
        _rule(2, 0, ["mode(A) :- ball(A)."]),
    ]
    clf = _handmade(rules, [0, 1, 2])
    out = clf.decide(np.zeros((1, 1)), [FREE])
    assert out["votes"].tolist() == [[1, 1, 1]]
    assert out["modes"].tolist() == [0]


def test_cascade_next_hands_a_rejected_clause_on_and_first_stops_there():
    no = FisherLDA(decision="midpoint").fit([[0.0], [0.1], [1.0], [1.1]], [1, 1, 0, 0])
    rules = [_rule(1, 0, ["mode(A) :- ball(A).", "mode(A) :- intersect(A,B)."], [no, None])]
    x = np.array([[1.0]])
    assert _handmade(rules, [0, 1], "next").predict(x, [ON_FLOOR]).tolist() == [1]
    assert _handmade(rules, [0, 1], "first").predict(x, [ON_FLOOR]).tolist() == [0]
    details = _handmade(rules, [0, 1], "next").decide(x, [ON_FLOOR])
    assert details["rungs"].tolist() == [[1]]


def test_background_matches_task_from_interpretations():
    facts = [ON_FLOOR, FREE, ON_WALL, ON_FLOOR]
    patterns = FactPatterns(facts)
    assert len(patterns.patterns) == 3 and patterns.row.tolist() == [0, 1, 2, 0]
    mine = patterns.background(patterns.row)
    theirs = Task.from_interpretations("mode", 1, [(f, ("b",), True) for f in facts]).background
    for key in theirs.predicates():
        got = {tuple(mine.symbols.values(r)) for r in mine.relation(*key).tolist()}
        want = {tuple(theirs.symbols.values(r)) for r in theirs.relation(*key).tolist()}
        assert got == want, key


def test_saved_classifier_predicts_the_same():
    X, facts, modes = world(separating=20)
    clf = ModeClassifier(max_fp_rate=None).fit(X, facts, modes, "b")
    again = ModeClassifier.from_dict(clf.to_dict())
    assert np.array_equal(again.predict(X, facts), clf.predict(X, facts))
    assert [r.describe() for r in again.pairs_] == [r.describe() for r in clf.pairs_]


def test_one_mode_needs_no_pairs():
    X, facts, _ = world(n_floor=0, n_wall=0)
    clf = ModeClassifier().fit(X, facts, np.full(len(X), 3), "b")
    assert clf.pairs_ == [] and clf.predict(X[:2], facts[:2]).tolist() == [3, 3]


def test_noise_rows_take_no_part():
    X, facts, modes = world()
    modes = modes.copy()
    modes[:5] = -1
    clf = ModeClassifier().fit(X, facts, modes, "b")
    assert clf.classes_.tolist() == [0, 1, 2]


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda c, X, f, m: c.fit(X, f[:-1], m, "b"), "fact sets but X has"),
        (lambda c, X, f, m: c.fit(X, f, m[:-1], "b"), "modes must be"),
        (lambda c, X, f, m: c.fit(X, [*f[:-1], [42]], m, "b"), "is not a foilkit Atom"),
        (lambda c, X, f, m: c.fit(X, [*f[:-1], "ball(b)"], m, "b"), "iterable of foilkit Atoms"),
        (lambda c, X, f, m: c.fit(X, f, np.full(len(m), -1), "b"), "no example has a mode"),
        (lambda c, X, f, m: c.fit(X, f, m, ""), "focus"),
        (lambda c, X, f, m: ModeClassifier(decision="vote").fit(X, f, m, "b"), "decision"),
        (lambda c, X, f, m: ModeClassifier(cascade="all").fit(X, f, m, "b"), "cascade"),
        (lambda c, X, f, m: ModeClassifier(lda_fp_rate=2).fit(X, f, m, "b"), "lda_fp_rate"),
    ],
)
def test_bad_input_is_a_modal_error(call, message):
    X, facts, modes = world()
    with pytest.raises(ModalError, match=message):
        call(ModeClassifier(), X, facts, modes)


def test_predict_checks_fitting_and_state_length():
    with pytest.raises(NotFittedError, match="not fitted"):
        ModeClassifier().predict(np.zeros((1, 3)), [FREE])
    X, facts, modes = world()
    clf = ModeClassifier().fit(X, facts, modes, "b")
    with pytest.raises(ModalError, match="columns but the model was fitted on 3"):
        clf.predict(np.zeros((1, 4)), [FREE])
    with pytest.raises(ModalError, match="1 fact sets but X has 2 rows"):
        clf.predict(np.zeros((2, 3)), [FREE])


def test_damaged_saved_classifier_is_a_modal_error():
    X, facts, modes = world()
    data = ModeClassifier().fit(X, facts, modes, "b").to_dict()
    data["pairs"][0]["clauses"] = ["mode(A) :- intersect(A,"]
    with pytest.raises(ModalError, match="not a saved mode classifier"):
        ModeClassifier.from_dict(data)
    data = ModeClassifier().fit(X, facts, modes, "b").to_dict()
    del data["pairs"][0]["ldas"]
    with pytest.raises(ModalError, match="ldas"):
        ModeClassifier.from_dict(data)


def test_the_pair_clauses_never_call_the_mode_of_another_object(monkeypatch):
    """FOIL learns each pair without recursion: `mode(B)` would ask for the mode of an
    object no example gives one (a literal it once took on the room's bounces)."""
    import foilkit

    seen = []
    real = foilkit.FOIL

    def recording(**options):
        seen.append(options)
        return real(**options)

    monkeypatch.setattr(foilkit, "FOIL", recording)
    X, facts, modes = world()
    ModeClassifier().fit(X, facts, modes, focus="b")
    assert seen and all(o["recursion"] is False for o in seen)
    seen.clear()
    ModeClassifier(foil={"recursion": True}).fit(X, facts, modes, focus="b")
    assert seen and all(o["recursion"] is True for o in seen)


def test_clause_coverage_kept_on_the_patterns_follows_their_extension():
    from modal.fact_patterns import clause_coverage

    floor = parse_clause("mode(A) :- intersect(A,B), floor(B).")
    wall = parse_clause("mode(A) :- intersect(A,B), wall(B).")
    patterns = FactPatterns([FREE, ON_FLOOR])
    first = clause_coverage([floor], patterns, "b")
    assert first[:, 0].tolist() == [False, True]
    patterns.extend([ON_WALL, ON_FLOOR, FREE])
    # floor's column was kept for the first two patterns: only ON_WALL is new to it.
    assert len(patterns.covered[floor, "b"]) == 2
    again = clause_coverage([wall, floor], patterns, "b")
    fresh = clause_coverage([wall, floor], FactPatterns([FREE, ON_FLOOR, ON_WALL]), "b")
    assert np.array_equal(again, fresh)
    assert again.tolist() == [[False, False], [False, True], [True, False]]


def test_one_false_positive_is_enough_for_a_clause_lda():
    # A rare contact: 50 bounces and a single separating step under the same facts
    # (the ceiling's clause on development seeds 20-22). Without an LDA the clause
    # calls every separating step to come a bounce.
    X, facts, modes = world(n_free=100, n_wall=0, separating=1)
    clf = ModeClassifier(max_fp_rate=None, lda_fp_rate=0.0, decision="best").fit(
        X, facts, modes, "b")
    (rule,) = clf.pairs_
    assert rule.stats["clauses"][0] == {"tp": 50, "fp": 1}
    assert rule.ldas[0] is not None
    moving_up = np.array([[0.0, 0.5, 0.0], [0.3, 0.2, -0.4]])
    assert clf.predict(moving_up, [ON_FLOOR, ON_FLOOR]).tolist() == [0, 0]


def test_a_nearest_point_rule_is_judged_by_its_threshold_twin():
    # Separating steps whose velocities overlap the bounces': the nearest-point LDA
    # recalls every training row, so its errors there are none whatever the rule; the
    # revision's fresh-theory check compares encoding lengths, which then could not
    # tell a worse rule from a better one.
    X, facts, modes = world(n_free=100, n_wall=0, separating=20)
    X[-20:, 1] = -np.random.default_rng(1).uniform(0.1, 1, 20)
    kw = {"max_fp_rate": None, "lda_fp_rate": 0.0}
    nearest = ModeClassifier(decision="nearest", **kw).fit(X, facts, modes, "b")
    best = ModeClassifier(decision="best", **kw).fit(X, facts, modes, "b")
    assert nearest.pairs_[0].ldas[0].decision == "nearest"
    assert nearest.pairs_[0].stats["bits"] == best.pairs_[0].stats["bits"]
    errorless = rule_bits(nearest.pairs_[0], modes[modes >= 0] == 1, modes[modes >= 0] == 1)
    assert nearest.pairs_[0].stats["bits"] > errorless
