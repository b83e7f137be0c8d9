"""The EM segmenter: modes, coefficients, noise, online = batch, printing, bad input."""

import numpy as np
import pytest

from modal.equations import format_equation, format_number
from modal.errors import ModalError, NotFittedError
from modal.segment import Mode, Segmenter

# (columns, examples per mode) for each seeded data set: 3-5 modes, 10-20
# columns, unequal sizes up to 2,000. The smallest keep a margin over the
# 40 a mode needs, as 5% of every mode's rows are replaced by outliers.
CASES = {
    0: (12, [55, 400, 1200]),
    1: (16, [2000, 60, 300, 150]),
    2: (20, [90, 700, 70, 250, 500]),
}


def piecewise_linear(seed, d, sizes, outlier_share=0.05, shuffle=False):
    """Examples of several sparse linear modes arriving in runs, plus outliers.

    Returns X, y, the true label of each row (-1 for an outlier) and the
    true (coef, intercept) of each mode.
    """
    rng = np.random.default_rng(seed)
    truth = []
    for m in range(len(sizes)):
        coef = np.zeros(d)
        cols = rng.choice(d, size=1 + m % 3, replace=False)
        coef[cols] = np.round(rng.uniform(0.2, 2.0, cols.size) * rng.choice([-1, 1], cols.size), 3)
        truth.append((coef, round(float(rng.uniform(-1, 1)), 4)))
    # Runs of 1-150 consecutive examples of one mode, in random order, as
    # blocks of a simulation arrive.
    runs = []
    for m, size in enumerate(sizes):
        left = size
        while left:
            take = min(left, int(rng.integers(1, 150)))
            runs.append((m, take))
            left -= take
    order = rng.permutation(len(runs))
    labels = np.concatenate([np.full(runs[i][1], runs[i][0]) for i in order])
    if shuffle:
        labels = labels[rng.permutation(labels.size)]
    X = rng.uniform(-1, 1, size=(labels.size, d))
    y = np.empty(labels.size)
    for m, (coef, b) in enumerate(truth):
        rows = labels == m
        y[rows] = X[rows] @ coef + b
    outliers = rng.choice(labels.size, size=int(outlier_share * labels.size), replace=False)
    labels[outliers] = -1
    y[outliers] = rng.uniform(-3, 3, outliers.size)
    return X, y, labels, truth


def match_modes(seg, truth):
    """For each true mode, the learned mode with the same support and coefficients."""
    found = []
    for coef, b in truth:
        close = [
            mode
            for mode in seg.modes_
            if np.max(np.abs(mode.coef_ - coef)) < 1e-6 and abs(mode.intercept_ - b) < 1e-6
        ]
        assert len(close) == 1, f"true mode {coef}, {b} learned {len(close)} times"
        found.append(close[0])
    return found


@pytest.fixture(scope="module", params=sorted(CASES))
def fitted(request):
    seed = request.param
    d, sizes = CASES[seed]
    X, y, labels, truth = piecewise_linear(seed, d, sizes)
    return X, y, labels, truth, Segmenter(seed=seed).fit(X, y)


def test_right_modes_with_exact_coefficients(fitted):
    X, y, labels, truth, seg = fitted
    assert len(seg.modes_) == len(truth)
    for mode, (coef, _) in zip(match_modes(seg, truth), truth, strict=True):
        irrelevant = coef == 0.0
        assert np.all(mode.coef_[irrelevant] == 0.0)
        assert mode.columns_ == tuple(np.flatnonzero(~irrelevant))


def test_members_are_the_true_modes_and_outliers_stay_noise(fitted):
    X, y, labels, truth, seg = fitted
    learned = seg.labels_
    assert np.all(learned[labels == -1] == -1)
    for m, mode in enumerate(match_modes(seg, truth)):
        index = seg.modes_.index(mode)
        np.testing.assert_array_equal(np.flatnonzero(learned == index), np.flatnonzero(labels == m))
        np.testing.assert_array_equal(mode.members_, np.flatnonzero(labels == m))


def test_predict_and_true_modes_agree_with_labels(fitted):
    X, y, labels, truth, seg = fitted
    learned = seg.labels_
    pred = seg.predict(X, learned)
    fitted_rows = learned >= 0
    np.testing.assert_allclose(pred[fitted_rows], y[fitted_rows], atol=1e-9)
    assert np.all(np.isnan(pred[~fitted_rows]))
    np.testing.assert_array_equal(seg.true_modes(X, y), learned)
    assert seg.residuals(X, y).shape == (len(y), len(seg.modes_))


