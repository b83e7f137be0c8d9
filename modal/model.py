"""`ModalModel`: the paper's learner of one continuous dimension, as users hold it.

It segments examples `(state s, next value r)` into linear modes (EM,
`modal.segment.Segmenter`), learns which mode governs a step from the
step's spatial facts and state (`modal.classifier.ModeClassifier`), and
predicts by classifying the mode and applying its function (the paper's
"Prediction"). `print(model)` is Table 1 plus the rules that select each mode::

    from spatial import physics
    p = physics.protocol()                   # 120 training and 120 test blocks
    model = ModalModel("ball.vy").fit(p.train)
    print(model)                             # mode 0: vy' = -0.81*vy  (7237 examples) ...
    model.predict(p.test)                    # one next vy per test step
    print(model.explain(p.test.states[:1]))  # which rule fired

Inputs, for `fit`, `partial_fit`, `predict`, `predict_mode` and `explain`:
a `spatial.physics.Dataset` (the target is read from its next states); an
iterable of `spatial.Scene`s (for `fit`: of `(scene, next value)` pairs); or
a state array `X` (rows in the order of `layout`) with `y` for fitting and
`facts=` one fact set per row (computed from `layout=` when not given).
"""

from __future__ import annotations

import os
from collections.abc import Sequence

import numpy as np

from foilkit.estimator import Estimator
from modal.baselines import as_state_matrix
from modal.classifier import FactPatterns, ModeClassifier
from modal.equations import short_label
from modal.errors import ModalError, NotFittedError
from modal.model_classifier import CLASSIFIER_PARAMS, ClassifierTraining
from modal.model_input import (  # dataset_facts: imported from here by dynamics and bench
    check_facts,
    check_length,
    columns,
    dataset_facts,  # noqa: F401
    few,
    read_input,
    split_target,
    state_names,
)
from modal.model_text import ModelText
from modal.modelfile import ModelFile
from modal.segment import Segmenter, trajectory_episodes

UPDATES = ("revise", "retrain")

_SEGMENTER = ("min_mode_size", "fit_threshold", "sigma2", "noise_probability", "search")


