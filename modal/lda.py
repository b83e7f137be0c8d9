"""Fisher's linear discriminant for two classes, the numeric half of the mode classifier.

The paper pairs each FOIL clause that lets through too many false positives with
an LDA on the continuous state (true vs false positives), and the whole
disjunction with one more LDA for its false negatives. The original system's
LDA projects the state vector onto Fisher's direction
``w = (S_W + ridge*I)^-1 (m_true - m_false)`` after dropping constant columns,
and labels a query with the class of the nearest projected training point.
That rule is ``decision="nearest"`` here; ``decision="midpoint"`` and
``decision="best"`` put a threshold on the projection instead.

>>> import numpy as np
>>> X = np.array([[0.0, 1.0], [0.1, 1.0], [1.0, 1.0], [1.1, 1.0]])
>>> lda = FisherLDA().fit(X, [False, False, True, True])
>>> lda.predict(np.array([[0.05, 1.0], [0.9, 1.0]])).tolist()
[False, True]
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from modal.baselines import as_state_matrix
from modal.errors import ModalError, NotFittedError

DECISIONS = ("nearest", "midpoint", "best", "sparse")


def _as_labels(y: object, n: int) -> np.ndarray:
    arr = np.asarray(y)
    if arr.ndim != 1 or arr.shape[0] != n:
        raise ModalError(f"y must be a 1-D array of {n} labels, got shape {arr.shape}")
    if arr.dtype != np.bool_:
        values = set(np.unique(arr).tolist()) if arr.size else set()
        if not values <= {0, 1}:
            raise ModalError(
                f"y must be boolean (or 0/1) for a two-class LDA, got values {sorted(values)[:5]}"
            )
        arr = arr.astype(np.bool_)
    return arr


class FisherLDA:
    """Two-class Fisher discriminant with the original system's regularisation.

    Parameters
    ----------
    decision:
        ``"nearest"`` (the original): the class of the nearest projected
        training point; on an exact tie of distances, ``False``.
        ``"midpoint"``: threshold halfway between the projected class means.
        ``"best"``: the threshold with the fewest training errors, placed
        halfway between two adjacent projected training points; among equally
        good thresholds, the one nearest to the midpoint of the projected means
        (then the higher).
        ``"sparse"``: the ``"best"`` threshold on Fisher's direction over the
        fewest columns that separate the training rows as well as all of them
        do (columns added one at a time, each the one that errs least). A
        column the classes merely differ in on average (the ball's vy where a
        wall contact is decided by vx) then stays out of the test, and a
        separable pair gets its threshold in the middle of the gap between
        the classes rather than at the midpoint of the means, which lies
        inside one class when the other spreads less.
    ridge:
        Added as ``ridge * I`` to the within-class scatter matrix (1e-10 in the
        original); with 0, a singular scatter gets the ridge -> 0 limit of the
        direction (see ``_limit_direction``).
    min_per_class:
        Fewest training examples each class must have (2 in the original).

    If every column is constant, there is nothing to project on and every
    prediction is False.

    Learned attributes: ``columns_`` (the kept, non-constant columns),
    ``coef_`` (Fisher's direction over all ``n_features_in_`` columns, zero
    on dropped ones), ``means_`` (projected means of the False and True
    classes), ``threshold_`` (threshold rules only), ``proj_false_`` and
    ``proj_true_`` (sorted projected training points of each class, nearest rule).
    """

    def __init__(
        self, decision: str = "nearest", ridge: float = 1e-10, min_per_class: int = 2
    ) -> None:
        self.decision = decision
        self.ridge = ridge
        self.min_per_class = min_per_class

    def __repr__(self) -> str:
        return (
            f"FisherLDA(decision={self.decision!r}, ridge={self.ridge!r}, "
            f"min_per_class={self.min_per_class!r})"
        )

    def fit(self, X: object, y: Sequence[bool] | np.ndarray) -> FisherLDA:
        """Learn the direction and the decision rule from ``X`` and boolean ``y``."""
        if self.decision not in DECISIONS:
            raise ModalError(f"decision must be one of {DECISIONS}, got {self.decision!r}")
        if not self.ridge >= 0:
            raise ModalError(f"ridge must be a number >= 0, got {self.ridge!r}")
        X = as_state_matrix(X, "X")
        y = _as_labels(y, X.shape[0])
        n_true = int(y.sum())
        n_false = y.shape[0] - n_true
        if min(n_true, n_false) < max(self.min_per_class, 1):
            raise ModalError(
                f"LDA needs at least {self.min_per_class} examples of each class; "
                f"got {n_true} True and {n_false} False"
            )
        self.n_features_in_ = X.shape[1]
        self.columns_ = np.flatnonzero(np.ptp(X, axis=0) > 0)
        coef = np.zeros(X.shape[1])
        if self.columns_.size:
            if self.decision == "sparse":
                self.columns_ = self._fewest_columns(X, y)
            coef[self.columns_] = self._direction(X[:, self.columns_], y)
        self.coef_ = coef
        proj = X @ coef
        self.means_ = np.array([proj[~y].mean(), proj[y].mean()])
        if self.decision == "nearest":
            self.proj_false_ = np.sort(proj[~y])
            self.proj_true_ = np.sort(proj[y])
            self._build_cells()
        elif self.decision == "midpoint":
            self.threshold_ = float(self.means_.mean())
        else:
            self.threshold_ = self._best_threshold(proj, y)
        return self

    def _errors(self, X: np.ndarray, y: np.ndarray, columns: np.ndarray) -> int:
        """Training errors of the best threshold on the direction over `columns`."""
        proj = X[:, columns] @ self._direction(X[:, columns], y)
        self.means_ = np.array([proj[~y].mean(), proj[y].mean()])
        threshold = self._best_threshold(proj, y)
        return int(((proj > threshold) != y).sum())

    def _fewest_columns(self, X: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Forward selection over `columns_`: the first set that errs no more than all."""
        every = self.columns_
        target = self._errors(X, y, every)
        chosen: list[int] = []
        while len(chosen) < len(every):
            trials = [(self._errors(X, y, np.array(sorted([*chosen, c]))), k, c)
                      for k, c in enumerate(every.tolist()) if c not in chosen]
            errors, _, best = min(trials)
            chosen.append(best)
            if errors <= target:
                break
        return np.array(sorted(chosen), dtype=np.int64)

    def _direction(self, Xk: np.ndarray, y: np.ndarray) -> np.ndarray:
        m_true = Xk[y].mean(axis=0)
        m_false = Xk[~y].mean(axis=0)
        centred = np.where(y[:, None], Xk - m_true, Xk - m_false)
        scatter = centred.T @ centred
        delta = m_true - m_false
        if self.ridge > 0:
            scatter[np.diag_indices_from(scatter)] += self.ridge
            try:
                return np.linalg.solve(scatter, delta)
            except np.linalg.LinAlgError:
                pass
        return _limit_direction(scatter, delta)

    def _build_cells(self) -> None:
        # In one dimension the nearest-point rule is a lookup: the nearest
        # training point changes only at midpoints between adjacent distinct
        # projections, so prediction is one searchsorted into those midpoints.
        values = np.concatenate((self.proj_false_, self.proj_true_))
        labels = np.concatenate(
            (np.zeros(self.proj_false_.size, bool), np.ones(self.proj_true_.size, bool))
        )
        unique, inverse = np.unique(values, return_inverse=True)
        # A value shared by both classes is a tie, and ties go to False.
        any_false = np.zeros(unique.size, bool)
        any_false[inverse[~labels]] = True
        self._cell_labels = ~any_false
        self._bounds = (unique[1:] + unique[:-1]) / 2

    def _best_threshold(self, proj: np.ndarray, y: np.ndarray) -> float:
        order = np.argsort(proj, kind="stable")
        p, lab = proj[order], y[order]
        # Cutting after position i calls p[:i+1] False and the rest True.
        errors_left = np.cumsum(lab)
        errors_right = (~lab).sum() - np.cumsum(~lab)
        errors = errors_left + errors_right
        distinct = np.flatnonzero(p[1:] > p[:-1])
        cuts = (p[distinct] + p[distinct + 1]) / 2
        cut_errors = errors[distinct]
        # Thresholds beyond either end call everything True or everything False.
        spread = max(p[-1] - p[0], 1.0)
        candidates = np.concatenate(([p[0] - spread], cuts, [p[-1] + spread]))
        candidate_errors = np.concatenate(([(~lab).sum()], cut_errors, [lab.sum()]))
        good = candidates[candidate_errors == candidate_errors.min()]
        # Nearest to the midpoint of the means; then the higher one, as ties go to False.
        chosen = good[np.lexsort((-good, np.abs(good - self.means_.mean())))[0]]
        return float(chosen)

    def to_dict(self) -> dict:
        """The fitted classifier as JSON-ready plain data (floats round-trip exactly)."""
        self._check_fitted()
        state = {
            "decision": self.decision,
            "ridge": self.ridge,
            "min_per_class": self.min_per_class,
            "n_features_in": self.n_features_in_,
            "columns": self.columns_.tolist(),
            "coef": self.coef_.tolist(),
            "means": self.means_.tolist(),
        }
        if self.decision == "nearest":
            state["proj_false"] = self.proj_false_.tolist()
            state["proj_true"] = self.proj_true_.tolist()
        else:
            state["threshold"] = self.threshold_
        return state

    @classmethod
    def from_dict(cls, state: dict) -> FisherLDA:
        """Rebuild a classifier saved by :meth:`to_dict`."""
        try:
            lda = cls(state["decision"], state["ridge"], state["min_per_class"])
            if lda.decision not in DECISIONS:
                raise ValueError(f"unknown decision {lda.decision!r}")
            lda.n_features_in_ = int(state["n_features_in"])
            lda.columns_ = np.asarray(state["columns"], dtype=np.int64)
            lda.coef_ = np.asarray(state["coef"], dtype=np.float64)
            lda.means_ = np.asarray(state["means"], dtype=np.float64)
            if lda.coef_.shape != (lda.n_features_in_,) or lda.means_.shape != (2,):
                raise ValueError("coef/means have the wrong length")
            if lda.decision == "nearest":
                lda.proj_false_ = np.sort(np.asarray(state["proj_false"], dtype=np.float64))
                lda.proj_true_ = np.sort(np.asarray(state["proj_true"], dtype=np.float64))
                if lda.proj_false_.ndim != 1 or not (lda.proj_false_.size and lda.proj_true_.size):
                    raise ValueError("projected training points are missing")
                lda._build_cells()
            else:
                lda.threshold_ = float(state["threshold"])
        except (KeyError, TypeError, ValueError) as exc:
            raise ModalError(f"not a saved FisherLDA: {exc!r}") from None
        return lda

    def _check_fitted(self) -> None:
        if not hasattr(self, "coef_"):
            raise NotFittedError("this FisherLDA is not fitted yet: call fit(X, y) first")

    def transform(self, X: object) -> np.ndarray:
        """Project each row of ``X`` onto Fisher's direction (one number per row)."""
        self._check_fitted()
        return as_state_matrix(X, "X", self.n_features_in_) @ self.coef_

    def decision_function(self, X: object) -> np.ndarray:
        """Positive where the row is classified True.

        Threshold rules: projection minus threshold. Nearest rule: distance to
        the nearest False training point minus distance to the nearest True one.
        """
        proj = self.transform(X)
        if self.decision == "nearest":
            return _nearest_distance(self.proj_false_, proj) - _nearest_distance(
                self.proj_true_, proj
            )
        return proj - self.threshold_

    def predict(self, X: object) -> np.ndarray:
        """Boolean class of each row of ``X`` (``decision_function(X) > 0``).

        A query exactly halfway between two training projections of different
        classes takes the class of the lower one.
        """
        proj = self.transform(X)
        if self.decision == "nearest":
            return self._cell_labels[np.searchsorted(self._bounds, proj)]
        return proj - self.threshold_ > 0


def _nearest_distance(sorted_points: np.ndarray, queries: np.ndarray) -> np.ndarray:
    idx = np.searchsorted(sorted_points, queries)
    right = sorted_points[np.minimum(idx, sorted_points.size - 1)]
    left = sorted_points[np.maximum(idx - 1, 0)]
    return np.minimum(np.abs(queries - left), np.abs(right - queries))


def _limit_direction(scatter: np.ndarray, delta: np.ndarray) -> np.ndarray:
    """The direction of ``(scatter + r*I)^-1 delta`` as r -> 0, for a singular scatter.

    Where the class means differ along a direction in which neither class
    varies, that direction alone separates them and dominates the limit;
    otherwise the limit is the pseudo-inverse solution.
    """
    values, vectors = np.linalg.eigh(scatter)
    null = values <= 1e-12 * max(values.max(), 0.0)
    along_null = vectors[:, null] @ (vectors[:, null].T @ delta)
    if np.linalg.norm(along_null) > 1e-9 * np.linalg.norm(delta):
        return along_null
    keep = ~null
    return vectors[:, keep] @ ((vectors[:, keep].T @ delta) / values[keep])