def test_online_in_chunks_equals_batch():
    X, y, _, _ = piecewise_linear(4, 10, [300, 80, 150])
    batch = Segmenter(seed=4).fit(X, y)
    online = Segmenter(seed=4)
    start = 0
    for size in [1, 1, 7, 100, 3, 1000]:
        online.partial_fit(X[start : start + size], y[start : start + size])
        start += size
    for i in range(start, len(y)):
        online.partial_fit(X[i], y[i])
    np.testing.assert_array_equal(online.labels_, batch.labels_)
    assert [repr(m) for m in online.modes_] == [repr(m) for m in batch.modes_]
    # fit starts over: the same data again give the same result.
    np.testing.assert_array_equal(batch.fit(X, y).labels_, online.labels_)


def test_original_subset_search_on_runs():
    X, y, labels, truth = piecewise_linear(5, 6, [400, 300, 200])
    seg = Segmenter(search="subset", seed=5).fit(X, y)
    match_modes(seg, truth)
    assert np.all(seg.labels_[labels == -1] == -1)


def test_ransac_finds_modes_in_shuffled_order():
    X, y, labels, truth = piecewise_linear(6, 12, [600, 400, 300], shuffle=True)
    seg = Segmenter(seed=6).fit(X, y)
    assert len(seg.modes_) == 3
    match_modes(seg, truth)


def test_constant_modes_merge_into_one_general_mode():
    # Two runs each at its own constant speed: each first becomes a constant
    # mode; the second is merged with the first as y = x0.
    rng = np.random.default_rng(7)
    X = rng.uniform(-1, 1, size=(120, 4))
    X[:60, 0] = 0.1
    X[60:, 0] = 0.25
    y = X[:, 0].copy()
    seg = Segmenter().fit(X, y)
    assert len(seg.modes_) == 1
    mode = seg.modes_[0]
    assert mode.columns_ == (0,)
    assert mode.coef_[0] == pytest.approx(1.0, abs=1e-9)
    assert mode.members_.size == 120


def test_ties_go_to_the_mode_with_fewer_coefficients():
    rng = np.random.default_rng(8)
    X = rng.uniform(-1, 1, size=(200, 3))
    y = np.where(np.arange(200) < 100, 0.0, 2.0 * X[:, 1])
    seg = Segmenter().fit(X, y)
    assert sorted(m.n_coefs for m in seg.modes_) == [0, 1]
    constant = next(i for i, m in enumerate(seg.modes_) if m.n_coefs == 0)
    seg.partial_fit(np.array([0.3, 0.0, 0.5]), 0.0)  # fits both y = 0 and y = 2*x1
    assert seg.labels_[-1] == constant
    assert seg.true_modes(np.array([[0.3, 0.0, 0.5]]), [0.0])[0] == constant


def test_fewer_examples_than_a_mode_needs_are_all_noise():
    X = np.random.default_rng(9).uniform(size=(39, 3))
    seg = Segmenter().fit(X, X @ [1.0, 2.0, 0.0])
    assert seg.modes_ == () and np.all(seg.labels_ == -1)
    with pytest.raises(ModalError, match="no modes learned: all 39 training examples are noise"):
        seg.predict(X, seg.labels_)
    assert np.all(seg.true_modes(X, X[:, 0]) == -1)


def test_noise_label_predicts_nan_or_raises():
    X, y, _, _ = piecewise_linear(10, 10, [100])
    seg = Segmenter().fit(X, y)
    labels = np.zeros(len(y), dtype=int)
    labels[3] = -1
    pred = seg.predict(X, labels)
    assert np.isnan(pred[3]) and np.all(np.isfinite(np.delete(pred, 3)))
    with pytest.raises(ModalError, match="row 3 is labelled noise"):
        seg.predict(X, labels, on_noise="raise")
    labels[5] = 7
    with pytest.raises(ModalError, match="label 7 in row 5 is not a mode"):
        seg.predict(X, labels)
    with pytest.raises(ModalError, match="labels must be"):
        seg.predict(X, labels[:4])
    with pytest.raises(ModalError, match="X has 3 columns but the model was fitted on 10"):
        seg.predict(X[:, :3], labels)


def test_single_column_of_zeros_and_collinear_columns():
    seg = Segmenter().fit(np.zeros((60, 1)), np.full(60, 0.75))
    assert [str(m) for m in seg.modes_] == ["y = 0.75"]
    rng = np.random.default_rng(11)
    a = rng.uniform(-1, 1, 100)
    X = np.column_stack([a, 2.0 * a, a, rng.uniform(size=100)])
    seg = Segmenter().fit(X, 1.5 * a)
    assert len(seg.modes_) == 1 and seg.modes_[0].n_coefs == 1
    np.testing.assert_allclose(seg.predict(X, seg.labels_), 1.5 * a, atol=1e-12)


