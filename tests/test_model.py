"""ModalModel: segment, classify, predict, print, explain; inputs and their errors."""

from __future__ import annotations

import numpy as np
import pytest

import modal
from foilkit import Atom, Const
from modal import ModalError, ModalModel, NotFittedError


def atom(pred: str, *args: str) -> Atom:
    return Atom(pred, tuple(Const(a) for a in args))


AIR = [atom("ball", "ball"), atom("floor", "floor"), atom("north_of", "ball", "floor")]
TOUCH = [*AIR, atom("intersect", "ball", "floor")]
NAMES = ["ball.y", "ball.v"]


def bouncing(n=600, seed=0):
    """A ball over a floor: v' = v - 0.1 in the air and while it leaves the floor,
    v' = -0.8 v when it hits it (touching and moving down)."""
    rng = np.random.default_rng(seed)
    X = np.column_stack([rng.uniform(0, 1, n), rng.uniform(-1, 1, n)])
    touching = rng.uniform(size=n) < 0.25
    hit = touching & (rng.uniform(size=n) < 0.7)
    X[hit, 1] = -rng.uniform(0.05, 1, int(hit.sum()))
    X[touching & ~hit, 1] = rng.uniform(0.05, 0.3, int((touching & ~hit).sum()))
    y = np.where(hit, -0.8 * X[:, 1], X[:, 1] - 0.1)
    facts = [TOUCH if t else AIR for t in touching]
    return X, y, facts, hit


@pytest.fixture(scope="module")
def toy():
    X, y, facts, hit = bouncing()
    model = ModalModel("ball.v").fit(X, y, facts=facts, feature_names=NAMES)
    return model, (X, y, facts, hit)


def test_two_modes_and_the_rule_that_selects_the_bounce(toy):
    model, (X, y, facts, hit) = toy
    equations = sorted(model.equation(i, tol=1e-12) for i in range(len(model.modes_)))
    assert equations == ["v' = -0.8*v", "v' = v - 0.1"]
    text = str(model)
    bounce = next(i for i in range(2) if model.equation(i, tol=1e-12) == "v' = -0.8*v")
    assert f"mode {bounce}: v' = -0.8*v" in text
    assert "intersect(A,B)" in text and "lda[" in text


def test_predictions_apply_the_classified_mode(toy):
    model, (X, y, facts, hit) = toy
    Xt, yt, ft, _ = bouncing(200, seed=5)
    pred, flags = model.predict(Xt, facts=ft, return_flags=True)
    assert not flags.any() and not model.last_fallback_.any()
    assert modal.error_ratio(yt, pred, Xt[:, 1]) < 0.05
    modes = model.predict_mode(Xt, facts=ft)
    assert set(modes.tolist()) <= {0, 1}


def test_explain_names_the_rule_that_fired(toy):
    model, (X, y, facts, hit) = toy
    row = int(np.flatnonzero(hit)[0])
    text = model.explain(X[row], facts=[facts[row]])
    assert text.startswith("mode ") and "-0.8*v" in text.splitlines()[0]
    assert "clause 1 holds: intersect(A,B)" in text
    air = int(np.flatnonzero(~hit)[0])
    assert "v - 0.1" in model.explain(X[air], facts=[facts[air]]).splitlines()[0]
    with pytest.raises(ModalError, match="one example"):
        model.explain(X[:2], facts=facts[:2])


def test_partial_fit_retrains_only_when_the_modes_change():
    X, y, facts, _ = bouncing(1200)
    model = ModalModel("ball.v", update="retrain", retrain_fraction=1.0)
    model.partial_fit(X[:600], y[:600], facts=facts[:600], feature_names=NAMES)
    first = model.classifier_
    assert first is not None
    model.partial_fit(X[600:700], y[600:700], facts=facts[600:700])
    assert model.classifier_ is first
    model.partial_fit(X[700:], y[700:], facts=facts[700:])
    assert model.classifier_ is not first
    assert model.n_examples_ == 1200


def test_no_mode_yet_falls_back_to_no_change_and_flags_it():
    X, y, facts, _ = bouncing(20)
    model = ModalModel("ball.v").fit(X, y, facts=facts, feature_names=NAMES)
    assert model.modes_ == () and model.classifier_ is None
    pred, flags = model.predict(X, facts=facts, return_flags=True)
    assert flags.all() and np.array_equal(pred, X[:, 1])
    assert "no modes learned" in model.explain(X[0], facts=[facts[0]])


def test_noise_class_wins_where_no_mode_fits():
    X, y, facts, _ = bouncing(600)
    rng = np.random.default_rng(1)
    Xn = np.column_stack([rng.uniform(0, 1, 60), rng.uniform(-1, 1, 60)])
    yn = rng.uniform(-5, 5, 60)
    odd = [[*AIR, atom("wall", "wall"), atom("intersect", "ball", "wall")]] * 60
    model = ModalModel("ball.v").fit(np.vstack([X, Xn]), np.concatenate([y, yn]),
                                     facts=facts + odd, feature_names=NAMES)
    assert "noise: no mode applies" in str(model)
    pred, flags = model.predict(Xn[:5], facts=odd[:5], return_flags=True)
    assert flags.all() and np.array_equal(pred, Xn[:5, 1])
    assert (model.predict_mode(Xn[:5], facts=odd[:5]) == -1).all()


