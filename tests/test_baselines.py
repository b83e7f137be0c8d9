import warnings

import numpy as np
import pytest

from modal.baseline_classifiers import (
    NearestNeighbourModeClassifier,
    SVMModeClassifier,
    stratified_rows,
    true_modes,
)
from modal.baselines import LocallyWeightedRegression, NoChange, center_on
from modal.errors import ModalError, NotFittedError
from modal.metrics import accuracy, band, error_ratio, mean_absolute_error

# A small "scene" layout: ball x y, box x y, ball vx vy.
CENTER = (0, 1)
POSITIONS = [(2, 3)]


def scenes(rng, n):
    ball = rng.uniform(-1, 1, (n, 2))
    box = ball + rng.uniform(-0.5, 0.5, (n, 2))
    v = rng.uniform(-0.3, 0.3, (n, 2))
    return np.c_[ball, box, v]


# --- centring and no change ---------------------------------------------------


def test_center_on_subtracts_the_ball_and_zeroes_it():
    X = np.array([[2.0, 3.0, 5.0, 7.0, 0.1], [1.0, 1.0, 1.0, 0.0, 0.2]])
    out = center_on(X, CENTER, POSITIONS)
    assert out.tolist() == [[0.0, 0.0, 3.0, 4.0, 0.1], [0.0, 0.0, 0.0, -1.0, 0.2]]
    assert X[0, 2] == 5.0  # input untouched


@pytest.mark.parametrize(
    ("center", "positions", "match"),
    [((0, 9), [], "outside the 5 state columns"), ((0, 1), [(2,)], r"\(x, y\) indices")],
)
def test_center_on_bad_columns(center, positions, match):
    with pytest.raises(ModalError, match=match):
        center_on(np.zeros((2, 5)), center, positions)


def test_no_change_predicts_the_current_value():
    X = np.arange(12.0).reshape(3, 4)
    assert NoChange(column=2).fit(X).predict(X).tolist() == [2.0, 6.0, 10.0]
    with pytest.raises(ModalError, match="column 4 is outside"):
        NoChange(column=4).fit(X)
    with pytest.raises(NotFittedError):
        NoChange(column=0).predict(X)
    with pytest.raises(ModalError, match="has 3 columns"):
        NoChange(column=0).fit(X).predict(np.zeros((1, 3)))


# --- locally weighted regression ----------------------------------------------


@pytest.mark.parametrize("algorithm", ["brute", "kd_tree"])
def test_lwr_is_exact_on_linear_data(algorithm):
    rng = np.random.default_rng(0)
    X = rng.normal(size=(800, 4))
    X[:, 2] = 3.0  # constant column: no slope, no distance
    w = np.array([0.5, -2.0, 7.0, 1.5])
    Xt = rng.normal(size=(100, 4))
    Xt[:, 2] = 3.0
    lwr = LocallyWeightedRegression(k=40, algorithm=algorithm).fit(X, X @ w + 0.25)
    assert np.abs(lwr.predict(Xt) - (Xt @ w + 0.25)).max() < 1e-6
    assert lwr.columns_.tolist() == [0, 1, 3]


def test_lwr_brute_and_kd_tree_agree():
    rng = np.random.default_rng(1)
    X = rng.normal(size=(500, 3))
    y = np.sin(2 * X[:, 0]) + X[:, 1] ** 2
    Xt = rng.normal(size=(60, 3))
    a = LocallyWeightedRegression(k=30, algorithm="brute").fit(X, y).predict(Xt)
    b = LocallyWeightedRegression(k=30, algorithm="kd_tree").fit(X, y).predict(Xt)
    assert np.allclose(a, b, rtol=0, atol=1e-9)


def test_lwr_is_local():
    # Two regimes with different slopes: a global fit would blur them.
    rng = np.random.default_rng(2)
    x = rng.uniform(-1, 1, (2000, 1))
    y = np.where(x[:, 0] < 0, -3 * x[:, 0], 5 * x[:, 0])
    xt = np.array([[-0.5], [0.5]])
    pred = LocallyWeightedRegression(k=50).fit(x, y).predict(xt)
    assert pred == pytest.approx([1.5, 2.5], abs=1e-6)


