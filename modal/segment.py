"""Segmentation of examples (x, y) into linear modes by online EM.

The learner of the paper's "Segmentation Problem": every example starts in
a noise mode of constant likelihood; EM alternates a hard E step (each
example to its most likely mode) and an M step (stepwise regression of a
mode that gained a badly fitting member); modes too small are removed, and
new modes are found by a second search among the noise examples, each first
offered as a merge to every existing mode.

>>> import numpy as np
>>> rng = np.random.default_rng(1)
>>> X = rng.uniform(-1, 1, size=(200, 3))
>>> y = np.where(X[:, 0] > 0, 2.0 * X[:, 1], -0.5 * X[:, 2] + 0.25)
>>> seg = Segmenter(feature_names=["a", "b", "c"], target_name="z").fit(X, y)
>>> sorted(m.equation(tol=1e-12) for m in seg.modes_)
['z = -0.5*c + 0.25', 'z = 2*b']
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from foilkit.estimator import Estimator
from modal.equations import Mode
from modal.errors import ModalError, NotFittedError
from modal.modesearch import SearchSettings
from modal.regression import check_data, check_rows
from modal.segment_em import NOISE, EMSteps, grow_array

_METHODS = ("subset", "ransac")


class Segmenter(EMSteps, Estimator):
    """Online EM segmentation into linear modes (Xu & Laird's learner).

    Hyper-parameters (numeric defaults are the original system's; the search
    and the tie rule default to the improvements measured in
    bench/results/segment.md, and `search="subset", prefer_larger=False`
    restores the original):

    - `noise_probability`: constant likelihood of the noise mode (1e-4).
    - `sigma2`: variance of the Gaussian likelihood of a linear mode, and the
      sigma^2 of Mallows' Cp in stepwise regression (1e-10).
    - `epsilon`: a linear mode's likelihood is (1 - epsilon) * N(y; f(x), sigma2).
    - `fit_threshold`: an example fits a mode when |residual| < this (1e-4).
    - `min_mode_size`: examples needed to create a mode; smaller modes are
      removed (40).
    - `max_em_iter`: EM iterations after each new example (50).
    - `search`: "ransac" (the later thesis version, default) or "subset" (the
      original's reweighted subset search, which needs all of (columns + 1)
      random seeds from one mode and so fails on a mixed noise pool).
    - `search_restarts`, `search_inner_iter`: subset-search seeds and
      reweighting rounds (10, 10); `ransac_sample`, `ransac_max_iter` (6, 1000)
      as in the thesis, and `ransac_min_sample` (3): samples of every size
      from it to `ransac_sample` are drawn in turn (6 gives the thesis' RANSAC).
    - `merge_fraction`: a merged function must cover the old mode plus this
      share of the new one (0.9).
    - `tie_tolerance`: likelihoods within this relative difference tie, and
      the tie goes to the mode with fewer coefficients (1e-3, as the original).
    - `prefer_larger`: among tied modes with as many coefficients, the one
      with more members wins (True); False keeps the original's order (the
      older mode). With True a mode that only duplicates part of a general
      one loses its members to it and is removed; with False it keeps them.
    - `remove_subsumed`: a mode is removed when fewer than `min_mode_size` of
      its members are fitted by no other mode as well (True); False removes
      only modes with fewer members, as the original, where a constant mode
      keeps the tied rows of a more general one for good.
    - `seed`: the random stream of the mode search.
    - `feature_names`, `target_name`: for printing modes.
    - `progress`: a tqdm bar for calls of 5,000 rows or more (only on a terminal).

    Where this differs from the original: subsumed modes are removed (see
    `remove_subsumed`); with `groups` a new or merged mode's function of a
    static column must predict episodes it was not fitted on; a new or merged mode is judged by
    the rows it fits within both the threshold and the radius where it
    out-bids the noise mode (6.3e-5 with the defaults), since only those will
    join it (otherwise the same mode is found again after every example);
    members of a removed mode are re-assigned to the remaining modes rather
    than left in noise. The search for a new mode runs when the noise holds
    `check_after` examples (from 40); a failed search raises it by the
    shortfall, a success resets it to 40, as in the original.

    After `fit` / `partial_fit`: `modes_` (tuple of `Mode`), `labels_` (mode
    index per training row, -1 for noise), `n_features_in_`, `n_examples_`.
    Mode indices are positions in `modes_`; removing a mode renumbers the
    later ones, so labels are only meaningful with the `modes_` of the same
    moment.
    """

    param_error = ModalError

    def __init__(
        self,
        *,
        noise_probability: float = 1e-4,
        sigma2: float = 1e-10,
        epsilon: float = 1e-3,
        fit_threshold: float = 1e-4,
        min_mode_size: int = 40,
        max_em_iter: int = 50,
        search: str = "ransac",
        search_restarts: int = 10,
        search_inner_iter: int = 10,
        ransac_sample: int = 6,
        ransac_min_sample: int = 3,
        ransac_max_iter: int = 1000,
        merge_fraction: float = 0.9,
        tie_tolerance: float = 1e-3,
        prefer_larger: bool = True,
        remove_subsumed: bool = True,
        seed: int = 0,
        feature_names: Sequence[str] | None = None,
        target_name: str = "y",
        progress: bool = True,
    ) -> None:
        self.noise_probability = noise_probability
        self.sigma2 = sigma2
        self.epsilon = epsilon
        self.fit_threshold = fit_threshold
        self.min_mode_size = min_mode_size
        self.max_em_iter = max_em_iter
        self.search = search
        self.search_restarts = search_restarts
        self.search_inner_iter = search_inner_iter
        self.ransac_sample = ransac_sample
        self.ransac_min_sample = ransac_min_sample
        self.ransac_max_iter = ransac_max_iter
        self.merge_fraction = merge_fraction
        self.tie_tolerance = tie_tolerance
        self.prefer_larger = prefer_larger
        self.remove_subsumed = remove_subsumed
        self.seed = seed
        self.feature_names = feature_names
        self.target_name = target_name
        self.progress = progress

    # ----------------------------------------------------------------- API

    def fit(self, X: object, y: object, groups: object = None) -> Segmenter:
        """Learn from scratch by feeding the rows of (X, y) one at a time, in order.

        Identical to `partial_fit` on a fresh estimator, row by row or in any
        chunks: the online algorithm is the batch algorithm.
        """
        self._reset()
        return self.partial_fit(X, y, groups)

    def partial_fit(self, X: object, y: object, groups: object = None) -> Segmenter:
        """Add one or more examples (one row, or a 2-D block and a 1-D y) and run EM
        after each, as the paper trains.

        `groups` labels each row's training episode (integers; rows of one
        episode share a label): a new or merged mode's function that uses a
        column which never changed within an episode (a static object's pose)
        must then fit rows of episodes it was not fitted on
        (`modal.modesearch.held_out_cover`). Without it every row is an
        episode of its own.
        """
        X, y = check_data(X, y)
        if not hasattr(self, "_n"):
            self._reset()
        if self._d is None:
            self._start(X.shape[1])
        else:
            check_rows(X, self._d)
        groups = self._check_groups(groups, X.shape[0])
        self._reserve(X.shape[0])
        bar = None
        if self.progress and X.shape[0] >= 5000:
            from tqdm import tqdm

            bar = tqdm(total=X.shape[0], desc="segment", unit="ex", disable=None, leave=False)
        for i in range(X.shape[0]):
            self._learn(X[i], float(y[i]), int(groups[i]))
            if bar is not None and i % 1000 == 999:
                bar.update(1000)
        if bar is not None:
            bar.close()
        self._snapshot = None
        return self

    @property
    def modes_(self) -> tuple[Mode, ...]:
        self._check_fitted()
        if self._snapshot is None:
            names = self._names()
            labels = self._labels[: self._n]
            self._snapshot = tuple(
                Mode(
                    coef_=_frozen(self._coef[:, m].copy()),
                    intercept_=float(self._intercept[m]),
                    columns_=self._columns[m],
                    members_=_frozen(np.flatnonzero(labels == m)),
                    feature_names=names,
                    target_name=self.target_name,
                )
                for m in range(self._m)
            )
        return self._snapshot

    @property
    def labels_(self) -> np.ndarray:
        self._check_fitted()
        return self._labels[: self._n].copy()

    @property
    def n_features_in_(self) -> int:
        self._check_fitted()
        return self._d

    @property
    def n_examples_(self) -> int:
        self._check_fitted()
        return self._n

    def predict(self, X: object, labels: object, *, on_noise: str = "nan") -> np.ndarray:
        """Apply mode `labels[i]` to row `X[i]`.

        A label of -1 (noise) has no function: its prediction is NaN, or with
        `on_noise="raise"` a ModalError naming the row. When no mode has been
        learned at all (for instance fewer than `min_mode_size` examples), any
        call raises ModalError saying so, rather than inventing a value.
        """
        X = self._check_X(X)
        if on_noise not in ("nan", "raise"):
            raise ModalError(f"on_noise must be 'nan' or 'raise', got {on_noise!r}")
        if self._m == 0:
            raise ModalError(
                f"no modes learned: all {self._n} training examples are noise "
                f"(a mode needs {self.min_mode_size} examples one linear function fits)"
            )
        labels = np.asarray(labels)
        if labels.shape != (X.shape[0],) or not np.issubdtype(labels.dtype, np.integer):
            raise ModalError(
                f"labels must be {X.shape[0]} integers (one per row), got shape {labels.shape} "
                f"of {labels.dtype}"
            )
        bad = np.flatnonzero((labels < NOISE) | (labels >= self._m))
        if bad.size:
            raise ModalError(
                f"label {labels[bad[0]]} in row {bad[0]} is not a mode (modes 0..{self._m - 1},"
                " -1 for noise)"
            )
        noise = np.flatnonzero(labels == NOISE)
        if noise.size and on_noise == "raise":
            raise ModalError(
                f"row {noise[0]} is labelled noise (-1), which has no function"
                + (f" ({noise.size - 1} more such rows)" if noise.size > 1 else "")
            )
        out = np.full(X.shape[0], np.nan)
        known = labels != NOISE
        coef = self._coef[:, labels[known]]
        out[known] = np.einsum("ij,ji->i", X[known], coef) + self._intercept[labels[known]]
        return out

    def residuals(self, X: object, y: object) -> np.ndarray:
        """y - f_m(x) for every row and every mode: shape (rows, modes)."""
        self._check_fitted()
        X, y = check_data(X, y)
        X = self._check_X(X)
        return y[:, None] - (X @ self._coef[:, : self._m] + self._intercept[: self._m])

    def true_modes(self, X: object, y: object, *, threshold: float | None = None) -> np.ndarray:
        """The mode with the lowest |error| for each row (ties to fewer coefficients).

        Rows no mode fits within `threshold` (default `fit_threshold`; pass
        `np.inf` to always choose) get -1.
        """
        err = np.abs(self.residuals(X, y))
        limit = self.fit_threshold if threshold is None else threshold
        if err.shape[1] == 0:
            return np.full(err.shape[0], NOISE)
        # Errors this close are rounding, not a preference between modes.
        near = err <= err.min(axis=1, keepdims=True) + 1e-12
        key = np.where(near, self._tie_rank()[None, :], np.inf)
        best = np.argmin(key, axis=1)
        return np.where(err[np.arange(err.shape[0]), best] < limit, best, NOISE)

    # ------------------------------------------------------- state and input

    def _reset(self) -> None:
        self._check_params()
        self._d: int | None = None
        self._n = 0
        self._m = 0
        self._rng = np.random.default_rng(self.seed)
        self._check_after = self.min_mode_size
        self._snapshot: tuple[Mode, ...] | None = None
        self._fresh: set[int] = set()
        self._stale: list[int] = []
        self._recheck = False
        sigma = math.sqrt(self.sigma2)
        self._ll_top = math.log1p(-self.epsilon) - math.log(sigma * math.sqrt(2.0 * math.pi))
        self._ll_noise = math.log(self.noise_probability)
        self._ll_tie = math.log1p(self.tie_tolerance)
        self._inv2s2 = 1.0 / (2.0 * self.sigma2)
        # The |residual| below which a mode out-bids the noise mode. A new or
        # merged mode is judged by the rows it covers within this and the fit
        # threshold: rows it only fits to the threshold would stay in noise,
        # and the same mode would be found again and again.
        gap = self._ll_top - self._ll_noise
        self._cover = min(
            self.fit_threshold, math.sqrt(2.0 * self.sigma2 * gap) if gap > 0 else 0.0
        )
        self._settings = SearchSettings(
            method=self.search,
            threshold=self.fit_threshold,
            min_size=self.min_mode_size,
            sigma2=self.sigma2,
            restarts=self.search_restarts,
            inner_iter=self.search_inner_iter,
            ransac_sample=self.ransac_sample,
            ransac_min_sample=self.ransac_min_sample,
            ransac_max_iter=self.ransac_max_iter,
        )

    def _start(self, d: int) -> None:
        if self.feature_names is not None and len(self.feature_names) != d:
            raise ModalError(
                f"feature_names has {len(self.feature_names)} names but X has {d} columns"
            )
        self._d = d
        cap, mcap = 1024, 8
        self._X = np.empty((cap, d))
        self._y = np.empty(cap)
        self._groups = np.empty(cap, dtype=np.int64)
        # Columns that changed between two rows of one episode: a function of
        # only these cannot be a per-episode offset.
        self._dynamic = np.zeros(d, dtype=bool)
        self._labels = np.full(cap, NOISE, dtype=np.intp)
        self._R = np.empty((cap, mcap))
        self._coef = np.zeros((d, mcap))
        self._intercept = np.zeros(mcap)
        self._ncoef = np.zeros(mcap, dtype=np.intp)
        self._columns: list[tuple[int, ...]] = []
        self._counts = np.zeros(mcap, dtype=np.intp)
        self._n_noise = 0

    def _check_params(self) -> None:
        if self.search not in _METHODS:
            raise ModalError(f"search must be one of {_METHODS}, got {self.search!r}")
        for name in ("noise_probability", "sigma2", "fit_threshold"):
            if not getattr(self, name) > 0:
                raise ModalError(f"{name} must be positive, got {getattr(self, name)!r}")
        if not 0 <= self.epsilon < 1:
            raise ModalError(f"epsilon must be in [0, 1), got {self.epsilon!r}")
        if self.min_mode_size < 2 or self.max_em_iter < 1:
            raise ModalError("min_mode_size must be at least 2 and max_em_iter at least 1")

    def _check_fitted(self) -> None:
        if getattr(self, "_d", None) is None:
            raise NotFittedError("this Segmenter is not fitted yet: call fit or partial_fit first")

    def _check_X(self, X: object) -> np.ndarray:
        self._check_fitted()
        return check_rows(X, self._d)

    def _check_groups(self, groups: object, n: int) -> np.ndarray:
        if groups is None:
            # Labels below every given one, one per row, never shared.
            return -1 - np.arange(self._n, self._n + n, dtype=np.int64)
        try:
            groups = np.asarray(groups, dtype=np.int64).reshape(-1)
        except (TypeError, ValueError) as err:
            raise ModalError(f"groups must be integers, one per row: {err}") from None
        if groups.shape != (n,):
            raise ModalError(f"groups has {groups.size} labels but X has {n} rows")
        if (groups < 0).any():
            raise ModalError("groups must be non-negative integers")
        return groups

    def _names(self) -> tuple[str, ...]:
        if self.feature_names is not None:
            return tuple(self.feature_names)
        return tuple(f"x{j}" for j in range(self._d))

    def _reserve(self, extra: int) -> None:
        need = self._n + extra
        if need <= self._X.shape[0]:
            return
        cap = max(need, 2 * self._X.shape[0])
        self._X = grow_array(self._X, cap)
        self._y = grow_array(self._y, cap)
        self._groups = grow_array(self._groups, cap)
        self._R = grow_array(self._R, cap)
        labels = np.full(cap, NOISE, dtype=np.intp)
        labels[: self._n] = self._labels[: self._n]
        self._labels = labels


def trajectory_episodes(current: np.ndarray, target: np.ndarray, first: int = 0,
                        previous: float | None = None) -> np.ndarray:
    """`groups` for rows of trajectories in training order: a row whose value (`current`,
    the modeled column) is the row before's next value (`target`) continues that row's
    episode; the others start a new one. Labels count from `first`; `previous` is the next
    value of the row before the first, whose episode (`first - 1`) the first row may continue.

        >>> trajectory_episodes(np.array([1.0, 2.0, 5.0, 6.0]), np.array([2.0, 3.0, 6.0, 7.0]))
        array([0, 0, 1, 1])
    """
    before = np.concatenate([[np.nan if previous is None else previous], target[:-1]])
    return first - 1 + np.cumsum(current != before)


def _frozen(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a
