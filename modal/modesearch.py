"""Finding one new linear mode among the noise examples.

The segmenter's second EM: the noise examples are explained by a noise
function plus a single linear function, and that function is kept only if it
fits enough of them within the accuracy threshold. Three ways, as in the
paper's system: the constant-y shortcut, the original's robust subset search
(reweighted stepwise regression from random seeds), and RANSAC as in the
later thesis version.

A function found here, or shared by a merge, must also predict the examples
of training episodes (`groups`) it was not fitted on (`held_out_cover`).
Within an episode a static object's coordinates are constant, so where a
function's rows come from a few episodes those columns act as per-episode
offsets: noise-free rows make the offsets look significant to Mallows' Cp,
and one function then fits rows of different modes exactly, mode by episode.
Such a function fails on the episode it was not fitted on.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from modal.regression import COLLINEAR_TOL, StepwiseFit, fit_stepwise

# Weights of the robust subset search: min(_MAX_WEIGHT, |err|^_POWER).
_MAX_WEIGHT = 1e9
_POWER = -3.0
# The reweighting has converged when no residual moves by more than this.
_SAME = 1e-12
# RANSAC keeps sampling until a missed mode is this unlikely (or the cap).
_RANSAC_MISS = 0.01
# RANSAC scores draws in batches of at most _BATCH, and at most
# _SCORE_CELLS (rows x draws) residuals at a time.
_BATCH = 512
_SCORE_CELLS = 2_000_000


@dataclass(frozen=True)
class SearchSettings:
    """The hyper-parameters of the search, copied from the Segmenter."""

    method: str  # "subset" (the original) or "ransac" (the thesis)
    threshold: float  # an example fits when |residual| < threshold
    min_size: int  # examples a new mode needs
    sigma2: float  # noise variance for Mallows' Cp
    restarts: int = 10
    inner_iter: int = 10
    min_subset: int = 10
    cv_folds: int = 5
    ransac_sample: int = 6
    ransac_min_sample: int = 3
    ransac_max_iter: int = 1000
    group_folds: int = 5
    held_out_share: float = 0.9


@dataclass(frozen=True, eq=False)
class Candidate:
    """A function and the searched rows it fits within the threshold."""

    rows: np.ndarray
    fit: StepwiseFit


@dataclass(frozen=True, eq=False)
class SearchOutcome:
    """`candidate` is None when nothing big enough was found; `potential` is
    the size of the largest fitting subset seen, which sets how much more
    noise to wait for before searching again."""

    candidate: Candidate | None
    potential: int


def search_new_mode(
    X: np.ndarray,
    y: np.ndarray,
    rng: np.random.Generator,
    s: SearchSettings,
    groups: np.ndarray | None = None,
    static: np.ndarray | None = None,
) -> SearchOutcome:
    """Look for one linear function fitting at least `s.min_size` rows of (X, y).

    With `groups` (an episode label per row) a function that uses a `static`
    column (one that never changed within an episode) must also fit
    `s.held_out_share` of its rows out of fold (`held_out_cover`); RANSAC
    looks on past a candidate that does not. (Not all of them: two bounces of
    one episode may be all that shows a slope, which the other episodes'
    rows, a ball at rest, then cannot predict.)
    """
    n, d = X.shape
    values, counts = np.unique(y, return_counts=True)
    top = int(np.argmax(counts))
    potential = int(counts[top])
    if potential >= s.min_size:
        rows = np.flatnonzero(y == values[top])
        fit = StepwiseFit(np.zeros(d), float(values[top]), (), 0.0, 2.0 - rows.size)
        return SearchOutcome(Candidate(rows, fit), potential)

    def accept(rows: np.ndarray) -> Candidate | None:
        fit = fit_stepwise(X[rows], y[rows], None, s.sigma2)
        covered = np.flatnonzero(np.abs(y - fit.predict(X)) < s.threshold)
        if covered.size < s.min_size:
            return None
        if _episodic(fit, groups, static) and held_out_cover(
            X[covered], y[covered], groups[covered], fit.columns, s.threshold, s
        ) < s.held_out_share * covered.size:
            return None
        return Candidate(covered, fit)

    if s.method == "ransac":
        found, size = ransac_subset(X, y, rng, s, accept)
    else:
        rows, size = linear_subset(X, y, rng, s)
        found = None if rows is None else accept(rows)
    potential = max(potential, size)
    return SearchOutcome(found, potential)


def _episodic(fit: StepwiseFit, groups: np.ndarray | None, static: np.ndarray | None) -> bool:
    """Whether `fit` uses a column that may only tell episodes apart (None: any may)."""
    if groups is None or not fit.columns:
        return False
    return static is None or bool(static[list(fit.columns)].any())


def held_out_cover(
    X: np.ndarray,
    y: np.ndarray,
    groups: np.ndarray,
    columns: tuple[int, ...],
    cover: float,
    s: SearchSettings,
) -> int:
    """Rows a function of `columns` fits within `cover` when fitted without their episode.

    The episodes are dealt round-robin (in order of their labels) to
    `s.group_folds` folds; each fold is predicted by least squares on the
    same columns over the others. The columns stay those chosen on all the
    rows: a fold of two bounces cannot choose between vx and vy, but it can
    say whether vy's slope holds for the episodes left out, and an offset
    that tells episodes apart holds for none. With a single episode nothing
    is held out and every row counts.
    """
    labels, rank = np.unique(groups, return_inverse=True)
    k = min(s.group_folds, labels.size)
    if k < 2:
        return int(y.size)
    A = np.column_stack([X[:, list(columns)], np.ones(y.size)])
    fold = rank % k
    covered = 0
    for f in range(k):
        test = fold == f
        coef = np.linalg.lstsq(A[~test], y[~test], rcond=None)[0]
        covered += int(np.count_nonzero(np.abs(y[test] - A[test] @ coef) < cover))
    return covered


def merge_target(
    X: np.ndarray,
    y: np.ndarray,
    labels: np.ndarray,
    n_modes: int,
    rows: np.ndarray,
    cover: float,
    s: SearchSettings,
    fraction: float,
    groups: np.ndarray | None = None,
    static: np.ndarray | None = None,
) -> tuple[int, StepwiseFit] | None:
    """The first existing mode that one function can share with the new mode's `rows`.

    For each mode in turn, stepwise regression over its members and `rows`
    together must fit, with |residual| < `cover`, at least the mode's size
    plus `fraction` of the new rows; with `groups`, a function of a `static`
    column must do so out of fold as well (`held_out_cover`). Returns (mode,
    shared function) or None.
    """
    for mode in range(n_modes):
        members = np.flatnonzero(labels == mode)
        union = np.concatenate([members, rows])
        fit = fit_stepwise(X[union], y[union], None, s.sigma2)
        covered = np.count_nonzero(np.abs(y[union] - fit.predict(X[union])) < cover)
        need = members.size + fraction * rows.size
        if covered < need:
            continue
        if _episodic(fit, groups, static) and held_out_cover(
            X[union], y[union], groups[union], fit.columns, cover, s
        ) < need:
            continue
        return mode, fit
    return None


def linear_subset(
    X: np.ndarray, y: np.ndarray, rng: np.random.Generator, s: SearchSettings
) -> tuple[np.ndarray | None, int]:
    """The original's search: restarts of reweighted regression from random seeds.

    A subset that is linear but too small is set aside, so later restarts
    look among the remaining rows. Returns the rows of the first subset with
    at least `min_size` members (or None) and the largest valid size seen.
    """
    remaining = np.arange(X.shape[0])
    largest = 0
    for _ in range(s.restarts):
        sub = reweighted_subset(X[remaining], y[remaining], rng, s)
        if sub.size < s.min_subset:
            continue
        if cross_validated_mae(X[remaining[sub]], y[remaining[sub]], rng, s) > s.threshold:
            continue
        largest = max(largest, int(sub.size))
        if sub.size >= s.min_size:
            return remaining[sub], largest
        remaining = np.delete(remaining, sub)
        if remaining.size < s.min_size:
            break
    return None, largest


def reweighted_subset(
    X: np.ndarray, y: np.ndarray, rng: np.random.Generator, s: SearchSettings
) -> np.ndarray:
    """One restart: fit (non-constant columns + 1) random rows, then refit
    all rows with weights min(1e9, |err|^-3) until the residuals settle; the
    rows within the threshold are the subset."""
    n = X.shape[0]
    rank = int(np.count_nonzero(X.max(axis=0) > X.min(axis=0))) + 1
    w = np.zeros(n)
    w[rng.choice(n, size=min(rank, n), replace=False)] = 1.0
    err = np.full(n, np.inf)
    for it in range(s.inner_iter):
        fit = fit_stepwise(X, y, w, s.sigma2)
        old, err = err, np.abs(y - fit.predict(X))
        if err.max() <= s.threshold:
            break
        if it > 0 and np.max(np.abs(err - old)) < _SAME:
            break
        with np.errstate(divide="ignore"):
            w = np.minimum(_MAX_WEIGHT, err**_POWER)
    return np.flatnonzero(err < s.threshold)


def cross_validated_mae(
    X: np.ndarray, y: np.ndarray, rng: np.random.Generator, s: SearchSettings
) -> float:
    """Mean absolute error of stepwise regression over `cv_folds` random folds."""
    n = X.shape[0]
    folds = np.array_split(rng.permutation(n), min(s.cv_folds, n))
    total = 0.0
    for test in folds:
        train = np.ones(n, dtype=bool)
        train[test] = False
        fit = fit_stepwise(X[train], y[train], None, s.sigma2)
        total += float(np.abs(y[test] - fit.predict(X[test])).sum())
    return total / n


def ransac_subset(
    X: np.ndarray,
    y: np.ndarray,
    rng: np.random.Generator,
    s: SearchSettings,
    accept: Callable[[np.ndarray], Candidate | None],
) -> tuple[Candidate | None, int]:
    """RANSAC with stepwise regression on small random samples.

    Samples have `ransac_sample` rows (the thesis: 6), or, when
    `ransac_min_sample` is smaller, every size from it up to `ransac_sample`
    in turn: a mode of one or two columns is then caught by samples of 3 or 4
    rows, which are pure far more often among many outliers. The number of
    draws adapts to the best inlier fraction seen (capped at
    `ransac_max_iter`); the first inlier set of `min_size` rows that
    `accept` turns into a candidate ends the search (one it refuses, a
    mixture of episodes, does not). Draws are fitted and scored in vectorised
    batches, in draw order. Returns the candidate (or None) and the size of
    the largest inlier set seen short of `min_size` (a refused one sets how
    much more noise to wait for no more than a failed draw does).
    """
    n = X.shape[0]
    k = min(s.ransac_sample, n)
    sizes = range(min(max(2, s.ransac_min_sample), k), k + 1)
    best = np.array([], dtype=np.intp)
    draws = ransac_draws(k, k, n, s.ransac_max_iter)
    done = 0
    batch = max(16, min(_BATCH, _SCORE_CELLS // max(n, 1)))
    while done < draws:
        per_size = -(-min(batch, draws - done) // len(sizes))
        for size in sizes:
            done += per_size
            samples = _draw_samples(rng, n, size, per_size)
            coef, intercept = batched_stepwise(X[samples], y[samples], s.sigma2)
            fits = np.abs(y[:, None] - (X @ coef.T + intercept)) <= s.threshold
            counts = fits.sum(axis=0)
            for b in np.flatnonzero(counts > best.size):
                # In draw order, as the one-at-a-time loop would see them.
                if counts[b] <= best.size:
                    continue
                inliers = np.flatnonzero(fits[:, b])
                if inliers.size < s.min_size:
                    best = inliers
                    continue
                found = accept(inliers)
                if found is not None:
                    return found, int(found.rows.size)
        draws = min(draws, max(done, ransac_draws(max(best.size, k), k, n, s.ransac_max_iter)))
    return None, int(best.size)


def _draw_samples(rng: np.random.Generator, n: int, k: int, count: int) -> np.ndarray:
    """`count` samples of `k` distinct rows out of `n`, one sample per row."""
    samples = rng.integers(0, n, size=(count, k))
    ordered = np.sort(samples, axis=1)
    distinct = np.all(ordered[:, 1:] != ordered[:, :-1], axis=1)
    # A repeated row makes a degenerate sample; replace it with one that is not.
    for b in np.flatnonzero(~distinct):
        samples[b] = rng.choice(n, size=k, replace=False)
    return samples


def batched_stepwise(
    Xs: np.ndarray, ys: np.ndarray, sigma2: float
) -> tuple[np.ndarray, np.ndarray]:
    """Forward stepwise regression (as `fit_stepwise`) of many small samples at once.

    `Xs` is (samples, rows, columns), `ys` (samples, rows); returns the
    coefficients (samples, columns), exactly zero on unused columns, and
    the intercepts.
    """
    B, k, d = Xs.shape
    xbar = Xs.mean(axis=1)
    ybar = ys.mean(axis=1)
    usable = Xs.max(axis=1) > Xs.min(axis=1)
    Z = (Xs - xbar[:, None, :]) * usable[:, None, :]
    r = ys - ybar[:, None]
    scale2 = np.einsum("bkd,bkd->bd", Z, Z) * COLLINEAR_TOL**2
    rss = np.einsum("bk,bk->b", r, r)
    params = np.ones(B)
    cp = rss / sigma2 - k + 2 * params
    chosen = np.zeros((B, d), dtype=bool)
    active = np.ones(B, dtype=bool)
    rows = np.arange(B)
    picks, betas, projections = [], [], []  # per step: column, q.r and q.Z of every sample
    for _ in range(min(d, k - 1)):
        zz = np.einsum("bkd,bkd->bd", Z, Z)
        open_ = usable & ~chosen & (zz > scale2)
        zr = np.einsum("bkd,bk->bd", Z, r)
        gain = np.where(open_, zr * zr / np.where(open_, zz, 1.0), -np.inf)
        j = np.argmax(gain, axis=1)
        g = gain[rows, j]
        accept = active & np.isfinite(g) & ((rss - g) / sigma2 - k + 2 * (params + 1) < cp)
        if not accept.any():
            break
        q = Z[rows, :, j] / np.sqrt(np.where(accept, zz[rows, j], 1.0))[:, None]
        q[~accept] = 0.0
        qz = np.einsum("bk,bkd->bd", q, Z)
        beta = np.einsum("bk,bk->b", q, r)
        r = r - q * beta[:, None]
        Z = Z - q[:, :, None] * qz[:, None, :]
        chosen[rows[accept], j[accept]] = True
        picks.append(np.where(accept, j, -1))
        betas.append(beta)
        projections.append(qz)
        params += accept
        rss = np.einsum("bk,bk->b", r, r)
        cp = np.where(accept, rss / sigma2 - k + 2 * params, cp)
        active &= accept
    # Back-substitution in the Gram-Schmidt R, all samples at once; a sample
    # that stopped early has pick -1 and a zero step from there on.
    coef = np.zeros((B, d))
    for i in range(len(picks) - 1, -1, -1):
        took = picks[i] >= 0
        col = np.maximum(picks[i], 0)
        later = np.einsum("bd,bd->b", projections[i], coef)  # coef[col] is still 0
        diag = np.where(took, projections[i][rows, col], 1.0)
        coef[rows[took], col[took]] = ((betas[i] - later) / diag)[took]
    intercept = ybar - np.einsum("bd,bd->b", xbar, coef)
    return coef, intercept


def ransac_draws(inliers: int, sample: int, n: int, cap: int) -> int:
    """Draws needed to see one all-inlier sample with probability 1 - 1%."""
    q = (inliers / n) ** sample
    if q >= 1.0:
        return 1
    log_miss = math.log1p(-q)
    if log_miss == 0.0:
        return cap
    return min(cap, int(math.log(_RANSAC_MISS) / log_miss) + 1)