def test_lwr_query_on_a_training_point_returns_its_target():
    X = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0], [0.0, 0.0]])
    y = np.array([1.0, 5.0, -2.0, 0.5, 3.0])
    pred = LocallyWeightedRegression(k=5).fit(X, y).predict([[0.0, 0.0], [1.0, 0.0]])
    # Two rows sit at (0, 0): the d -> 0 limit of the kernel is their mean.
    assert pred.tolist() == [2.0, 5.0]


def test_lwr_kernel_weights_by_inverse_square_distance():
    X = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 2.0], [0.0, -2.0]])
    y = np.array([1.0, 1.0, 0.0, 0.0])
    pred = LocallyWeightedRegression(k=4).fit(X, y).predict([[0.0, 0.0]])
    # Symmetric design: slopes are 0 and the prediction is the weighted mean,
    # weights 1/1 for the near pair and 1/4 for the far pair.
    assert pred[0] == pytest.approx((1 + 1) / (1 + 1 + 0.25 + 0.25))


def test_lwr_power_zero_is_plain_local_least_squares():
    rng = np.random.default_rng(3)
    X = rng.normal(size=(30, 2))
    y = X @ [1.0, 2.0] + rng.normal(size=30)
    lwr = LocallyWeightedRegression(k=30, power=0.0, ridge=0.0).fit(X, y)
    assert lwr.validation_errors_ is None and lwr.ridge_.tolist() == [0.0]
    pred = lwr.predict([[0.3, -0.2]])
    A = np.c_[np.ones(30), X]
    coef = np.linalg.lstsq(A, y, rcond=None)[0]
    assert pred[0] == pytest.approx(coef @ [1.0, 0.3, -0.2], abs=1e-8)


def test_lwr_with_collinear_neighbours_stays_finite():
    rng = np.random.default_rng(4)
    t = rng.uniform(size=200)
    X = np.c_[t, 2 * t, np.repeat([0.0, 1.0], 100)]
    y = 3 * t
    pred = LocallyWeightedRegression(k=20).fit(X, y).predict([[0.5, 1.0, 0.0], [0.2, 0.4, 1.0]])
    assert np.isfinite(pred).all()
    assert pred == pytest.approx([1.5, 0.6], abs=1e-6)


def test_lwr_several_targets_and_offset_column():
    rng = np.random.default_rng(5)
    X = scenes(rng, 600)
    Y = np.c_[X[:, 4] * 0.9, X[:, 5] - 0.01]
    Xt = scenes(rng, 50)
    both = LocallyWeightedRegression(k=50).fit(X, Y).predict(Xt)
    assert both.shape == (50, 2)
    one = LocallyWeightedRegression(k=50).fit(X, Y[:, 1]).predict(Xt)
    assert np.allclose(both[:, 1], one)
    change = LocallyWeightedRegression(k=50, offset_column=5).fit(X, Y[:, 1])
    assert np.allclose(change.predict(Xt), Xt[:, 5] - 0.01, atol=1e-9)
    changes = LocallyWeightedRegression(k=50, offset_column=[4, 5]).fit(X, Y).predict(Xt)
    alone = LocallyWeightedRegression(k=50, offset_column=4).fit(X, Y[:, 0]).predict(Xt)
    assert np.allclose(changes[:, 0], alone) and np.allclose(changes[:, 1], Xt[:, 5] - 0.01)
    with pytest.raises(ModalError, match="one per target"):
        LocallyWeightedRegression(offset_column=[4, 5, 1]).fit(X, Y)


def test_lwr_centred_on_the_ball_ignores_where_the_room_is():
    rng = np.random.default_rng(6)
    X = scenes(rng, 400)
    y = np.abs(X[:, 2] - X[:, 0]) + X[:, 4]  # depends on relative position only
    Xt = scenes(rng, 40)
    shifted = Xt.copy()
    shifted[:, [0, 2]] += 10.0
    shifted[:, [1, 3]] -= 4.0
    lwr = LocallyWeightedRegression(k=40, center=CENTER, positions=POSITIONS).fit(X, y)
    assert np.allclose(lwr.predict(Xt), lwr.predict(shifted), atol=1e-9)
    plain = LocallyWeightedRegression(k=40).fit(X, y)
    assert not np.allclose(plain.predict(Xt), plain.predict(shifted), atol=1e-3)


