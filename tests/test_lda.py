import json

import numpy as np
import pytest

from modal.errors import ModalError, NotFittedError
from modal.lda import DECISIONS, FisherLDA


def gaussian_classes(rng, n=400, d=5, shift=4.0):
    cov = np.diag(np.linspace(0.5, 2.0, d))
    X0 = rng.multivariate_normal(np.zeros(d), cov, n)
    X1 = rng.multivariate_normal(np.r_[shift, np.zeros(d - 1)], cov, n)
    return np.vstack([X0, X1]), np.r_[np.zeros(n, bool), np.ones(n, bool)]


@pytest.mark.parametrize("decision", DECISIONS)
def test_separates_two_gaussian_classes(decision):
    rng = np.random.default_rng(1)
    X, y = gaussian_classes(rng)
    Xt, yt = gaussian_classes(rng)
    lda = FisherLDA(decision=decision).fit(X, y)
    # Bayes accuracy here is Phi(4 / sqrt(0.5) / 2) ~ 0.998; the nearest-point
    # rule is noisier than a threshold but still well above chance.
    assert np.mean(lda.predict(Xt) == yt) > (0.97 if decision == "nearest" else 0.99)


def test_direction_is_fisher_direction():
    rng = np.random.default_rng(2)
    X, y = gaussian_classes(rng, n=3000, d=3)
    lda = FisherLDA().fit(X, y)
    # Shared covariance diag(0.5, 1.25, 2) and a mean shift along x only:
    # Fisher's direction is along x.
    w = lda.coef_ / np.linalg.norm(lda.coef_)
    assert abs(w[0]) > 0.999
    assert w[0] > 0  # oriented towards the True class
    assert lda.means_[1] > lda.means_[0]


def test_constant_columns_are_dropped():
    rng = np.random.default_rng(3)
    X, y = gaussian_classes(rng, n=50, d=3)
    X = np.c_[np.full(len(X), 7.0), X, np.zeros(len(X))]
    lda = FisherLDA().fit(X, y)
    assert lda.columns_.tolist() == [1, 2, 3]
    assert lda.coef_[0] == 0 and lda.coef_[4] == 0
    # A constant column that differs at prediction time cannot move the projection.
    Xq = X.copy()
    Xq[:, 0] = -100.0
    assert np.array_equal(lda.decision_function(Xq), lda.decision_function(X))


@pytest.mark.parametrize("decision", DECISIONS)
def test_all_constant_columns_predict_false(decision):
    lda = FisherLDA(decision).fit(np.ones((4, 2)), [0, 0, 1, 1])
    assert lda.columns_.size == 0
    assert not lda.predict(np.array([[1.0, 1.0], [5.0, -5.0]])).any()


def test_column_separating_but_constant_within_classes():
    # The within-class scatter is singular along the only useful column; the
    # ridge keeps the system solvable and the direction uses that column.
    X = np.array([[0.0, 1.0], [0.0, 2.0], [0.0, 3.0], [1.0, 1.5], [1.0, 2.5], [1.0, 3.5]])
    y = np.array([0, 0, 0, 1, 1, 1], bool)
    for ridge in (1e-10, 0.0):
        lda = FisherLDA(ridge=ridge).fit(X, y)
        assert lda.predict([[0.0, 9.0], [1.0, -4.0]]).tolist() == [False, True]


def test_nearest_rule_is_one_nearest_neighbour_on_the_projection():
    rng = np.random.default_rng(4)
    X, y = gaussian_classes(rng, n=60, d=4, shift=1.0)
    lda = FisherLDA("nearest").fit(X, y)
    Xt = rng.normal(size=(500, 4)) * 2
    proj_train = X @ lda.coef_
    proj_test = Xt @ lda.coef_
    nearest = np.argmin(np.abs(proj_test[:, None] - proj_train[None, :]), axis=1)
    assert np.array_equal(lda.predict(Xt), y[nearest])
    assert np.array_equal(lda.predict(Xt), lda.decision_function(Xt) > 0)


def test_a_projection_shared_by_both_classes_is_a_tie_for_false():
    X = np.array([[0.0], [1.0], [1.0], [2.0], [5.0], [6.0]])
    y = np.array([False, False, True, True, True, False])
    lda = FisherLDA("nearest").fit(X, y)
    # At 1 both classes sit: a tie, which goes to False.
    assert lda.predict([[1.0], [1.05], [2.1], [6.0]]).tolist() == [False, False, True, False]


def test_threshold_rules():
    X = np.array([[0.0], [1.0], [2.0], [2.5], [9.0], [10.0], [11.0], [12.0]])
    y = np.array([0, 0, 0, 1, 1, 1, 1, 1], bool)
    mid = FisherLDA("midpoint").fit(X, y)
    proj = X[:, 0] * mid.coef_[0]
    assert mid.threshold_ == pytest.approx((proj[~y].mean() + proj[y].mean()) / 2)
    best = FisherLDA("best").fit(X, y)
    assert np.array_equal(best.predict(X), y)  # zero training errors
    # The midpoint of the means (1 vs 8.9) misclassifies 2.5; the best cut does not.
    assert not np.array_equal(mid.predict(X), y)
    assert np.array_equal(best.decision_function(X) > 0, best.predict(X))


@pytest.mark.parametrize("decision", DECISIONS)
def test_save_and_load_give_identical_predictions(decision):
    rng = np.random.default_rng(5)
    X, y = gaussian_classes(rng, n=40, d=3, shift=1.5)
    lda = FisherLDA(decision).fit(X, y)
    again = FisherLDA.from_dict(json.loads(json.dumps(lda.to_dict())))
    Xt = rng.normal(size=(300, 3)) * 2
    assert np.array_equal(lda.predict(Xt), again.predict(Xt))
    assert np.array_equal(lda.decision_function(Xt), again.decision_function(Xt))


