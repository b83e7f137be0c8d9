"""The practitioner's baselines: facts as columns, linear per fact, boosting, tuned classifiers."""

from __future__ import annotations

import numpy as np
import pytest

from foilkit import Atom, Const
from modal.baselines_practical import (
    BoostedChange,
    FactEncoder,
    FactLinearRegression,
    TunedModeClassifier,
)
from modal.errors import ModalError, NotFittedError


def atom(pred: str, *args: str) -> Atom:
    return Atom(pred, tuple(Const(a) for a in args))


TOUCH = [atom("ball", "b"), atom("intersect", "b", "f")]
FREE = [atom("ball", "b")]


def bouncing(n=300, seed=0):
    """vy' = -0.81 vy on contact, vy - 1e-3 otherwise; column 0 is vy, column 1 noise."""
    rng = np.random.default_rng(seed)
    touch = rng.random(n) < 0.3
    X = np.c_[rng.uniform(-0.3, 0.3, n), rng.uniform(-1, 1, n)]
    y = np.where(touch, -0.81 * X[:, 0], X[:, 0] - 1e-3)
    facts = [TOUCH if t else FREE for t in touch]
    return X, y, facts, touch


def test_fact_encoder_gives_one_column_per_seen_fact():
    enc = FactEncoder().fit([TOUCH, FREE])
    assert enc.columns_ == ("ball(b)", "intersect(b,f)")
    F = enc.transform([FREE, TOUCH, [*TOUCH, atom("wall", "w")]])
    assert F.tolist() == [[1.0, 0.0], [1.0, 1.0], [1.0, 1.0]]  # unseen wall(w): no column
    with pytest.raises(NotFittedError):
        FactEncoder().transform([FREE])


def test_linear_on_facts_times_velocity_learns_both_modes():
    X, y, facts, touch = bouncing()
    F = FactEncoder().fit_transform(facts)
    with_facts = FactLinearRegression([0]).fit(X, y, F)
    assert np.abs(with_facts.predict(X, F) - y).max() < 1e-6
    plain = FactLinearRegression([0]).fit(X, y)
    assert np.abs(plain.predict(X) - y).mean() > 1e-2
    with pytest.raises(ModalError, match="fact columns"):
        with_facts.predict(X)
    with pytest.raises(ModalError, match="columns"):
        FactLinearRegression([5]).fit(X, y)


def test_boosting_predicts_the_change_and_checks_its_input():
    X, y, facts, _ = bouncing()
    F = FactEncoder().fit_transform(facts)
    model = BoostedChange(offset_column=0).fit(X, y, F)
    assert np.abs(model.predict(X, F) - y).mean() < np.abs(X[:, 0] - y).mean()
    with pytest.raises(ModalError, match="columns of fit"):
        model.predict(X)
    with pytest.raises(ModalError, match="offset_column"):
        BoostedChange(offset_column=9).fit(X, y)
    with pytest.raises(NotFittedError):
        BoostedChange(0).predict(X)


@pytest.mark.parametrize("kind", ["rbf", "knn"])
def test_tuned_classifiers_learn_the_contact_from_the_facts(kind):
    X, _, facts, touch = bouncing(n=240)
    F = FactEncoder().fit_transform(facts)
    groups = np.arange(len(X)) // 40
    clf = TunedModeClassifier(kind, C_grid=(1.0,), k_grid=(1, 3)).fit(X, touch.astype(int),
                                                                      groups, F)
    assert (clf.predict(X, F) == touch).mean() > 0.95
    assert set(clf.best_params_) == ({"C", "gamma"} if kind == "rbf" else {"n_neighbors"})


def test_tuned_rbf_is_capped_in_rows_and_iterations():
    X, _, facts, touch = bouncing(n=600, seed=3)
    F = FactEncoder().fit_transform(facts)
    groups = np.arange(len(X)) // 60
    clf = TunedModeClassifier("rbf", C_grid=(1.0,), gamma_grid=(1.0,), max_train=200,
                              seed=1).fit(X, touch.astype(int), groups, F)
    svc = clf.estimator_[-1]
    assert svc.shape_fit_[0] == 200 and clf.converged_
    assert (clf.predict(X, F) == touch).mean() > 0.95
    stopped = TunedModeClassifier("rbf", C_grid=(1.0,), gamma_grid=(1.0,), max_train=200,
                                  max_iter=3).fit(X, touch.astype(int), groups, F)
    assert not stopped.converged_ and (stopped.estimator_[-1].n_iter_ == 3).all()


@pytest.mark.parametrize("kind", ["rbf", "knn"])
def test_tuned_classifier_untunable_folds_fit_the_first_grid_point(kind):
    # Two blocks of one mode each: every fold trains on a single mode.
    X, _, facts, _ = bouncing(n=80, seed=5)
    modes = np.repeat([0, 1], 40)
    groups = np.repeat([3, 4], 40)
    clf = TunedModeClassifier(kind, C_grid=(10.0, 1.0), k_grid=(3, 1)).fit(X, modes, groups)
    assert clf.best_params_ is None
    assert clf.estimator_[-1].get_params()["C" if kind == "rbf" else "n_neighbors"] in (10.0, 3)
    assert set(clf.predict(X)) <= {0, 1}


def test_tuned_classifier_bad_input():
    X, _, _, touch = bouncing(n=50)
    with pytest.raises(ModalError, match="kind"):
        TunedModeClassifier("tree").fit(X, touch, np.zeros(50))
    with pytest.raises(ModalError, match="one value per row"):
        TunedModeClassifier().fit(X, touch[:10], np.zeros(50))
    one = TunedModeClassifier().fit(X, np.zeros(50, int), np.zeros(50))
    assert (one.predict(X) == 0).all()