def test_lwr_ridge_is_chosen_on_held_out_groups():
    # Targets are pure noise around a constant: slopes only fit noise, so the
    # held-out error prefers a large ridge; exact linear data prefers the least.
    rng = np.random.default_rng(11)
    X = rng.normal(size=(600, 3))
    groups = np.repeat(np.arange(30), 20)
    y = 1.0 + rng.normal(size=600)
    noisy = LocallyWeightedRegression(k=15).fit(X, y, groups=groups)
    assert noisy.validation_errors_.shape == (12, 1)
    assert noisy.ridge_[0] >= 1.0
    again = LocallyWeightedRegression(k=15).fit(X, y, groups=groups)
    assert np.array_equal(noisy.validation_errors_, again.validation_errors_)
    exact = LocallyWeightedRegression(k=15).fit(X, np.c_[X @ [1.0, 2.0, 3.0], X[:, 0]])
    assert exact.ridge_.tolist() == [1e-10, 1e-10]
    one_group = LocallyWeightedRegression(k=15).fit(X, y, groups=np.zeros(600))
    assert one_group.validation_errors_ is not None  # held out rows instead
    single = LocallyWeightedRegression().fit(X[:1], y[:1])
    assert single.validation_errors_ is None and single.predict(X[:2]).tolist() == [y[0]] * 2


@pytest.mark.parametrize("algorithm", ["brute", "kd_tree"])
def test_lwr_with_no_varying_column_predicts_the_mean(algorithm):
    lwr = LocallyWeightedRegression(algorithm=algorithm).fit(np.ones((5, 2)), np.arange(5.0))
    assert lwr.columns_.size == 0
    assert lwr.predict([[1.0, 1.0], [3.0, -2.0]]).tolist() == [2.0, 2.0]


def test_lwr_k_larger_than_the_training_set():
    X = np.arange(5.0)[:, None]
    pred = LocallyWeightedRegression(k=300).fit(X, 2 * X[:, 0] + 1).predict([[2.5], [10.0]])
    assert pred == pytest.approx([6.0, 21.0])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"k": 0}, "k must be a positive integer"),
        ({"power": -1.0}, "power must be"),
        ({"ridge": -1.0}, "ridge must be"),
        ({"ridge": [1.0, "a"]}, "ridge must be"),
        ({"ridge": []}, "ridge must be"),
        ({"validation": 1.0}, "validation must be a fraction"),
        ({"max_validation": 0}, "max_validation"),
        ({"algorithm": "ball"}, "algorithm must be"),
        ({"chunk_size": 0}, "chunk_size"),
        ({"offset_column": 7}, "offset_column 7"),
        ({"center": (0, 8)}, "outside"),
        ({"positions": [(2, 3)]}, "without a center"),
    ],
)
def test_lwr_bad_hyperparameters(kwargs, match):
    with pytest.raises(ModalError, match=match):
        LocallyWeightedRegression(**kwargs).fit(np.zeros((3, 6)), np.zeros(3))


def test_lwr_bad_data():
    X = np.arange(12.0).reshape(4, 3)
    with pytest.raises(ModalError, match="one value .* per row"):
        LocallyWeightedRegression().fit(X, np.zeros(3))
    with pytest.raises(ModalError, match="y holds a non-finite value at row 2"):
        LocallyWeightedRegression().fit(X, [0.0, 1.0, np.nan, 2.0])
    bad = X.copy()
    bad[1, 2] = np.inf
    with pytest.raises(ModalError, match="row 1, column 2"):
        LocallyWeightedRegression().fit(bad, np.zeros(4))
    with pytest.raises(ModalError, match="groups must hold one label per row"):
        LocallyWeightedRegression().fit(X, np.zeros(4), groups=[1, 2])
    with pytest.raises(ModalError, match="at least one training row"):
        LocallyWeightedRegression().fit(np.zeros((0, 3)), np.zeros(0))
    with pytest.raises(NotFittedError):
        LocallyWeightedRegression().predict(X)
    lwr = LocallyWeightedRegression().fit(X, np.zeros(4))
    with pytest.raises(ModalError, match="has 2 columns"):
        lwr.predict(np.zeros((1, 2)))