@pytest.mark.parametrize(
    ("X", "y", "message"),
    [
        (np.array([[0.0, 1.0], [np.nan, 1.0]]), [1.0, 2.0], "X has a NaN or infinite .* row 1"),
        (np.ones((3, 2)), [1.0, np.inf, 2.0], "y has a NaN or infinite value in row 1"),
        (np.ones((3, 2)), [1.0, 2.0], "X has 3 rows but y has 2"),
    ],
)
def test_bad_training_input(X, y, message):
    with pytest.raises(ModalError, match=message):
        Segmenter().fit(X, y)


def test_bad_parameters_and_column_changes():
    with pytest.raises(ModalError, match="search must be one of"):
        Segmenter(search="exhaustive").fit(np.ones((2, 1)), [1.0, 2.0])
    with pytest.raises(ModalError, match="sigma2 must be positive"):
        Segmenter(sigma2=0).fit(np.ones((2, 1)), [1.0, 2.0])
    with pytest.raises(ModalError, match="feature_names has 1 names but X has 2 columns"):
        Segmenter(feature_names=["a"]).fit(np.ones((2, 2)), [1.0, 2.0])
    seg = Segmenter().fit(np.ones((2, 2)), [1.0, 2.0])
    with pytest.raises(ModalError, match="X has 3 columns but the model was fitted on 2"):
        seg.partial_fit(np.ones((1, 3)), [1.0])


def test_not_fitted():
    seg = Segmenter()
    assert not hasattr(seg, "modes_")
    with pytest.raises(NotFittedError, match="not fitted"):
        seg.predict(np.ones((1, 1)), [0])


def test_mode_prints_as_equation_and_repr_keeps_precision():
    coef = np.array([0.638, -0.724, 0.0])
    mode = Mode(coef, 3.92e-4, (0, 1), np.arange(3), ("vx", "vy", "x"), "vx'")
    assert str(mode) == "vx' = 0.638*vx - 0.724*vy + 0.000392"
    assert "0.638" in repr(mode) and "0.000392" in repr(mode) and "members=3" in repr(mode)
    precise = Mode(np.array([1 / 3]), 0.0, (0,), np.arange(1), ("a",), "b")
    assert str(precise) == "b = 0.333*a"
    assert repr(1 / 3) in repr(precise)
    np.testing.assert_allclose(mode.predict([[1.0, 1.0, 5.0]]), [0.638 - 0.724 + 3.92e-4])


def test_equations_are_written_the_way_people_write_them():
    names = ["vx", "vy"]
    assert format_equation([-0.8100000000000002, 0.0], 3.04e-17, names, "vx'") == (
        "vx' = -0.81*vx + 3.04e-17"
    )
    assert format_equation([-0.81, 0.0], 3.04e-17, names, "vx'", tol=1e-12) == "vx' = -0.81*vx"
    assert format_equation([0.0, 1.0], -9.8e-4, names, "vy'") == "vy' = vy - 0.00098"
    assert format_equation([-1.0, 0.0], 0.0, names) == "y = -vx"
    assert format_equation([0.0, 0.0], -0.5, names) == "y = -0.5"
    assert format_equation([0.0, 0.0], 0.0, names) == "y = 0"
    assert format_number(12345.6) == "12346"
    assert format_number(-4.87e-19) == "-4.87e-19"


def test_m_step_refits_a_mode_that_gains_badly_fitting_members():
    # With sigma^2 = 1e-6 an example 1e-3 off still joins the mode (the noise
    # mode bids less), but misses the 1e-4 threshold: the mode is refitted.
    rng = np.random.default_rng(12)
    X = rng.uniform(-1, 1, size=(300, 5))
    y = 0.5 * X[:, 2] - 0.25
    y[40:] += rng.uniform(-1e-3, 1e-3, 260)
    seg = Segmenter(sigma2=1e-6).fit(X, y)
    assert len(seg.modes_) == 1
    mode = seg.modes_[0]
    assert mode.members_.size == 300
    first40 = Segmenter(sigma2=1e-6).fit(X[:40], y[:40]).modes_[0]
    # The least-squares fit of all 300 members, not the exact one of the first 40.
    ls = np.linalg.lstsq(np.column_stack([X[:, mode.columns_], np.ones(300)]), y, rcond=None)[0]
    np.testing.assert_allclose(mode.coef_[list(mode.columns_)], ls[:-1], atol=1e-12)
    assert abs(mode.intercept_ - first40.intercept_) > 1e-6


def test_params_round_trip():
    seg = Segmenter(min_mode_size=30, search="subset")
    params = seg.get_params()
    assert params["min_mode_size"] == 30 and params["search"] == "subset"
    assert Segmenter(**params).get_params() == params
    assert seg.set_params(seed=3).seed == 3
    with pytest.raises(ModalError, match="no parameter 'colour'"):
        seg.set_params(colour=1)


