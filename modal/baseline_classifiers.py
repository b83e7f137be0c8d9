"""Mode classifiers that see only the continuous state: the paper's Figure 6 baselines.

The paper compares its FOIL classifier with an SVM (quadratic kernel) and a
nearest-neighbour classifier trained on ``(s, m)`` pairs: the state vector
centred on the ball as for LWR, and the "true" mode of the step, the mode
whose function predicts it best (:func:`true_modes`). scikit-learn (the
``ml`` extra) is imported only when one of them is fitted.

>>> import numpy as np
>>> true_modes(np.array([[1.0, 2.0], [1.0, 2.0]]), np.array([1.1, 1.9])).tolist()
[0, 1]
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence

import numpy as np

from modal.baselines import as_state_matrix, center_on
from modal.errors import ModalError, NotFittedError


def true_modes(candidates: object, y: object) -> np.ndarray:
    """For each row, the column of ``candidates`` (one per mode) nearest to ``y``.

    ``candidates[i, m]`` is mode m's prediction for step i. Ties go to the
    lower mode index, so order the modes as the model numbers them.
    """
    cand = as_state_matrix(candidates, "candidates")
    target = np.asarray(y, dtype=np.float64)
    if target.shape != (cand.shape[0],):
        raise ModalError(
            f"y must hold one value per row of candidates ({cand.shape[0]}), got {target.shape}"
        )
    if cand.shape[1] == 0:
        raise ModalError("candidates has no columns: there must be at least one mode")
    bad = np.flatnonzero(~np.isfinite(target))
    if bad.size:
        raise ModalError(f"y holds a non-finite value at row {bad[0]}")
    return np.argmin(np.abs(cand - target[:, None]), axis=1)


def stratified_rows(labels: object, size: int, seed: int = 0) -> np.ndarray:
    """At most `size` row indices (sorted), each label's share kept: a seeded stratified sample.

    Each label gets its proportional share (largest remainders get the rows left over) and
    at least one row, so a rare mode is not sampled away; all rows when there are no more
    than `size`.

    >>> stratified_rows([0] * 8 + [1] * 2, 5, seed=0).size
    5
    >>> np.bincount(np.array([0] * 8 + [1] * 2)[stratified_rows([0] * 8 + [1] * 2, 5)]).tolist()
    [4, 1]
    """
    labels = np.asarray(labels)
    n = labels.shape[0]
    if size >= n:
        return np.arange(n)
    _, inverse, counts = np.unique(labels, return_inverse=True, return_counts=True)
    share = counts * size / n
    take = np.maximum(np.floor(share).astype(np.int64), 1)
    fraction = share - np.floor(share)
    while take.sum() < size:
        room = np.flatnonzero(take < counts)
        c = room[np.argmax(fraction[room])]
        take[c] += 1
        fraction[c] = -1.0
    while take.sum() > size:  # more labels than rows at one each: the largest give way
        take[np.argmax(take)] -= 1
    rng = np.random.default_rng(seed)
    rows = [rng.choice(np.flatnonzero(inverse == c), k, replace=False)
            for c, k in enumerate(take) if k]
    return np.sort(np.concatenate(rows))


def _as_modes(modes: object, n: int) -> np.ndarray:
    arr = np.asarray(modes)
    if arr.ndim != 1 or arr.shape[0] != n:
        raise ModalError(f"modes must be a 1-D array of {n} labels, got shape {arr.shape}")
    if n == 0:
        raise ModalError("a mode classifier needs at least one training example")
    if arr.dtype.kind == "f" and not np.isfinite(arr).all():
        bad = np.flatnonzero(~np.isfinite(arr))[0]
        raise ModalError(f"modes holds a non-finite label at row {bad}")
    return arr


class _StateModeClassifier:
    """Shared plumbing: validation, ball-centring, the single-mode case.

    Subclasses provide ``_make_estimator()``, an unfitted scikit-learn classifier.
    """

    center: tuple[int, int] | None
    positions: Sequence[tuple[int, int]]

    def _prepare(self, X: object, n_features: int | None = None) -> np.ndarray:
        X = as_state_matrix(X, "X", n_features)
        if self.center is not None:
            X = center_on(X, self.center, self.positions)
        elif self.positions:
            raise ModalError("positions were given without a center to subtract")
        return X

    def fit(self, X: object, modes: object) -> _StateModeClassifier:
        """Learn to predict ``modes`` (one label per row) from the state rows ``X``."""
        self._check_params()
        Z = self._prepare(X)
        labels = _as_modes(modes, Z.shape[0])
        self.n_features_in_ = Z.shape[1]
        self.classes_ = np.unique(labels)
        Z, labels = self._training_rows(Z, labels)
        if self.classes_.size == 1:
            # Early in a learning curve only one mode may have been seen; every
            # step is then that mode, which is what any classifier would say.
            self.estimator_ = None
        else:
            self.estimator_ = self._make_estimator().fit(Z, labels)
        return self

    def _check_params(self) -> None:
        """Reject bad hyper-parameters before any work (subclasses extend it)."""

    def _training_rows(self, Z: np.ndarray, labels: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return Z, labels

    def predict(self, X: object) -> np.ndarray:
        """The predicted mode of each row of ``X``."""
        if not hasattr(self, "classes_"):
            raise NotFittedError(f"this {type(self).__name__} is not fitted yet: call fit first")
        Z = self._prepare(X, self.n_features_in_)
        if self.estimator_ is None:
            return np.full(Z.shape[0], self.classes_[0])
        return self.estimator_.predict(Z)


class SVMModeClassifier(_StateModeClassifier):
    """Support vector machine with a quadratic kernel on the (centred) state.

    Columns are standardised, then ``SVC(kernel="poly", degree=2,
    coef0=coef0)``: with ``coef0=1`` the kernel ``(gamma x.x' + 1)^2`` holds
    the linear as well as the quadratic terms. Kernel SVMs grow quadratically or
    worse in the rows, and libsvm's solver has no iteration limit of its own:
    ``max_train`` caps the training rows by a seeded stratified sample
    (:func:`stratified_rows`) and ``max_iter`` caps the solver's iterations per
    pair of modes; ``None`` leaves either unbounded. ``converged_`` says whether
    every pair's solver finished before ``max_iter``.
    """

    def __init__(
        self,
        C: float = 1.0,
        degree: int = 2,
        coef0: float = 1.0,
        gamma: float | str = "scale",
        center: tuple[int, int] | None = None,
        positions: Sequence[tuple[int, int]] = (),
        max_train: int | None = None,
        max_iter: int | None = None,
        cache_size: float = 500.0,
        seed: int = 0,
    ) -> None:
        self.C = C
        self.degree = degree
        self.coef0 = coef0
        self.gamma = gamma
        self.center = center
        self.positions = positions
        self.max_train = max_train
        self.max_iter = max_iter
        self.cache_size = cache_size
        self.seed = seed

    def __repr__(self) -> str:
        return f"SVMModeClassifier(C={self.C!r}, degree={self.degree!r}, coef0={self.coef0!r})"

    def _check_params(self) -> None:
        for name in ("max_train", "max_iter"):
            value = getattr(self, name)
            if value is not None and (
                isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1
            ):
                raise ModalError(f"{name} must be a positive int or None, got {value!r}")

    def _training_rows(self, Z: np.ndarray, labels: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if self.max_train is None:
            return Z, labels
        rows = stratified_rows(labels, self.max_train, self.seed)
        return Z[rows], labels[rows]

    def fit(self, X: object, modes: object) -> SVMModeClassifier:
        """As for every mode classifier; also sets ``converged_``."""
        with warnings.catch_warnings():
            # Stopping at max_iter is what it is for; converged_ records it.
            warnings.filterwarnings("ignore", message="Solver terminated early")
            super().fit(X, modes)
        self.converged_ = svm_converged(self.estimator_, self.max_iter)
        return self

    def _make_estimator(self):
        from sklearn.pipeline import make_pipeline
        from sklearn.preprocessing import StandardScaler
        from sklearn.svm import SVC

        return make_pipeline(
            StandardScaler(),
            SVC(
                kernel="poly",
                degree=self.degree,
                coef0=self.coef0,
                gamma=self.gamma,
                C=self.C,
                max_iter=-1 if self.max_iter is None else self.max_iter,
                cache_size=self.cache_size,
                random_state=self.seed,
            ),
        )


def svm_converged(estimator: object | None, max_iter: int | None) -> bool:
    """Whether a fitted SVC (or a pipeline ending in one) stopped before `max_iter` in every pair.

    None (no estimator: a single mode) counts as converged.
    """
    if estimator is None or max_iter is None:
        return True
    svc = estimator[-1] if hasattr(estimator, "steps") else estimator
    return bool(np.all(np.asarray(svc.n_iter_) < max_iter))


class NearestNeighbourModeClassifier(_StateModeClassifier):
    """One-nearest-neighbour on the (centred) state, Euclidean distance.

    ``standardize=True`` scales each column to unit variance first; the
    paper's comparison uses the raw distance, the default. ``algorithm`` is
    scikit-learn's neighbour search; for one neighbour the k-d tree is the
    fastest here (bench/modal_baselines).
    """

    def __init__(
        self,
        center: tuple[int, int] | None = None,
        positions: Sequence[tuple[int, int]] = (),
        standardize: bool = False,
        algorithm: str = "kd_tree",
    ) -> None:
        self.center = center
        self.positions = positions
        self.standardize = standardize
        self.algorithm = algorithm

    def __repr__(self) -> str:
        return f"NearestNeighbourModeClassifier(standardize={self.standardize!r})"

    def _check_params(self) -> None:
        if self.algorithm not in ("kd_tree", "ball_tree", "brute", "auto"):
            raise ModalError(
                "algorithm must be 'kd_tree', 'ball_tree', 'brute' or 'auto', "
                f"got {self.algorithm!r}"
            )

    def _make_estimator(self):
        from sklearn.neighbors import KNeighborsClassifier
        from sklearn.pipeline import make_pipeline
        from sklearn.preprocessing import StandardScaler

        knn = KNeighborsClassifier(n_neighbors=1, algorithm=self.algorithm)
        return make_pipeline(StandardScaler(), knn) if self.standardize else knn
