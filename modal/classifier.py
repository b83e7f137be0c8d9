"""The mode classifier: FOIL clauses over spatial facts, LDA on the state, one against one.

For every pair of modes a binary classifier is learned (the paper's
"Classification Problem"): FOIL finds a disjunction of clauses over each
example's facts (one interpretation per example, the head's argument is the
modeled object), the positives being one mode's examples and the negatives
the other's. A clause that lets through more false positives than
`lda_fp_rate` gets a Fisher LDA on the continuous state, trained on its true
vs false positives; when the disjunction misses more than `lda_fn_rate` of
the positives, a last LDA separates its true from its false negatives.
Figure 4's waterfall decides each pair; pairs vote; ties go to the lower mode.

Of each pair, the mode with fewer training examples is the positive side (ties:
the lower index), so the clauses describe the rarer situation, usually a
contact, and the other mode is "otherwise".

    >>> import numpy as np
    >>> from foilkit import Atom, Const
    >>> touch = [Atom("ball", (Const("b"),)), Atom("floor", (Const("f"),)),
    ...          Atom("intersect", (Const("b"), Const("f")))]
    >>> free = touch[:2]
    >>> facts = [touch] * 6 + [free] * 12
    >>> X = np.arange(18.0).reshape(-1, 1)
    >>> modes = np.array([1] * 6 + [0] * 12)
    >>> clf = ModeClassifier().fit(X, facts, modes, focus="b")
    >>> print(clf.pairs_[0].describe())
    mode 1 vs mode 0: mode 1 when intersect(A,B)
    >>> clf.predict(X[:1], [free]).tolist()
    [0]
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from foilkit import Clause
from foilkit.errors import FoilkitError
from foilkit.estimator import Estimator
from foilkit.progress import progress_bar
from modal.baselines import as_state_matrix
from modal.classifier_file import ClassifierFile
from modal.errors import ModalError, NotFittedError
from modal.fact_patterns import (  # noqa: F401 (FactPatterns and coverage are imported from here)
    TARGET,
    FactPatterns,
    body_predicates,
    clause_coverage,
    explicit_clause,
)
from modal.lda import DECISIONS, FisherLDA
from modal.pair_rule import PairRule, rung_errors, waterfall
from modal.revision import revise_pair, rule_bits

CASCADES = ("next", "first")


# -- the classifier ----------------------------------------------------------------


class ModeClassifier(ClassifierFile, Estimator):
    """One-against-one mode classifier of FOIL clauses and Fisher LDAs (Figure 4).

    Hyper-parameters: `max_body` literals per clause (5, the original's),
    `prune_split` held out inside FOIL to prune on (0.25, the original's) and
    `max_fp_rate` above which FOIL drops a clause on that split (0.5; the
    original's 0.1 drops the contact clauses whose false positives are a
    bounce's separating steps, which have the same relations and which the
    clause's LDA is there to reject); `min_accuracy` of a FOIL clause on its
    grow set (0.5; the original had none, 0.0); `mdl` encoding-length
    stopping in FOIL (False, as the original); `lda_fp_rate` (0.01), a
    clause letting through more false positives gets an LDA; `lda_fn_rate`
    (0.01), a disjunction missing more positives gets the final LDA;
    `decision` of the LDAs ("nearest", the original's nearest projected
    training point, "midpoint" or "best" threshold), `ridge` (1e-10) and
    `min_per_class` (2) of the LDAs (a clause's LDA needs that many true
    positives and one false positive);
    `cascade` "next" (Figure 4: a clause whose LDA says no hands on to the
    next clause) or "first" (the original's code: the first clause that holds
    decides); `split` (True): a clause whose LDA leaves training errors is
    split in two by a directional literal where that lowers them
    (`modal.clause_split`; False: FOIL's clauses as they are); `foil`:
    further `foilkit.FOIL` hyper-parameters; `seed`.

    Learned: `classes_` (the modes, sorted), `pairs_` (one `PairRule` per
    pair), `focus_`, `n_features_in_`, `feature_names_`.
    """

    param_error = ModalError

    def __init__(
        self,
        *,
        max_body: int = 5,
        prune_split: float = 0.25,
        max_fp_rate: float | None = 0.5,
        min_accuracy: float = 0.5,
        mdl: bool = False,
        lda_fp_rate: float = 0.01,
        lda_fn_rate: float = 0.01,
        decision: str = "nearest",
        ridge: float = 1e-10,
        min_per_class: int = 2,
        cascade: str = "next",
        split: bool = True,
        foil: dict | None = None,
        seed: int = 0,
        progress: bool = False,
    ) -> None:
        self.max_body = max_body
        self.prune_split = prune_split
        self.max_fp_rate = max_fp_rate
        self.min_accuracy = min_accuracy
        self.mdl = mdl
        self.lda_fp_rate = lda_fp_rate
        self.lda_fn_rate = lda_fn_rate
        self.decision = decision
        self.ridge = ridge
        self.min_per_class = min_per_class
        self.cascade = cascade
        self.split = split
        self.foil = foil
        self.seed = seed
        self.progress = progress

    # -- learning ------------------------------------------------------------------

    def fit(
        self,
        X: object,
        facts: Sequence[object] | FactPatterns,
        modes: object,
        focus: str,
        feature_names: Sequence[str] | None = None,
    ) -> ModeClassifier:
        """Learn from states `X`, one fact set per row and the mode of each row.

        Rows of mode -1 (noise) take no part. `focus` is the modeled object,
        the head's argument of every clause.
        """
        X, patterns, modes, classes = self._prepare(X, facts, modes, focus, feature_names)
        self.classes_ = classes
        pairs = [(int(a), int(b)) for i, a in enumerate(classes) for b in classes[i + 1:]]
        bar = progress_bar(self.progress, len(pairs), "mode pairs", "pair")
        self.pairs_ = []
        for a, b in pairs:
            self.pairs_.append(self.fit_pair(X, patterns, modes, a, b))
            bar.update(1)
        bar.close()
        return self

    def _prepare(self, X, facts, modes, focus, feature_names):
        self._check_params()
        X = as_state_matrix(X, "X")
        modes = np.asarray(modes)
        if modes.shape != (X.shape[0],) or not np.issubdtype(modes.dtype, np.integer):
            raise ModalError(f"modes must be {X.shape[0]} integers (one per row), got {modes!r}")
        patterns = facts if isinstance(facts, FactPatterns) else FactPatterns(facts)
        _check_facts_length(patterns.row, X.shape[0])
        if not isinstance(focus, str) or not focus:
            raise ModalError(f"focus must be the modeled object's name, not {focus!r}")
        classes = np.unique(modes[modes >= 0])
        if classes.size == 0:
            raise ModalError("no example has a mode: nothing to classify")
        self.focus_ = focus
        self.n_features_in_ = X.shape[1]
        self.feature_names_ = _names(feature_names, X.shape[1])
        return X, patterns, modes, classes

    def fit_pair(self, X, patterns: FactPatterns, modes, a: int, b: int) -> PairRule:
        """The rule of modes `a` and `b` learned from their rows: the rarer mode is the
        positive side, FOIL's clauses (`learn_clauses`), then their LDAs (`complete_rule`)."""
        count_a, count_b = int((modes == a).sum()), int((modes == b).sum())
        positive, negative = (a, b) if count_a <= count_b else (b, a)
        rows = np.flatnonzero((modes == a) | (modes == b))
        is_pos = modes[rows] == positive
        clauses = self.learn_clauses(patterns, rows, is_pos, positive, negative)
        rule = self.complete_rule(positive, negative, clauses, X, patterns, rows, is_pos)
        rule.stats["fresh_bits"] = rule.stats["bits"] / max(len(rows), 1)
        rule.stats["fresh_rows"] = len(rows)
        return rule

    def learn_clauses(self, patterns: FactPatterns, rows: np.ndarray, is_pos: np.ndarray,
                      positive: int, negative: int, max_body: int | None = None) -> list[Clause]:
        """FOIL's clauses telling the `rows` where `is_pos` from the others, by their facts."""
        from foilkit import FOIL, Task

        task = Task(
            patterns.background(patterns.row[rows]),
            TARGET,
            1,
            pos=[(int(e), self.focus_) for e in np.flatnonzero(is_pos)],
            neg=[(int(e), self.focus_) for e in np.flatnonzero(~is_pos)],
            interpretations=True,
        )
        # No recursion: `mode(B)` would ask for the mode of another object, which no
        # example defines (a literal FOIL took on the vx pair of the bounces, 0.376
        # error ratio on the test's hard steps where the rule without it has 6e-15).
        # Greedy search, the paper's FOIL: the held-out results were measured with it.
        options = {"negatives": "given", "recursion": False, "search": "greedy",
                   "max_body": max_body or self.max_body,
                   "prune_split": self.prune_split, "max_fp_rate": self.max_fp_rate,
                   "min_accuracy": self.min_accuracy, "mdl": self.mdl, "seed": self.seed,
                   **(self.foil or {})}
        try:
            foil = FOIL(**options).fit(task)
        except FoilkitError as err:
            raise ModalError(f"FOIL failed on mode {positive} vs mode {negative}: {err}") from None
        return list(foil.theory_.clauses)

    def complete_rule(self, positive: int, negative: int, clauses: Sequence[Clause], X,
                      patterns: FactPatterns, rows: np.ndarray, is_pos: np.ndarray) -> PairRule:
        """The pair's rule from its clauses (split by direction first where that helps,
        `split`): each clause's LDA, the final LDA, the counts."""
        example_patterns = patterns.row[rows]
        Xp = X[rows]

        def coverage(clauses: Sequence[Clause]) -> np.ndarray:
            return clause_coverage(clauses, patterns, self.focus_)[example_patterns]

        def errors(clauses: Sequence[Clause], covered: np.ndarray) -> tuple[int, int]:
            # Judged with threshold LDAs: the nearest-point rule recalls every
            # training row, so its training errors say nothing about separability.
            rule = self._rungs(positive, negative, clauses, covered, Xp, is_pos, "best")
            accepted, _ = waterfall(rule, covered, Xp, self.cascade, with_fn=False)
            return int((accepted != is_pos).sum()), rung_errors(rule, covered, Xp, is_pos)

        if self.split:
            from modal.clause_split import split_clauses

            clauses = split_clauses(clauses, coverage, errors)
        covered = coverage(clauses)
        rule = self._ladder(positive, negative, clauses, covered, Xp, is_pos, self.decision)
        # The encoding length judges the rule against a fresh theory (`modal.revision`);
        # a nearest-point rule recalls every training row, so its errors there would be
        # none whatever its clauses: it is judged by the same rule with threshold LDAs.
        judged = rule if self.decision != "nearest" else self._ladder(
            positive, negative, clauses, covered, Xp, is_pos, "best")
        accepted, _ = waterfall(judged, covered, Xp, self.cascade)
        rule.stats["bits"] = rule_bits(judged, accepted, is_pos)
        return rule

    def _ladder(self, positive: int, negative: int, clauses: Sequence[Clause],
                covered: np.ndarray, Xp: np.ndarray, is_pos: np.ndarray,
                decision: str) -> PairRule:
        """The rule's rungs (`_rungs`) and its final LDA for the positives they miss."""
        rule = self._rungs(positive, negative, clauses, covered, Xp, is_pos, decision)
        stats = rule.stats
        accepted, _ = waterfall(rule, covered, Xp, self.cascade, with_fn=False)
        missed = ~accepted
        fn, tn = int((missed & is_pos).sum()), int((missed & ~is_pos).sum())
        stats["fn"], stats["tn"] = fn, tn
        stats["uncovered"] = int((is_pos & ~covered.any(axis=1)).sum())
        if is_pos.sum() and fn / is_pos.sum() > self.lda_fn_rate and min(fn, tn) >= (
            self.min_per_class
        ):
            rule.fn_lda = FisherLDA(decision, self.ridge, self.min_per_class).fit(
                Xp[missed], is_pos[missed])
        return rule

    def _rungs(self, positive: int, negative: int, clauses: Sequence[Clause],
               covered: np.ndarray, Xp: np.ndarray, is_pos: np.ndarray,
               decision: str) -> PairRule:
        """The rule's clauses, each with its LDA where it lets through negatives."""
        ldas: list[FisherLDA | None] = []
        stats: dict = {"positives": int(is_pos.sum()), "negatives": int((~is_pos).sum()),
                       "clauses": []}
        for k in range(len(clauses)):
            hit = covered[:, k]
            tp, fp = int((hit & is_pos).sum()), int((hit & ~is_pos).sum())
            rate = fp / (tp + fp) if tp + fp else 0.0
            stats["clauses"].append({"tp": tp, "fp": fp})
            lda = None
            # One false positive is enough to be told apart: a rare contact's clause
            # (the ceiling's, 9 bounces beside 1 separating step on development seeds
            # 20-22) otherwise accepts every separating step to come.
            if rate > self.lda_fp_rate and tp >= self.min_per_class and fp >= 1:
                lda = FisherLDA(decision, self.ridge, 1).fit(Xp[hit], is_pos[hit])
            ldas.append(lda)
        return PairRule(positive, negative, tuple(clauses), tuple(ldas), None, stats)

    # -- revising ------------------------------------------------------------------

    def revise(self, X: object, facts: Sequence[object] | FactPatterns, modes: object,
               kept: dict[tuple[int, int], PairRule]) -> ModeClassifier:
        """Learn from all rows again, but keep and revise the rules in `kept`.

        `kept[(a, b)]` is an earlier rule of the pair of modes a and b (in
        these rows' numbering). Its clauses are checked on every row: a clause
        that covered no negative when it was learned and now covers some, or
        whose share of negatives grew by more than `lda_fp_rate`, is
        specialised (FOIL on the rows it covers, its body kept in front), one
        that covers no positive any more is dropped, and so is one FOIL's
        covering loop would not accept in its place (`modal.revision.acceptable`:
        too few positives beside the earlier clauses' for what it covers); when
        the clauses leave more positives uncovered than before, FOIL adds
        clauses for the uncovered ones (against all negatives); the LDAs are
        refitted. The pair is learned afresh when the revision's encoding
        length per example exceeds that of the rule's last fresh theory by
        more than `modal.revision.REVISE_SLACK`, and once its rows have doubled
        since that theory, when a fresh one is no longer than the revision.
        Pairs not in `kept` are learned afresh.
        Sets `revised_` to what happened to each pair.
        """
        X, patterns, modes, classes = self._prepare(X, facts, modes, self.focus_,
                                                    self.feature_names_)
        self.classes_ = classes
        pairs = [(int(a), int(b)) for i, a in enumerate(classes) for b in classes[i + 1:]]
        self.pairs_, self.revised_ = [], []
        for a, b in pairs:
            old = kept.get((a, b)) or kept.get((b, a))
            if old is None:
                rule, how = self.fit_pair(X, patterns, modes, a, b), "learned"
            else:
                rule, how = revise_pair(self, X, patterns, modes, old)
            self.pairs_.append(rule)
            self.revised_.append(how)
        return self

    def _check_params(self) -> None:
        if self.decision not in DECISIONS:
            raise ModalError(f"decision must be one of {DECISIONS}, got {self.decision!r}")
        if self.cascade not in CASCADES:
            raise ModalError(f"cascade must be one of {CASCADES}, got {self.cascade!r}")
        for name in ("lda_fp_rate", "lda_fn_rate"):
            value = getattr(self, name)
            if not isinstance(value, int | float) or not 0 <= value <= 1:
                raise ModalError(f"{name} must be a rate in [0, 1], got {value!r}")
        if not isinstance(self.max_body, int) or self.max_body < 1:
            raise ModalError(f"max_body must be a positive int, got {self.max_body!r}")

    # -- predicting ----------------------------------------------------------------

    def _check_fitted(self) -> None:
        if not hasattr(self, "pairs_"):
            raise NotFittedError("this ModeClassifier is not fitted yet: call fit first")

    def decide(self, X: object, facts: Sequence[object] | FactPatterns) -> dict:
        """Everything behind `predict`: per pair the winner and the rung that decided.

        Returns {"modes": (n,), "votes": (n, classes), "winners": (n, pairs),
        "rungs": (n, pairs)}; a rung is the index of the accepting clause, -1
        for the final LDA, -2 for "no rung accepted".
        """
        self._check_fitted()
        X = as_state_matrix(X, "X", self.n_features_in_)
        patterns = facts if isinstance(facts, FactPatterns) else FactPatterns(facts)
        _check_facts_length(patterns.row, X.shape[0])
        coverage = clause_coverage(self.clauses(), patterns, self.focus_)[patterns.row]
        return self.vote(X, coverage)

    def clauses(self) -> list[Clause]:
        """Every pair's clauses, pair by pair: the columns of `vote`'s coverage."""
        self._check_fitted()
        return [c for rule in self.pairs_ for c in rule.clauses]

    def vote(self, X: np.ndarray, coverage: np.ndarray) -> dict:
        """`decide` from the coverage already known: `coverage[i, c]` says whether
        clause c of `clauses()` holds in row i's facts (a cache of it by fact set
        spares a rollout the FOIL side of every step)."""
        n, m = X.shape[0], len(self.classes_)
        votes = np.zeros((n, m), dtype=np.int64)
        if m == 1:
            votes[:, 0] = 1
        winners = np.empty((n, len(self.pairs_)), dtype=np.int64)
        rungs = np.empty((n, len(self.pairs_)), dtype=np.int64)
        position = {int(c): i for i, c in enumerate(self.classes_)}
        start = 0
        for p, rule in enumerate(self.pairs_):
            stop = start + len(rule.clauses)
            accepted, rung = waterfall(rule, coverage[:, start:stop], X, self.cascade)
            start = stop
            winners[:, p] = np.where(accepted, rule.positive, rule.negative)
            rungs[:, p] = rung
            votes[accepted, position[rule.positive]] += 1
            votes[~accepted, position[rule.negative]] += 1
        # argmax takes the first maximum: ties go to the lower mode.
        chosen = self.classes_[np.argmax(votes, axis=1)]
        return {"modes": chosen, "votes": votes, "winners": winners, "rungs": rungs}

    def predict(self, X: object, facts: Sequence[object]) -> np.ndarray:
        """The mode of each row (one of `classes_`)."""
        return self.decide(X, facts)["modes"]


def _check_facts_length(facts: object, n: int) -> None:
    try:
        length = len(facts)  # type: ignore[arg-type]
    except TypeError:
        raise ModalError(f"facts must be a sequence of one fact set per row, not {facts!r}"
                         ) from None
    if length != n:
        raise ModalError(f"facts has {length} fact sets but X has {n} rows; give one per row")


def _names(names: Sequence[str] | None, d: int) -> tuple[str, ...]:
    if names is None:
        return tuple(f"x{j}" for j in range(d))
    names = tuple(str(n) for n in names)
    if len(names) != d:
        raise ModalError(f"feature_names has {len(names)} names but X has {d} columns")
    return names
