"""A `ModalModel`'s mode classifier kept in step with its modes: trained afresh, or
revised pair by pair when the modes change (`update="revise"`)."""

from __future__ import annotations

import numpy as np

from modal.classifier import FactPatterns, ModeClassifier

CLASSIFIER_PARAMS = ("max_body", "prune_split", "max_fp_rate", "min_accuracy", "mdl",
                     "lda_fp_rate", "lda_fn_rate", "decision", "ridge", "cascade")
"""The ModalModel hyper-parameters that are its classifier's."""


class ClassifierTraining:
    """`ModalModel`'s classifier upkeep (a mixin: the rows, facts and modes are the model's)."""

    def _classes(self) -> tuple[np.ndarray, np.ndarray]:
        """The state rows and each row's class: its mode, the noise class (numbered
        after the modes) or -1."""
        labels = self.labels_.copy()
        m = len(self.modes_)
        noise = labels < 0
        if self.classify_noise and noise.sum() >= self.min_mode_size:
            labels[noise] = m
        if len(self._X) > 1:
            self._X = [np.vstack(self._X)]
        return self._X[0], labels

    def _revise_classifier(self, old: tuple, new: tuple) -> None:
        import dataclasses

        X, labels = self._classes()
        if len(np.unique(labels[labels >= 0])) < 2:
            self.classifier_ = None
            return
        # A class is known by its mode's function; the noise class comes after the modes.
        old_ids, where = [*old, "noise"], {sig: i for i, sig in enumerate([*new, "noise"])}
        kept = {}
        for rule in self.classifier_.pairs_:
            a, b = where.get(old_ids[rule.positive]), where.get(old_ids[rule.negative])
            if a is not None and b is not None:
                kept[a, b] = dataclasses.replace(rule, positive=a, negative=b)
        self.classifier_.revise(X[:, self.lda_columns_], self._patterns(), labels, kept)

    def _patterns(self) -> FactPatterns:
        """The training rows' facts as `FactPatterns`, extended with the rows added since."""
        patterns = getattr(self, "_fact_patterns", None)
        if patterns is None or len(patterns.row) > len(self._facts):
            patterns = FactPatterns(self._facts)
        elif len(patterns.row) < len(self._facts):
            patterns.extend(self._facts[len(patterns.row):])
        self._fact_patterns = patterns
        return patterns

    def _train_classifier(self) -> None:
        X, labels = self._classes()
        if len(np.unique(labels[labels >= 0])) < 2:
            self.classifier_ = None
            return
        clf = ModeClassifier(
            **{name: getattr(self, name) for name in CLASSIFIER_PARAMS},
            seed=self.seed,
            progress=self.progress,
        )
        cols = self.lda_columns_
        self.classifier_ = clf.fit(X[:, cols], self._patterns(), labels, self.focus,
                                   [self.feature_names_[j] for j in cols])
