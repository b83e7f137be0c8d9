"""Baselines a practitioner would pick, and the spatial facts as 0/1 columns for them.

The paper's baselines see only the continuous state. A fair comparison also
gives the usual learners the very facts the modal model classifies on:
`FactEncoder` turns each step's spatial facts into one 0/1 column per ground
fact (`intersect(ball,floor)`, ...) seen in training. With them:

- `FactLinearRegression`: least squares on facts × (1, vx, vy), one linear
  function of the velocities per fact, summed (without facts: one global
  linear function);
- `BoostedChange`: scikit-learn's `HistGradientBoostingRegressor` on the
  state (and facts) predicting the change v' - v;
- `TunedModeClassifier`: an RBF SVM with balanced class weights, or a
  k-nearest-neighbour vote, with C, gamma or k chosen by grouped
  cross-validation over the training blocks.

scikit-learn (the `ml` extra) is imported only when a learner is fitted.

>>> from foilkit import Atom, Const
>>> touch = [Atom("intersect", (Const("b"), Const("f")))]
>>> enc = FactEncoder().fit([touch, []])
>>> enc.columns_, enc.transform([[], touch]).tolist()
(('intersect(b,f)',), [[0.0], [1.0]])
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence

import numpy as np

from modal.baseline_classifiers import stratified_rows, svm_converged
from modal.baselines import as_state_matrix
from modal.errors import ModalError, NotFittedError


class FactEncoder:
    """Spatial facts as columns: one 0/1 column per ground fact seen by `fit`.

    A fact never seen in training gets no column (a model could not have
    learned anything about it). Learned: `columns_` (the facts as text, sorted).
    """

    def fit(self, facts: Sequence[object]) -> FactEncoder:
        from modal.classifier import FactPatterns

        patterns = FactPatterns(facts)
        seen = {fact for pattern in patterns.patterns for fact in pattern}
        self._index = {fact: j for j, fact in enumerate(sorted(seen, key=_text))}
        self.columns_ = tuple(_text(f) for f in sorted(seen, key=_text))
        return self

    def transform(self, facts: Sequence[object]) -> np.ndarray:
        """(rows, columns) float 0/1: does row i hold fact j?"""
        from modal.classifier import FactPatterns

        if not hasattr(self, "columns_"):
            raise NotFittedError("this FactEncoder is not fitted yet: call fit first")
        patterns = FactPatterns(facts)
        table = np.zeros((len(patterns.patterns), len(self.columns_)))
        for p, pattern in enumerate(patterns.patterns):
            cols = [self._index[f] for f in pattern if f in self._index]
            table[p, cols] = 1.0
        return table[patterns.row]

    def fit_transform(self, facts: Sequence[object]) -> np.ndarray:
        return self.fit(facts).transform(facts)


def _text(fact: tuple[str, tuple]) -> str:
    pred, args = fact
    return f"{pred}({','.join(map(str, args))})"


def _joined(X: object, F: object | None, name: str = "X") -> np.ndarray:
    X = as_state_matrix(X, name)
    if F is None:
        return X
    F = as_state_matrix(F, "F")
    if F.shape[0] != X.shape[0]:
        raise ModalError(f"F has {F.shape[0]} rows but {name} has {X.shape[0]}")
    return np.hstack([X, F])


class FactLinearRegression:
    """Least squares on facts × (1, x[columns]): a linear function of `columns` per fact.

    The design holds 1, the `columns` of X, each fact column F_j, and each
    product F_j · X[:, c]; `ridge` (relative to each column's scale) keeps
    facts seen in few rows from blowing up. With F None it is one global
    linear regression on `columns`. `y` may have several columns.
    """

    def __init__(self, columns: Sequence[int], ridge: float = 1e-8) -> None:
        self.columns = columns
        self.ridge = ridge

    def _design(self, X: np.ndarray, F: np.ndarray | None) -> np.ndarray:
        V = X[:, list(self.columns)]
        parts = [np.ones((X.shape[0], 1)), V]
        if F is not None:
            parts.append(F)
            parts.extend(F * V[:, [c]] for c in range(V.shape[1]))
        return np.hstack(parts)

    def fit(self, X: object, y: object, F: object | None = None) -> FactLinearRegression:
        X = as_state_matrix(X)
        cols = list(self.columns)
        if not cols or any(not 0 <= c < X.shape[1] for c in cols):
            raise ModalError(f"columns {self.columns!r} must index the {X.shape[1]} state columns")
        F = None if F is None else as_state_matrix(F, "F")
        self.n_facts_ = 0 if F is None else F.shape[1]
        Z = self._design(X, F)
        y = np.asarray(y, dtype=np.float64)
        if y.shape[0] != X.shape[0]:
            raise ModalError(f"y has {y.shape[0]} rows but X has {X.shape[0]}")
        scale = np.sqrt((Z * Z).mean(axis=0))
        scale[scale == 0] = 1.0
        Zs = Z / scale
        # Least squares on [Zs; sqrt(ridge n) I] by SVD, not the normal equations: those
        # square the conditioning, and the answer then depends on BLAS's thread count.
        k = Zs.shape[1]
        A = np.vstack([Zs, np.sqrt(self.ridge * len(Zs)) * np.eye(k)])
        b = np.concatenate([y, np.zeros((k, *y.shape[1:]))])
        sol = np.linalg.lstsq(A, b, rcond=None)[0]
        self.coef_ = sol / (scale if y.ndim == 1 else scale[:, None])
        return self

    def predict(self, X: object, F: object | None = None) -> np.ndarray:
        if not hasattr(self, "coef_"):
            raise NotFittedError("this FactLinearRegression is not fitted yet: call fit first")
        F = None if F is None else as_state_matrix(F, "F")
        if (0 if F is None else F.shape[1]) != self.n_facts_:
            raise ModalError(f"F must have the {self.n_facts_} fact columns of fit")
        return self._design(as_state_matrix(X), F) @ self.coef_


class BoostedChange:
    """`HistGradientBoostingRegressor` on [X, F] predicting y - X[:, offset_column].

    Gradient boosting on the raw state (and facts, when given) is the
    off-the-shelf regressor a practitioner reaches for; predicting the change
    lets it start from "no change". scikit-learn's defaults (early stopping on
    a tenth of the rows for large data). It runs on one thread: OpenMP's
    waiting threads cost more CPU than they save on a shared machine.
    """

    def __init__(self, offset_column: int, max_iter: int = 100, seed: int = 0) -> None:
        self.offset_column = offset_column
        self.max_iter = max_iter
        self.seed = seed

    def fit(self, X: object, y: object, F: object | None = None) -> BoostedChange:
        from sklearn.ensemble import HistGradientBoostingRegressor
        from threadpoolctl import threadpool_limits

        Z = _joined(X, F)
        if not 0 <= self.offset_column < Z.shape[1]:
            raise ModalError(f"offset_column {self.offset_column!r} is not a state column")
        y = np.asarray(y, dtype=np.float64).reshape(-1)
        if y.shape[0] != Z.shape[0]:
            raise ModalError(f"y has {y.shape[0]} values but X has {Z.shape[0]} rows")
        with threadpool_limits(1, user_api="openmp"):
            self.estimator_ = HistGradientBoostingRegressor(
                max_iter=self.max_iter, random_state=self.seed
            ).fit(Z, y - Z[:, self.offset_column])
        self.n_features_in_ = Z.shape[1]
        return self

    def predict(self, X: object, F: object | None = None) -> np.ndarray:
        if not hasattr(self, "estimator_"):
            raise NotFittedError("this BoostedChange is not fitted yet: call fit first")
        Z = _joined(X, F)
        if Z.shape[1] != self.n_features_in_:
            raise ModalError(f"X (and F) must have the {self.n_features_in_} columns of fit")
        from threadpoolctl import threadpool_limits

        with threadpool_limits(1, user_api="openmp"):
            return self.estimator_.predict(Z) + Z[:, self.offset_column]


KINDS = ("rbf", "knn")


class TunedModeClassifier:
    """A mode classifier tuned as a practitioner would: grouped cross-validation.

    `kind` "rbf": standardised columns, `SVC(kernel="rbf",
    class_weight="balanced")`, C in `C_grid` and gamma in `gamma_grid`
    (multiples of scikit-learn's "scale"); "knn": standardised columns,
    distance-weighted k nearest neighbours, k in `k_grid`. Tuned by
    `folds`-fold cross-validation over `groups` (the training blocks, so a
    block is never both fitted and scored) on at most `max_train` rows
    (seeded stratified sample), scored by balanced accuracy; then refitted on
    those rows. Where no fold trains on two modes (or there is one group), the
    first grid point is fitted untuned and `best_params_` is None. `max_iter`
    caps each SVM solver's iterations per pair of modes (None: no cap);
    `converged_` says whether the refitted SVM stopped before it.
    """

    def __init__(self, kind: str = "rbf", C_grid: Sequence[float] = (1.0, 10.0, 100.0),
                 gamma_grid: Sequence[float] = (1.0, 10.0), k_grid: Sequence[int] = (1, 3, 5, 9),
                 folds: int = 3, max_train: int = 6000, max_iter: int | None = None,
                 seed: int = 0) -> None:
        self.kind = kind
        self.C_grid = C_grid
        self.gamma_grid = gamma_grid
        self.k_grid = k_grid
        self.folds = folds
        self.max_train = max_train
        self.max_iter = max_iter
        self.seed = seed

    def fit(self, X: object, modes: object, groups: object, F: object | None = None
            ) -> TunedModeClassifier:
        from sklearn.model_selection import GridSearchCV, GroupKFold
        from sklearn.neighbors import KNeighborsClassifier
        from sklearn.pipeline import Pipeline
        from sklearn.preprocessing import StandardScaler
        from sklearn.svm import SVC

        if self.kind not in KINDS:
            raise ModalError(f"kind must be one of {KINDS}, not {self.kind!r}")
        Z = _joined(X, F)
        labels = np.asarray(modes)
        groups = np.asarray(groups)
        if labels.shape != (Z.shape[0],) or groups.shape != (Z.shape[0],):
            raise ModalError(f"modes and groups must hold one value per row ({Z.shape[0]})")
        self.n_features_in_ = Z.shape[1]
        self.classes_ = np.unique(labels)
        self.converged_ = True
        rows = stratified_rows(labels, self.max_train, self.seed)
        Z, labels, groups = Z[rows], labels[rows], groups[rows]
        if self.classes_.size == 1:
            self.estimator_ = None
            return self
        if self.kind == "rbf":
            scale = 1.0 / Z.shape[1]  # "scale" on standardised columns
            pipe = Pipeline([("scale", StandardScaler()),
                             ("clf", SVC(kernel="rbf", class_weight="balanced",
                                         max_iter=-1 if self.max_iter is None else self.max_iter,
                                         random_state=self.seed))])
            grid = {"clf__C": list(self.C_grid),
                    "clf__gamma": [g * scale for g in self.gamma_grid]}
        else:
            pipe = Pipeline([("scale", StandardScaler()),
                             ("clf", KNeighborsClassifier(weights="distance"))])
            grid = {"clf__n_neighbors": [k for k in self.k_grid if k <= Z.shape[0]] or [1]}
        n_groups = len(np.unique(groups))
        cv = GroupKFold(min(self.folds, max(n_groups, 2)))
        # Early on a curve every fold may train on one mode only (two blocks, one mode
        # each): nothing can be tuned, so the first grid point is fitted on all rows.
        if n_groups < 2 or not any(np.unique(labels[train]).size > 1
                                   for train, _ in cv.split(Z, labels, groups)):
            pipe.set_params(**{k: v[0] for k, v in grid.items()})
            with warnings.catch_warnings():
                warnings.filterwarnings("ignore", message="Solver terminated early")
                self.estimator_ = pipe.fit(Z, labels)
            self.best_params_ = None
        else:
            search = GridSearchCV(pipe, grid, cv=cv,
                                  scoring="balanced_accuracy", n_jobs=1, error_score=0.0)
            with np.errstate(all="ignore"), warnings.catch_warnings():
                # A fold may hold one mode only; its fits fail and score 0 (error_score).
                # A fit stopped at max_iter scores as it is; converged_ records the refit.
                warnings.simplefilter("ignore")
                search.fit(Z, labels, groups=groups)
            self.estimator_ = search.best_estimator_
            self.best_params_ = {k.removeprefix("clf__"): v
                                 for k, v in search.best_params_.items()}
        if self.kind == "rbf":
            self.converged_ = svm_converged(self.estimator_, self.max_iter)
        return self

    def predict(self, X: object, F: object | None = None) -> np.ndarray:
        if not hasattr(self, "classes_"):
            raise NotFittedError("this TunedModeClassifier is not fitted yet: call fit first")
        Z = _joined(X, F)
        if Z.shape[1] != self.n_features_in_:
            raise ModalError(f"X (and F) must have the {self.n_features_in_} columns of fit")
        if self.estimator_ is None:
            return np.full(Z.shape[0], self.classes_[0])
        return self.estimator_.predict(Z)