class ModalModel(ClassifierTraining, ModelText, ModelFile, Estimator):
    """A piecewise-linear model of `target` ("object.property") at the next step.

    Hyper-parameters:

    - `target`: the modeled object and property, e.g. "ball.vx"; the object
      is the focus of the spatial facts and the head argument of the clauses.
    - `features`: the columns the modes' regressions may use: "state" (the
      whole state vector, the paper's choice, which the reproduction uses:
      stepwise selection by Mallows' Cp keeps only the columns that matter,
      and on the protocol's 120 blocks it finds Table 1, see
      bench/results/reproduce.md; the segmenter is told each row's episode,
      a trajectory in which one row's next value is the next row's value, and
      refuses functions that tell episodes apart by a static object's pose),
      "properties" (every object's non-pose
      properties, e.g. the velocities: our shortcut, the default, for small
      data sets: on a few short blocks a static object's pose still tells
      blocks apart and the whole state fits per-block constants) or a list
      of column labels such as ["ball.vx", "ball.vy"].
    - `lda_features`: the columns the LDAs see, same choices ("properties"
      by default: on the physics room the paper's "state" lets the LDAs
      latch on to absolute positions; see bench/results/modal_model.md).
    - `k`: nearest objects that give relational facts when none touches the
      focus (1, the original's).
    - segmentation (see `Segmenter`; defaults are the original's):
      `min_mode_size` (40), `fit_threshold` (1e-4), `sigma2` (1e-10),
      `noise_probability` (1e-4), `search`.
    - classification (see `ModeClassifier`): `max_body` (5), `prune_split`
      (0.25), `max_fp_rate` (0.5; the original's 0.1 drops the contact
      clauses a bounce's separating step shares), `min_accuracy` (0.5) of a
      FOIL clause, `mdl` (False), `lda_fp_rate`, `lda_fn_rate` (0.01), `decision`
      ("nearest"), `ridge` (1e-10), `cascade` ("next").
    - `classify_noise`: with at least `min_mode_size` noise examples the
      noise is a class of its own; where it wins, no mode applies.
    - `update`: how `partial_fit` brings the classifier up to date. "revise"
      (the default): after every call, each pair of modes whose functions did
      not change keeps its rule, revised on all examples
      (`ModeClassifier.revise`: clauses re-checked, specialised or added,
      LDAs refitted); pairs with a new or changed mode are learned afresh.
      "retrain": every pair is learned afresh, when the modes changed or the
      labelled examples grew by `retrain_fraction` (0.25).
    - `seed`, `progress`.

    Learned: `modes_` (tuple of `modal.segment.Mode`), `mode_sizes_`,
    `classifier_` (None with fewer than two classes), `layout_` (or None),
    `feature_names_` (state column labels), `n_features_in_`,
    `feature_columns_` and `lda_columns_` (the state columns the modes'
    functions and the LDAs read), `target_column_`, `n_examples_`, `labels_`
    (training rows, -1 noise).
    After each prediction `last_fallback_` marks the rows where no mode
    applied and the prediction is the no-change value.
    """

    param_error = ModalError

    def __init__(
        self,
        target: str = "ball.vx",
        *,
        features: str | Sequence[str] = "properties",
        lda_features: str | Sequence[str] = "properties",
        k: int = 1,
        min_mode_size: int = 40,
        fit_threshold: float = 1e-4,
        sigma2: float = 1e-10,
        noise_probability: float = 1e-4,
        search: str = "ransac",
        max_body: int = 5,
        prune_split: float = 0.25,
        max_fp_rate: float | None = 0.5,
        min_accuracy: float = 0.5,
        mdl: bool = False,
        lda_fp_rate: float = 0.01,
        lda_fn_rate: float = 0.01,
        decision: str = "nearest",
        ridge: float = 1e-10,
        cascade: str = "next",
        classify_noise: bool = True,
        update: str = "revise",
        retrain_fraction: float = 0.25,
        seed: int = 0,
        progress: bool = False,
    ) -> None:
        self.target = target
        self.features = features
        self.lda_features = lda_features
        self.k = k
        self.min_mode_size = min_mode_size
        self.fit_threshold = fit_threshold
        self.sigma2 = sigma2
        self.noise_probability = noise_probability
        self.search = search
        self.max_body = max_body
        self.prune_split = prune_split
        self.max_fp_rate = max_fp_rate
        self.min_accuracy = min_accuracy
        self.mdl = mdl
        self.lda_fp_rate = lda_fp_rate
        self.lda_fn_rate = lda_fn_rate
        self.decision = decision
        self.ridge = ridge
        self.cascade = cascade
        self.classify_noise = classify_noise
        self.update = update
        self.retrain_fraction = retrain_fraction
        self.seed = seed
        self.progress = progress

    @property
    def focus(self) -> str:
        return split_target(self.target)[0]

    # -- learning ------------------------------------------------------------------

    def fit(self, data: object, y: object = None, *, facts: Sequence[object] | None = None,
            layout: object = None, feature_names: Sequence[str] | None = None) -> ModalModel:
        """Learn from scratch (segment every example in order, then classify).

        Plain arrays need the column labels, from `layout` or `feature_names`
        (which must include the target, e.g. "ball.vx").
        """
        for name in ("_segmenter", "classifier_", "_trained", "_loaded", "_fact_patterns"):
            self.__dict__.pop(name, None)
        return self.partial_fit(data, y, facts=facts, layout=layout, feature_names=feature_names)

    def partial_fit(self, data: object, y: object = None, *,
                    facts: Sequence[object] | None = None, layout: object = None,
                    feature_names: Sequence[str] | None = None) -> ModalModel:
        """Add examples online: EM on each, then revise the classifier (see `update`)."""
        if getattr(self, "_loaded", False):
            self._resume()
        X, target, row_facts, lay = self._read(data, y, facts, layout, fitting=True)
        check_length(row_facts, X)
        first = not hasattr(self, "_segmenter")
        if first:
            self._start(X.shape[1], lay, feature_names)
        else:
            X = as_state_matrix(X, "X", self.n_features_in_)
        check_facts(FactPatterns(row_facts), self.layout_, self.focus)
        self._segmenter.partial_fit(X[:, self.feature_columns_], target, self._episodes(X, target))
        self._X.append(X)
        self._y.append(target)
        self._facts.extend(row_facts)
        self._refresh()
        return self

    def _start(self, d: int, layout: object, feature_names: Sequence[str] | None) -> None:
        self._check_params()
        self.layout_ = layout
        names = state_names(layout, d, feature_names)
        self.feature_names_ = names
        self.n_features_in_ = d
        obj, prop = split_target(self.target)
        label = f"{obj}.{prop}"
        if label not in names:
            raise ModalError(f"target {self.target!r} is not a column of the state ({few(names)})")
        self.target_column_ = names.index(label)
        self.feature_columns_ = columns(self.features, layout, names, "features")
        self.lda_columns_ = columns(self.lda_features, layout, names, "lda_features")
        self._segmenter = self._new_segmenter()
        self._episode_end = None
        self._X, self._y, self._facts = [], [], []
        self._trained = None
        self.classifier_ = None

    def _episodes(self, X: np.ndarray, target: np.ndarray) -> np.ndarray:
        """Each row's training episode, for the segmenter: a row whose target value is
        the row before's next value continues that row's trajectory (the first row
        of a call continues the last of the call before)."""
        last = getattr(self, "_episode_end", None)
        if not target.size:
            return np.zeros(0, dtype=np.int64)
        labels = trajectory_episodes(X[:, self.target_column_], target,
                                     0 if last is None else last[0] + 1,
                                     None if last is None else last[1])
        self._episode_end = (int(labels[-1]), float(target[-1]))
        return labels

    def _new_segmenter(self) -> Segmenter:
        obj = self.focus
        names = self.feature_names_
        return Segmenter(
            **{name: getattr(self, name) for name in _SEGMENTER},
            seed=self.seed,
            feature_names=[short_label(names[j], obj) for j in self.feature_columns_],
            target_name=f"{short_label(self.target, obj)}'",
            progress=self.progress,
        )

    def _resume(self) -> None:
        """Make a loaded model learn on: replay its saved training rows through a new
        segmenter (online EM is the batch algorithm, so it ends where the saved one
        did) and keep the saved classifier to revise."""
        rows = getattr(self, "_training", None)
        if rows is None:
            raise ModalError(
                "this model was loaded from a file saved without its training examples "
                "(save_training=False, or an older file): it predicts, but cannot learn "
                "further; fit a new model"
            )
        X, y, facts = rows
        self._episode_end = None
        segmenter = self._new_segmenter().fit(
            X[:, self.feature_columns_], y, self._episodes(X, y)
        )
        same = len(segmenter.modes_) == len(self.modes_) and all(
            a.columns_ == b.columns_ and np.array_equal(a.coef_, b.coef_)
            and a.intercept_ == b.intercept_
            for a, b in zip(segmenter.modes_, self.modes_, strict=True)
        )
        if not same:
            raise ModalError("the saved training examples do not give the saved modes: the "
                             "file was changed, or saved by another version")
        self._segmenter = segmenter
        self._X, self._y, self._facts = [X], [y], list(facts)
        self._loaded = False
        del self._training
        self._refresh_state()
        signature = self._signature()
        self._trained = (signature, int((self.labels_ >= 0).sum()))

    def _refresh_state(self) -> None:
        seg = self._segmenter
        self.n_examples_ = seg.n_examples_
        self.labels_ = seg.labels_
        self.modes_ = seg.modes_
        self.mode_sizes_ = np.array([m.members_.size for m in self.modes_], dtype=np.int64)

    def _signature(self) -> tuple:
        return tuple((m.columns_, m.coef_.tobytes(), m.intercept_) for m in self.modes_)

    def _refresh(self) -> None:
        self._refresh_state()
        signature = self._signature()
        labelled = int((self.labels_ >= 0).sum())
        trained = self._trained
        if trained is not None and self.update == "revise" and self.classifier_ is not None:
            if trained[0] != signature or labelled != trained[1]:
                self._revise_classifier(trained[0], signature)
                self._trained = (signature, labelled)
            return
        if trained is not None and trained[0] == signature and labelled < trained[1] * (
            1 + self.retrain_fraction
        ):
            return
        self._train_classifier()
        self._trained = (signature, labelled)

    # -- predicting ----------------------------------------------------------------

    def _check_fitted(self) -> None:
        if not hasattr(self, "modes_"):
            raise NotFittedError("this ModalModel is not fitted yet: call fit or partial_fit first")

    def _decide(self, data: object, facts, layout) -> tuple[np.ndarray, np.ndarray, list, dict]:
        self._check_fitted()
        X, _, row_facts, _ = self._read(data, None, facts, layout, fitting=False)
        check_length(row_facts, X)
        X = as_state_matrix(X, "X", self.n_features_in_)
        patterns = FactPatterns(row_facts)
        check_facts(patterns, self.layout_, self.focus)
        m = len(self.modes_)
        if self.classifier_ is not None:
            details = self.classifier_.decide(X[:, self.lda_columns_], patterns)
            modes = details["modes"]
        else:
            details = None
            modes = np.full(X.shape[0], 0 if m else -1, dtype=np.int64)
        modes = np.where(modes >= m, -1, modes)
        return X, modes, row_facts, details

    def predict_mode(self, data: object, *, facts: Sequence[object] | None = None,
                     layout: object = None) -> np.ndarray:
        """The mode of each row (an index into `modes_`), -1 where no mode applies."""
        return self._decide(data, facts, layout)[1]

    def predict(self, data: object, *, facts: Sequence[object] | None = None,
                layout: object = None, return_flags: bool = False
                ) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
        """The target's next value for each row: the classified mode's function.

        Where no mode applies (no modes learned, or the noise class won) the
        prediction is the current value (no change), flagged in
        `last_fallback_`; with `return_flags=True` the flags are returned too.
        """
        X, modes, _, _ = self._decide(data, facts, layout)
        out = X[:, self.target_column_].copy()
        if self.modes_:
            coef = np.stack([mode.coef_ for mode in self.modes_], axis=1)
            intercept = np.array([mode.intercept_ for mode in self.modes_])
            known = modes >= 0
            Z = X[known][:, self.feature_columns_]
            out[known] = np.einsum("ij,ji->i", Z, coef[:, modes[known]]) + intercept[modes[known]]
        self.last_fallback_ = modes < 0
        return (out, self.last_fallback_.copy()) if return_flags else out

    # -- input ---------------------------------------------------------------------

    def _check_params(self) -> None:
        split_target(self.target)
        if isinstance(self.k, bool) or not isinstance(self.k, int) or self.k < 0:
            raise ModalError(f"k must be an int >= 0, got {self.k!r}")
        if self.update not in UPDATES:
            raise ModalError(f"update must be one of {UPDATES}, got {self.update!r}")
        if not (isinstance(self.retrain_fraction, int | float) and self.retrain_fraction >= 0):
            raise ModalError(f"retrain_fraction must be >= 0, got {self.retrain_fraction!r}")
        ModeClassifier(**{name: getattr(self, name) for name in CLASSIFIER_PARAMS})._check_params()

    def _read(self, data, y, facts, layout, *, fitting: bool):
        """(X, target or None, facts per row, layout): see `modal.model_input.read_input`."""
        return read_input(self, data, y, facts, layout, fitting=fitting)


def load_model(path: str | os.PathLike) -> ModalModel:
    """`ModalModel.load(path)`: read a model file; ModalError if it is missing, not JSON
    or not a model."""
    return ModalModel.load(path)