def test_physics_dataset_scenes_and_arrays_agree():
    from spatial import physics

    ds = physics.generate([0], configs=["box-left/ramp-*", "box-left/floor-bounce-*"], steps=60)
    model = ModalModel("ball.vy", min_mode_size=20).fit(ds)
    assert model.layout_ == ds.layout
    assert model.feature_names_[:7] == ["ball.x", "ball.y", "ball.rotation", "ball.sx",
                                        "ball.sy", "ball.vx", "ball.vy"]
    rows = np.arange(0, len(ds), 7)
    from_dataset = model.predict(ds)[rows]
    from_scenes = model.predict([ds.scene(int(i)) for i in rows])
    from_arrays = model.predict(ds.states[rows])
    assert np.array_equal(from_dataset, from_scenes)
    assert np.array_equal(from_dataset, from_arrays)
    pairs = [(ds.scene(i), ds.next_states[i, 6]) for i in range(len(ds))]
    again = ModalModel("ball.vy", min_mode_size=20).fit(pairs)
    assert np.array_equal(again.predict(ds.states[rows]), from_arrays)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"target": "vx"}, "object.property"),
        ({"target": "ball.w"}, "not a column of the state"),
        ({"k": -1}, "k must be"),
        ({"features": "everything"}, "features must be one of"),
        ({"lda_features": ["ball.q"]}, "lda_features: 'ball.q' is not a state column"),
        ({"decision": "vote"}, "decision"),
    ],
)
def test_bad_hyper_parameters(kwargs, message):
    X, y, facts, _ = bouncing(50)
    params = {"target": "ball.v", **kwargs}
    with pytest.raises(ModalError, match=message):
        ModalModel(**params).fit(X, y, facts=facts, feature_names=NAMES)


def test_bad_input_is_a_modal_error(toy):
    model, (X, y, facts, hit) = toy
    with pytest.raises(NotFittedError, match="not fitted"):
        ModalModel("ball.v").predict(X, facts=facts)
    with pytest.raises(ModalError, match="3 columns but the model was fitted on 2"):
        model.predict(np.zeros((1, 3)), facts=[AIR])
    with pytest.raises(ModalError, match="do not mention the modeled object 'ball'"):
        model.predict(X[:1], facts=[[atom("floor", "floor")]])
    with pytest.raises(ModalError, match="column labels"):
        ModalModel("ball.v").fit(X, y, facts=facts)
    with pytest.raises(ModalError, match="y has 5 values but X has 600 rows"):
        ModalModel("ball.v").fit(X, y[:5], facts=facts, feature_names=NAMES)
    with pytest.raises(ModalError, match="facts= .* or layout="):
        model.predict(X[:1])
    with pytest.raises(ModalError, match="2 fact sets but there are 1 rows"):
        model.predict(X[:1], facts=facts[:2])
    with pytest.raises(ModalError, match="numeric"):
        model.predict([["a", "b"]], facts=[AIR])


def test_facts_naming_objects_not_in_the_scene():
    from spatial import physics

    ds = physics.generate([0], configs=["box-left/ramp-slide-down"], steps=50)
    model = ModalModel("ball.vy", min_mode_size=20).fit(ds)
    ghost = [atom("ball", "ball"), atom("intersect", "ball", "ghost")]
    with pytest.raises(ModalError, match="name objects not in the scene: 'ghost'"):
        model.predict(ds.states[:1], facts=[ghost])
    with pytest.raises(ModalError, match="pass neither y nor layout"):
        model.fit(ds, ds.next_states[:, 6])


# -- revising the classifier online ----------------------------------------------------

RISING = [*TOUCH, atom("rising", "ball")]
ON_BOX = [atom("ball", "ball"), atom("box", "box"), atom("on_top", "ball", "box")]


def revisable(n, seed, separating=False, box=False):
    """Touching the floor is a bounce; with `separating`, some touching rows are the
    ball leaving the floor (`rising(ball)`, still flying); with `box`, some bounces
    happen on a box the ball only stands on (no `intersect`)."""
    rng = np.random.default_rng(seed)
    X = np.column_stack([rng.uniform(0, 1, n), rng.uniform(-1, 1, n)])
    touching = rng.uniform(size=n) < 0.3
    hit = touching & (rng.uniform(size=n) < (0.6 if separating else 1.0))
    X[hit, 1] = -rng.uniform(0.05, 1, int(hit.sum()))
    leaving = touching & ~hit
    X[leaving, 1] = rng.uniform(0.05, 0.3, int(leaving.sum()))
    on_box = hit & (rng.uniform(size=n) < (0.4 if box else 0.0))
    y = np.where(hit, -0.8 * X[:, 1], X[:, 1] - 0.1)
    facts = [ON_BOX if b else TOUCH if h else RISING if s else AIR
             for h, s, b in zip(hit, leaving, on_box, strict=True)]
    return X, y, facts