# --- state-only mode classifiers ---------------------------------------------


def test_true_modes_picks_the_best_function_and_breaks_ties_low():
    cand = np.array([[1.0, 2.0, 3.0], [1.0, 2.0, 3.0], [0.0, 0.0, 5.0]])
    assert true_modes(cand, [2.9, 1.2, 0.0]).tolist() == [2, 0, 0]
    with pytest.raises(ModalError, match="one value per row"):
        true_modes(cand, [1.0])
    with pytest.raises(ModalError, match="non-finite value at row 1"):
        true_modes(cand, [1.0, np.nan, 0.0])


def ring_modes(X):
    # Mode by distance from the ball to the box: a quadratic boundary.
    d2 = (X[:, 2] - X[:, 0]) ** 2 + (X[:, 3] - X[:, 1]) ** 2
    return np.where(d2 < 0.1, 7, 3)


def test_svm_learns_a_quadratic_boundary_on_the_centred_state():
    rng = np.random.default_rng(7)
    X, Xt = scenes(rng, 600), scenes(rng, 400)
    svm = SVMModeClassifier(C=100.0, center=CENTER, positions=POSITIONS).fit(X, ring_modes(X))
    assert svm.classes_.tolist() == [3, 7]
    assert accuracy(ring_modes(Xt), svm.predict(Xt)) > 0.95


def test_nearest_neighbour_recalls_its_training_set():
    rng = np.random.default_rng(8)
    X = scenes(rng, 300)
    modes = ring_modes(X)
    nn = NearestNeighbourModeClassifier(center=CENTER, positions=POSITIONS).fit(X, modes)
    assert np.array_equal(nn.predict(X), modes)
    Xt = scenes(rng, 300)
    assert accuracy(ring_modes(Xt), nn.predict(Xt)) > 0.85
    scaled = NearestNeighbourModeClassifier(standardize=True).fit(X, modes)
    assert np.array_equal(scaled.predict(X), modes)


@pytest.mark.parametrize("cls", [SVMModeClassifier, NearestNeighbourModeClassifier])
def test_a_single_mode_is_predicted_everywhere(cls):
    X = np.random.default_rng(9).normal(size=(10, 6))
    clf = cls().fit(X, np.full(10, 4))
    assert clf.predict(X[:3]).tolist() == [4, 4, 4]


def test_svm_subsample_is_seeded():
    rng = np.random.default_rng(10)
    X, Xt = scenes(rng, 400), scenes(rng, 200)
    a = SVMModeClassifier(max_train=100, seed=1).fit(X, ring_modes(X)).predict(Xt)
    b = SVMModeClassifier(max_train=100, seed=1).fit(X, ring_modes(X)).predict(Xt)
    assert np.array_equal(a, b)
    with pytest.raises(ModalError, match="max_train"):
        SVMModeClassifier(max_train=0).fit(X, ring_modes(X))


def test_stratified_rows_keep_each_modes_share_and_every_mode():
    labels = np.repeat([0, 1, 2], [900, 97, 3])
    rows = stratified_rows(labels, 100, seed=4)
    assert rows.size == 100 and np.array_equal(rows, np.unique(rows))
    # Shares 90 / 9.7 / 0.3: the rare mode keeps one row, the largest remainder the last.
    assert np.bincount(labels[rows]).tolist() == [90, 9, 1]
    assert np.array_equal(rows, stratified_rows(labels, 100, seed=4))
    assert not np.array_equal(rows, stratified_rows(labels, 100, seed=5))
    assert np.array_equal(stratified_rows(labels, 5000), np.arange(1000))
    # More modes than rows: one row each for as many as fit.
    assert stratified_rows(np.arange(10), 4).size == 4


