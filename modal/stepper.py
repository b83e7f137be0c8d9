"""One fitted `ModalModel` as `modal.Dynamics` rolls it out: its modes as one
coefficient matrix, and its clauses' coverage cached by fact set."""

from __future__ import annotations

import numpy as np


class Stepper:
    """One fitted `ModalModel` as a rollout applies it: the mode functions as one
    coefficient matrix, and the clauses' coverage cached by fact set.

    The facts of a rolled-out scene repeat a few neighbourhoods, so the FOIL
    side of the classifier runs once per distinct fact set; the LDAs and the
    vote run on every step.
    """

    def __init__(self, model) -> None:
        self.focus = model.focus
        self.k = model.k
        self.target_column = model.target_column_
        self.columns = np.asarray(model.feature_columns_, dtype=np.int64)
        self.lda_columns = np.asarray(model.lda_columns_, dtype=np.int64)
        self.n_modes = len(model.modes_)
        if self.n_modes:
            self.coef = np.stack([m.coef_ for m in model.modes_], axis=1)
            self.intercept = np.array([m.intercept_ for m in model.modes_])
        self.classifier = model.classifier_
        self.clauses = [] if self.classifier is None else self.classifier.clauses()
        # Fact set (its rows' bytes) -> row of `table`, the clauses' coverage.
        self.index: dict[bytes, int] = {}
        self.table = np.zeros((0, len(self.clauses)), dtype=bool)

    def predict(self, Z: np.ndarray, facts: list, keys: list[bytes]) -> np.ndarray:
        """The target's next values; `keys[i]` identifies the fact set `facts[i]`."""
        out = Z[:, self.target_column].copy()
        if not self.n_modes:
            return out
        if self.classifier is None:
            modes = np.zeros(len(Z), dtype=np.int64)
        else:
            covered = self._coverage(facts, keys)
            modes = self.classifier.vote(Z[:, self.lda_columns], covered)["modes"]
        known = modes < self.n_modes
        if known.all():
            return np.einsum("ij,ji->i", Z[:, self.columns], self.coef[:, modes]) + (
                self.intercept[modes])
        rows, picked = np.flatnonzero(known), modes[known]
        out[rows] = np.einsum("ij,ji->i", Z[rows][:, self.columns], self.coef[:, picked]) + (
            self.intercept[picked])
        return out

    def _coverage(self, facts: list, keys: list[bytes]) -> np.ndarray:
        """(rows, clauses) coverage, looked up by fact set: `table[index[key]]`."""
        from modal.classifier import FactPatterns, clause_coverage

        index = self.index
        ids = [index.get(key, -1) for key in keys]
        if -1 in ids:
            missing: dict[bytes, int] = {}
            for i, (key, known) in enumerate(zip(keys, ids, strict=True)):
                if known < 0:
                    missing.setdefault(key, i)
            patterns = FactPatterns([facts[i] for i in missing.values()])
            covered = clause_coverage(self.clauses, patterns, self.focus)[patterns.row]
            index.update((key, len(self.table) + j) for j, key in enumerate(missing))
            self.table = np.concatenate([self.table, covered])
            ids = [index[key] for key in keys]
        return self.table[ids]
