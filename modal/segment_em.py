"""The EM of `modal.segment.Segmenter`, one example at a time: the hard E step,
the M step (a mode's stepwise refit), the removal of modes too small or subsumed by
another, and the search for a new mode among the noise examples.

`EMSteps` holds these steps for the Segmenter, whose state (the examples, their
residuals and labels, each mode's function) they read and update.
"""

from __future__ import annotations

import numpy as np

from modal.modesearch import merge_target, search_new_mode
from modal.regression import StepwiseFit, fit_stepwise

NOISE = -1
"""The label of an example no mode explains."""


class EMSteps:
    """The EM steps of a `Segmenter` (a mixin: the state is the Segmenter's)."""

    def _learn(self, x: np.ndarray, y: float, group: int) -> None:
        i = self._n
        self._X[i] = x
        self._y[i] = y
        self._groups[i] = group
        if i and self._groups[i - 1] == group:
            self._dynamic |= x != self._X[i - 1]
        self._labels[i] = NOISE
        self._n += 1
        self._n_noise += 1
        m = self._m
        if m:
            self._R[i, :m] = y - (x @ self._coef[:, :m] + self._intercept[:m])
        self._stale.append(i)
        for _ in range(self.max_em_iter):
            refit = self._e_step()
            if refit:
                for mode in refit:
                    self._m_step(mode)
                continue
            if self._remove_small_modes():
                continue
            if not self._new_mode():
                break

    def _e_step(self) -> set[int]:
        """Reassign the stale rows; return the modes that gained a badly fitting member."""
        n, m = self._n, self._m
        if self._fresh:
            for mode in self._fresh:
                self._R[:n, mode] = self._y[:n] - (
                    self._X[:n] @ self._coef[:, mode] + self._intercept[mode]
                )
            self._fresh.clear()
            rows = np.arange(n)
        elif len(self._stale) == 1:
            return self._e_step_row(self._stale.pop())
        elif self._stale:
            rows = np.array(self._stale)
        else:
            return set()
        self._stale.clear()
        new = self._assign(self._R[rows, :m])
        old = self._labels[rows]
        moved = new != old
        if not moved.any():
            return set()
        rows, new, old = rows[moved], new[moved], old[moved]
        self._labels[rows] = new
        self._n_noise += int(np.count_nonzero(new == NOISE)) - int(np.count_nonzero(old == NOISE))
        np.subtract.at(self._counts, old[old != NOISE], 1)
        gained = new != NOISE
        np.add.at(self._counts, new[gained], 1)
        rows, new = rows[gained], new[gained]
        bad = np.abs(self._R[rows, new]) >= self.fit_threshold
        return set(new[bad].tolist())

    def _e_step_row(self, i: int) -> set[int]:
        """`_e_step` for the one new row of an online update, without array overhead."""
        label = NOISE
        if self._m:
            top, inv2s2 = self._ll_top, self._inv2s2
            ll = [top - r * r * inv2s2 for r in self._R[i, : self._m].tolist()]
            best = max(ll)
            if best > self._ll_noise:
                floor = max(best - self._ll_tie, self._ll_noise)
                rank = self._tie_rank().tolist()
                label = min(
                    (j for j, v in enumerate(ll) if v >= floor and v > self._ll_noise),
                    key=rank.__getitem__,
                )
        old = int(self._labels[i])
        if label == old:
            return set()
        self._labels[i] = label
        if old == NOISE:
            self._n_noise -= 1
        else:
            self._counts[old] -= 1
        if label == NOISE:
            self._n_noise += 1
            return set()
        self._counts[label] += 1
        return {label} if abs(self._R[i, label]) >= self.fit_threshold else set()

    def _assign(self, R: np.ndarray) -> np.ndarray:
        """The most likely mode of each row of residuals R (rows x modes), or noise.

        Likelihoods within `tie_tolerance` of the best tie, and the tie goes to
        the mode of lowest `_tie_rank`.
        """
        if R.shape[1] == 0:
            return np.full(R.shape[0], NOISE, dtype=np.intp)
        ll = self._ll_top - R * R * self._inv2s2
        top = ll.max(axis=1, keepdims=True)
        ok = (ll >= top - self._ll_tie) & (ll > self._ll_noise)
        key = np.where(ok, self._tie_rank()[None, :], np.iinfo(np.intp).max)
        best = np.argmin(key, axis=1)
        return np.where(ok.any(axis=1), best, NOISE)

    def _tie_rank(self) -> np.ndarray:
        """Order of preference among tied modes: fewer coefficients, then (with
        `prefer_larger`) more members, then the older mode."""
        m = self._m
        order = np.arange(m)
        if self.prefer_larger:
            order = order + (self._n + 1 - self._counts[:m]) * m
        return self._ncoef[:m] * ((self._n + 2) * m) + order

    def _m_step(self, mode: int) -> None:
        members = np.flatnonzero(self._labels[: self._n] == mode)
        self._set_function(
            mode, fit_stepwise(self._X[members], self._y[members], None, self.sigma2)
        )

    def _set_function(self, mode: int, fit: StepwiseFit) -> None:
        self._coef[:, mode] = fit.coef
        self._intercept[mode] = fit.intercept
        self._ncoef[mode] = len(fit.columns)
        self._columns[mode] = fit.columns
        self._fresh.add(mode)
        self._recheck = True

    def _remove_small_modes(self) -> bool:
        m = self._m
        keep = self._counts[:m] >= self.min_mode_size
        if keep.all():
            subsumed = self._subsumed() if self._recheck and self.remove_subsumed else None
            self._recheck = False
            if subsumed is None:
                return False
            keep[subsumed] = False
        self._recheck = True
        index = np.full(m + 1, NOISE, dtype=np.intp)  # index[-1] maps noise to noise
        index[np.flatnonzero(keep)] = np.arange(int(keep.sum()))
        labels = self._labels[: self._n]
        orphans = np.flatnonzero(~keep[np.maximum(labels, 0)] & (labels != NOISE))
        self._labels[: self._n] = index[labels]
        self._n_noise += orphans.size
        kept = np.flatnonzero(keep)
        k = kept.size
        self._R[: self._n, :k] = self._R[: self._n, kept]
        self._coef[:, :k] = self._coef[:, kept]
        self._intercept[:k] = self._intercept[kept]
        self._ncoef[:k] = self._ncoef[kept]
        self._counts[:k] = self._counts[kept]
        self._counts[k:] = 0
        self._columns = [self._columns[j] for j in kept]
        self._fresh = {int(index[j]) for j in self._fresh if keep[j]}
        self._m = k
        # Orphans may fit another mode; the original leaves them in noise.
        self._stale.extend(orphans.tolist())
        return True

    def _subsumed(self) -> int | None:
        """A mode that keeps fewer than `min_mode_size` rows no other mode fits as well.

        The paper removes modes that fall below the threshold, "if the
        examples in a mode are subsumed by a more general mode". With ties
        going to fewer coefficients they never fall: the constant mode of one
        rolling block (vx' = 0.12) keeps its rows from vx' = vx, which fits
        them as well. So a mode is judged by the members only it fits; of
        several so judged, the one with fewest such rows goes (one at a time:
        two copies of one function each fit nothing alone). Checked when a
        function changed or a mode went, since otherwise it only gains rows.
        """
        m, n = self._m, self._n
        if m < 2:
            return None
        labels = self._labels[:n]
        member = labels >= 0
        rows = np.flatnonzero(member)
        own = labels[rows]
        ll = -self._R[rows, :m] ** 2 * self._inv2s2
        mine = ll[np.arange(rows.size), own]
        ll[np.arange(rows.size), own] = -np.inf
        shared = ll.max(axis=1) >= np.maximum(mine - self._ll_tie, self._ll_noise - self._ll_top)
        alone = np.bincount(own[~shared], minlength=m)
        worst = int(np.argmin(alone))
        return worst if alone[worst] < self.min_mode_size else None

    def _new_mode(self) -> bool:
        """Search the noise for a new mode; merge it into an old one or add it."""
        if self._n_noise < self._check_after:
            return False
        noise = np.flatnonzero(self._labels[: self._n] == NOISE)
        found = search_new_mode(
            self._X[noise], self._y[noise], self._rng, self._settings, self._groups[noise],
            ~self._dynamic,
        )
        size = found.potential
        if found.candidate is not None:
            rows = noise[found.candidate.rows]
            fit = found.candidate.fit
            size = int(
                np.count_nonzero(np.abs(self._y[rows] - fit.predict(self._X[rows])) < self._cover)
            )
        if found.candidate is None or size < self.min_mode_size:
            self._check_after += max(1, self.min_mode_size - size)
            return False
        self._check_after = self.min_mode_size
        n = self._n
        merge = merge_target(
            self._X[:n], self._y[:n], self._labels[:n], self._m, rows, self._cover,
            self._settings, self.merge_fraction, self._groups[:n], ~self._dynamic,
        )  # fmt: skip
        if merge is None:
            self._add_mode(fit)
        else:
            self._set_function(*merge)
        return True

    def _add_mode(self, fit: StepwiseFit) -> None:
        m = self._m
        if m == self._coef.shape[1]:
            cap = 2 * m
            self._R = grow_array(self._R, cap, axis=1)
            self._coef = grow_array(self._coef, cap, axis=1)
            self._intercept = grow_array(self._intercept, cap)
            self._ncoef = grow_array(self._ncoef, cap)
            self._counts = grow_array(self._counts, cap)
            self._counts[m:] = 0
        self._columns.append(())
        self._m = m + 1
        self._set_function(m, fit)


def grow_array(a: np.ndarray, cap: int, axis: int = 0) -> np.ndarray:
    """`a` with room for `cap` entries along `axis`, zeros after the old ones."""
    shape = list(a.shape)
    old = shape[axis]
    shape[axis] = cap
    out = np.zeros(shape, dtype=a.dtype)
    index = [slice(None)] * a.ndim
    index[axis] = slice(0, old)
    out[tuple(index)] = a
    return out