@pytest.mark.parametrize("prefer_larger", [True, False])
def test_ties_of_equal_size_functions_go_to_the_larger_or_older_mode(prefer_larger):
    rng = np.random.default_rng(13)
    X = rng.uniform(-1, 1, size=(350, 3))
    y = np.where(np.arange(350) < 50, 2.0 * X[:, 1], X[:, 0])  # 50 rows first, then 300
    seg = Segmenter(prefer_larger=prefer_larger).fit(X, y)
    assert [m.members_.size for m in seg.modes_] == [50, 300]
    both = np.array([0.6, 0.3, 0.0])  # y = 0.6 fits y = 2*x1 and y = x0
    seg.partial_fit(both, 0.6)
    assert seg.labels_[-1] == (1 if prefer_larger else 0)
    assert seg.true_modes(both[None, :], [0.6])[0] == (1 if prefer_larger else 0)


@pytest.mark.parametrize("prefer_larger", [True, False])
@pytest.mark.parametrize("remove_subsumed", [True, False])
def test_a_mode_subsumed_by_a_larger_one_is_removed(prefer_larger, remove_subsumed):
    rng = np.random.default_rng(14)
    X = rng.uniform(-1, 1, size=(410, 3))
    X[:50, 1] = 2.0 * X[:50, 0]  # these rows fit y = 2*x0 and y = x1 alike
    y = np.concatenate([2.0 * X[:50, 0], X[50:350, 1], 0.5 - X[350:, 2]])
    # merge_fraction 2 turns merging off, which would otherwise fold the
    # first mode into the second before removal is needed.
    seg = Segmenter(
        prefer_larger=prefer_larger, remove_subsumed=remove_subsumed, merge_fraction=2.0
    ).fit(X, y)
    sizes = sorted(m.members_.size for m in seg.modes_)
    if prefer_larger or remove_subsumed:
        # With prefer_larger the third mode's arrival re-runs the E step over all
        # rows: the 50 rows go to the larger y = x1, and y = 2*x0, left empty, is
        # removed. Without it y = 2*x0 keeps them, but y = x1 fits all of them as
        # well: subsumed, it is removed and they go to y = x1.
        assert sizes == [60, 350]
        assert np.all(seg.labels_ >= 0)
    else:
        assert sizes == [50, 60, 300]


def test_a_function_that_tells_episodes_apart_by_their_constant_columns_is_refused():
    # Three episodes of y = v, the first two offset by 0.01 (two modes), with
    # two columns constant within each episode, as a static object's pose is.
    rng = np.random.default_rng(3)
    v = rng.uniform(-1, 1, size=300)
    static = np.repeat([[0.3, 0.2], [0.7, 0.1], [0.5, 0.6]], 100, axis=0)
    X = np.column_stack([v, static])
    y = v + np.where(np.arange(300) < 200, 0.01, 0.0)
    names = {"feature_names": ["v", "s", "t"], "target_name": "y"}
    # Without episodes the constant columns act as per-episode offsets: one
    # mode fits both functions exactly.
    (mixed,) = Segmenter(**names).fit(X, y).modes_
    assert {1, 2} <= set(mixed.columns_)
    seg = Segmenter(**names).fit(X, y, np.repeat([0, 1, 2], 100))
    assert sorted((m.equation(tol=1e-12), m.members_.size) for m in seg.modes_) == [
        ("y = v", 100), ("y = v + 0.01", 200)
    ]


def test_groups_must_label_every_row():
    seg = Segmenter()
    with pytest.raises(ModalError, match="groups has 2 labels but X has 3 rows"):
        seg.fit(np.zeros((3, 2)), np.zeros(3), [0, 1])
    with pytest.raises(ModalError, match="non-negative"):
        seg.fit(np.zeros((3, 2)), np.zeros(3), [0, -1, 2])


@pytest.mark.parametrize("remove_subsumed", [True, False])
def test_a_constant_mode_a_general_one_fits_as_well_is_removed(remove_subsumed):
    # A ball rolling at one speed (y = x = 0.3) gives a constant mode first;
    # y = x, found later, fits its rows as well, but ties go to the constant.
    rng = np.random.default_rng(5)
    x = np.concatenate([np.full(100, 0.3), rng.uniform(-1, 1, 300)])
    X = np.column_stack([x, rng.uniform(-1, 1, 400)])
    # merge_fraction 2 turns merging off, which would fold the two together.
    seg = Segmenter(remove_subsumed=remove_subsumed, merge_fraction=2.0).fit(X, x.copy())
    found = sorted((m.equation(tol=1e-12), m.members_.size) for m in seg.modes_)
    if remove_subsumed:
        assert found == [("y = x0", 400)]
    else:
        assert found == [("y = 0.3", 100), ("y = x0", 300)]