def test_corrupted_saved_state_is_an_error():
    lda = FisherLDA().fit([[0.0], [1.0], [2.0], [3.0]], [0, 0, 1, 1])
    state = lda.to_dict()
    for broken in (
        {k: v for k, v in state.items() if k != "coef"},
        {**state, "coef": [1.0, 2.0]},
        {**state, "decision": "vote"},
        {**state, "proj_true": []},
    ):
        with pytest.raises(ModalError, match="not a saved FisherLDA"):
            FisherLDA.from_dict(broken)


def test_accepts_zero_one_labels_and_lists():
    lda = FisherLDA().fit([[0.0], [0.1], [1.0], [1.1]], [0, 0, 1, 1])
    assert lda.predict([[0.05], [1.05]]).tolist() == [False, True]


@pytest.mark.parametrize(
    ("y", "match"),
    [
        ([True, True, True, False], "at least 2 examples of each class; got 3 True and 1 False"),
        ([False, False, False, False], "got 0 True and 4 False"),
        ([0, 1, 2, 1], r"boolean \(or 0/1\)"),
        ([True, False], "1-D array of 4 labels"),
    ],
)
def test_bad_labels(y, match):
    with pytest.raises(ModalError, match=match):
        FisherLDA().fit(np.arange(8.0).reshape(4, 2), y)


def test_min_per_class_is_configurable():
    X, y = [[0.0], [1.0], [2.0]], [False, True, True]
    with pytest.raises(ModalError):
        FisherLDA().fit(X, y)
    assert FisherLDA(min_per_class=1).fit(X, y).predict([[-1.0]]).tolist() == [False]


def test_nan_input_names_row_and_column():
    X = np.arange(12.0).reshape(6, 2)
    X[4, 1] = np.nan
    with pytest.raises(ModalError, match="row 4, column 1"):
        FisherLDA().fit(X, [0, 0, 0, 1, 1, 1])
    lda = FisherLDA().fit(np.arange(12.0).reshape(6, 2), [0, 0, 0, 1, 1, 1])
    with pytest.raises(ModalError, match="row 0, column 0"):
        lda.predict([[np.inf, 1.0]])


def test_bad_shapes_and_hyperparameters():
    lda = FisherLDA().fit(np.arange(12.0).reshape(6, 2), [0, 0, 0, 1, 1, 1])
    with pytest.raises(ModalError, match="has 3 columns but .* fitted on 2"):
        lda.predict(np.zeros((2, 3)))
    with pytest.raises(ModalError, match="must be 2-D"):
        lda.predict(np.zeros(2))
    with pytest.raises(ModalError, match="numeric"):
        lda.predict([["a", "b"]])
    with pytest.raises(ModalError, match="decision must be one of"):
        FisherLDA(decision="vote").fit(np.zeros((4, 1)), [0, 0, 1, 1])
    with pytest.raises(ModalError, match="ridge must be"):
        FisherLDA(ridge=-1.0).fit(np.zeros((4, 1)), [0, 0, 1, 1])


def test_not_fitted():
    with pytest.raises(NotFittedError, match="not fitted"):
        FisherLDA().predict([[0.0]])
    with pytest.raises(NotFittedError):
        FisherLDA().to_dict()


def wall_contacts(rng, n=60):
    """A contact decided by the approach speed vx alone: departures (False) have vx < 0,
    approaches (True) vx > 0; vy differs between the classes only on average."""
    away = np.column_stack([rng.uniform(-0.18, -0.022, n), rng.normal(0.1, 0.08, n)])
    towards = np.column_stack([rng.uniform(0.027, 0.3, n), rng.normal(-0.1, 0.08, n)])
    return np.vstack([away, towards]), np.repeat([False, True], n)


def test_sparse_keeps_the_one_column_that_separates():
    X, y = wall_contacts(np.random.default_rng(3))
    sparse = FisherLDA("sparse").fit(X, y)
    assert sparse.columns_.tolist() == [0] and sparse.coef_[1] == 0
    assert np.array_equal(sparse.predict(X), y)
    # The threshold sits in the middle of the gap between the classes' nearest rows.
    gap = (X[~y, 0].max() + X[y, 0].min()) / 2
    assert sparse.threshold_ == pytest.approx(gap * sparse.coef_[0])
    # A slower approach than any seen, while falling or rising fast: still an approach.
    slow = np.array([[0.012, -0.3], [0.012, 0.3], [-0.012, -0.3], [-0.012, 0.3]])
    assert sparse.predict(slow).tolist() == [True, True, False, False]
    for decision in ("midpoint", "best", "nearest"):
        other = FisherLDA(decision).fit(X, y)
        assert other.coef_[1] != 0
        assert other.predict(slow).tolist() != [True, True, False, False], decision


def test_sparse_keeps_every_column_a_boundary_needs():
    rng = np.random.default_rng(4)
    X = rng.uniform(-1, 1, size=(200, 2))
    y = X[:, 0] + X[:, 1] > 0.1
    sparse = FisherLDA("sparse").fit(X, y)
    assert sparse.columns_.tolist() == [0, 1]
    best = FisherLDA("best").fit(X, y)
    assert np.array_equal(sparse.coef_, best.coef_)
    assert sparse.threshold_ == best.threshold_
    # Constant columns stay out, as for every rule.
    Xc = np.column_stack([X[:, 0], np.ones(200), X[:, 1]])
    assert FisherLDA("sparse").fit(Xc, y).columns_.tolist() == [0, 2]