def test_partial_fit_specialises_a_clause_that_now_covers_negatives():
    X, y, facts = revisable(600, 0)
    model = ModalModel("ball.v").partial_fit(X, y, facts=facts, feature_names=NAMES)
    clf = model.classifier_
    assert [str(c) for c in clf.pairs_[0].clauses] == ["mode(A) :- intersect(A,B)."]
    # Fewer new rows than the pair had when it was learned: no fresh theory is tried yet.
    X2, y2, f2 = revisable(400, 1, separating=True)
    model.partial_fit(X2, y2, facts=f2)
    assert model.classifier_ is clf and clf.revised_ == ["specialised"]
    # FOIL puts a type literal first for a head variable only the negation names
    # (ball(A)); after intersect(A,B), which binds A, it is left out.
    assert [str(c) for c in clf.pairs_[0].clauses] == ["mode(A) :- intersect(A,B), \\+ rising(A)."]
    X3, y3, f3 = revisable(150, 2, separating=True)
    model.partial_fit(X3, y3, facts=f3)
    assert clf.revised_ == ["kept"]
    Xt, yt, ft = revisable(300, 3, separating=True)
    assert np.array_equal(model.predict_mode(Xt, facts=ft) == 1, np.abs(yt + 0.8 * Xt[:, 1]) < 1e-9)


def test_partial_fit_adds_a_clause_for_positives_no_clause_covers():
    X, y, facts = revisable(600, 0)
    model = ModalModel("ball.v").partial_fit(X, y, facts=facts, feature_names=NAMES)
    X2, y2, f2 = revisable(500, 1, box=True)
    model.partial_fit(X2, y2, facts=f2)
    rule = model.classifier_.pairs_[0]
    assert model.classifier_.revised_ == ["extended"]
    assert str(rule.clauses[0]) == "mode(A) :- intersect(A,B)."
    assert len(rule.clauses) == 2
    Xt, yt, ft = revisable(300, 3, box=True)
    assert np.array_equal(model.predict_mode(Xt, facts=ft) == 1, np.abs(yt + 0.8 * Xt[:, 1]) < 1e-9)


def test_a_pair_whose_rows_doubled_takes_a_fresh_theory_that_is_shorter():
    # Specialised on the new rows, the rule is intersect(A,B), \+ rising(A); with twice
    # the rows it was learned on, the pair is learned afresh too, and the fresh theory,
    # no longer than the revision, replaces it.
    X, y, facts = revisable(600, 0)
    model = ModalModel("ball.v").partial_fit(X, y, facts=facts, feature_names=NAMES)
    X2, y2, f2 = revisable(600, 1, separating=True)
    model.partial_fit(X2, y2, facts=f2)
    rule = model.classifier_.pairs_[0]
    assert model.classifier_.revised_ == ["relearned"]
    assert rule.stats["fresh_rows"] == 1200
    X3, y3, f3 = revisable(300, 2, separating=True)
    model.partial_fit(X3, y3, facts=f3)
    assert model.classifier_.revised_ == ["kept"]
    assert model.classifier_.pairs_[0].stats["fresh_rows"] == 1200


def test_revising_ends_near_a_batch_fit():
    parts = [revisable(300, s, separating=s > 0, box=s > 1) for s in range(4)]
    online = ModalModel("ball.v")
    for i, (X, y, f) in enumerate(parts):
        online.partial_fit(X, y, facts=f, feature_names=NAMES if i == 0 else None)
    X = np.vstack([p[0] for p in parts])
    y = np.concatenate([p[1] for p in parts])
    f = [fact for p in parts for fact in p[2]]
    batch = ModalModel("ball.v").fit(X, y, facts=f, feature_names=NAMES)
    Xt, yt, ft = revisable(600, 9, separating=True, box=True)
    true = np.abs(yt + 0.8 * Xt[:, 1]) < 1e-9
    for model in (online, batch):
        assert np.mean((model.predict_mode(Xt, facts=ft) == 1) == true) >= 0.99


def test_bad_update_parameter():
    with pytest.raises(ModalError, match="update must be one of"):
        ModalModel("ball.v", update="sometimes").fit(*bouncing(100)[:2], facts=bouncing(100)[2],
                                                      feature_names=NAMES)


def test_a_trajectory_is_one_episode_for_the_segmenter():
    # v' of one row is v of the next while the trajectory goes on; a jump starts
    # a new episode, also across partial_fit calls.
    v = np.array([0.5, 0.4, 0.3, 0.9, 0.8, 0.7])
    y = np.array([0.4, 0.3, 0.2, 0.8, 0.7, 0.6])
    X = np.column_stack([np.zeros(6), v])
    model = ModalModel("ball.v", min_mode_size=2)
    model.fit(X[:2], y[:2], facts=[AIR] * 2, feature_names=NAMES)
    model.partial_fit(X[2:], y[2:], facts=[AIR] * 4)
    assert model._segmenter._groups[:6].tolist() == [0, 0, 0, 1, 1, 1]