def test_svm_training_is_capped_in_rows_and_iterations():
    rng = np.random.default_rng(11)
    X = scenes(rng, 3000)
    modes = ring_modes(X)
    capped = SVMModeClassifier(max_train=500, seed=2).fit(X, modes)
    svc = capped.estimator_[-1]
    assert svc.shape_fit_[0] == 500
    share = (modes == 7).mean()
    kept = (modes[stratified_rows(modes, 500, seed=2)] == 7).mean()
    assert abs(kept - share) < 1 / 500 + 1e-12
    assert capped.converged_
    # Random labels: the solver cannot converge in 20 iterations, so it stops there, silently.
    noisy = rng.integers(0, 2, 3000)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        stopped = SVMModeClassifier(max_train=500, max_iter=20).fit(X, noisy)
    assert not stopped.converged_
    assert (stopped.estimator_[-1].n_iter_ == 20).all()
    assert stopped.predict(X[:5]).shape == (5,)
    for bad in (0, True, 2.5):
        with pytest.raises(ModalError, match="max_iter"):
            SVMModeClassifier(max_iter=bad).fit(X, modes)


@pytest.mark.parametrize("cls", [SVMModeClassifier, NearestNeighbourModeClassifier])
def test_mode_classifier_bad_input(cls):
    X = np.zeros((4, 6))
    with pytest.raises(ModalError, match="1-D array of 4 labels"):
        cls().fit(X, [0, 1])
    with pytest.raises(ModalError, match="non-finite label at row 1"):
        cls().fit(X, [0.0, np.nan, 1.0, 1.0])
    with pytest.raises(NotFittedError):
        cls().predict(X)
    bad = X.copy()
    bad[3, 0] = np.nan
    with pytest.raises(ModalError, match="row 3, column 0"):
        cls().fit(bad, [0, 0, 1, 1])
    with pytest.raises(ModalError, match="has 5 columns"):
        cls().fit(X, [0, 0, 1, 1]).predict(np.zeros((1, 5)))


def test_nearest_neighbour_bad_algorithm():
    with pytest.raises(ModalError, match="algorithm must be"):
        NearestNeighbourModeClassifier(algorithm="fast").fit(np.zeros((2, 1)), [0, 0])


# --- metrics ------------------------------------------------------------------


def test_error_ratio_and_mae():
    y, pred, prev = [1.0, 2.0, 4.0], [1.0, 2.5, 4.0], [0.0, 1.0, 3.0]
    assert mean_absolute_error(y, pred) == pytest.approx(0.5 / 3)
    assert error_ratio(y, pred, prev) == pytest.approx((0.5 / 3) / 1.0)
    mask = np.array([False, True, True])
    assert error_ratio(y, pred, prev, mask=mask) == pytest.approx(0.25)
    with pytest.raises(ModalError, match="no-change error is 0"):
        error_ratio([1.0], [2.0], [1.0])
    with pytest.raises(ModalError, match="no examples to score under the mask"):
        error_ratio(y, pred, prev, mask=np.zeros(3, bool))
    with pytest.raises(ModalError, match="pred has 2 values"):
        error_ratio(y, pred[:2], prev)
    with pytest.raises(ModalError, match="pred holds a non-finite value at index 1"):
        mean_absolute_error(y, [1.0, np.nan, 0.0])
    with pytest.raises(ModalError, match="mask must be a boolean array"):
        accuracy([1, 2], [1, 2], mask=[1, 0])


def test_accuracy_and_band():
    assert accuracy([1, 2, 3, 3], [1, 2, 0, 3]) == 0.75
    runs = np.array([[0.1, 1.0], [0.2, 2.0], [0.3, np.nan], [0.4, 4.0], [0.5, 5.0]])
    summary = band(runs)
    assert summary["median"] == pytest.approx([0.3, 3.0])
    assert summary["p5"][0] == pytest.approx(np.percentile(runs[:, 0], 5))
    assert summary["p95"][1] == pytest.approx(np.percentile([1.0, 2.0, 4.0, 5.0], 95))
    with pytest.raises(ModalError, match="no run scored curve point 0"):
        band([[np.nan], [np.nan]])
    with pytest.raises(ModalError, match="runs x points"):
        band(np.zeros((2, 2, 2)))
