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

import copy
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from foilkit import Clause
from foilkit.errors import FoilkitError
from foilkit.estimator import Estimator
from modal.baselines import as_state_matrix
from modal.equations import format_number
from modal.errors import ModalError, NotFittedError
from modal.fact_patterns import (  # noqa: F401 (FactPatterns and coverage are imported from here)
    TARGET,
    FactPatterns,
    body_predicates,
    clause_coverage,
    explicit_clause,
)
from modal.lda import DECISIONS, FisherLDA
from modal.revision import revise_pair, rule_bits

CASCADES = ("next", "first")


# -- one pair of modes -----------------------------------------------------------


@dataclass
class PairRule:
    """The binary classifier of one pair: `positive` mode when the waterfall says so.

    `clauses[k]` holds with `ldas[k]` (None: always yes) as one rung of the
    waterfall; `fn_lda` (None: no) decides where no rung accepted. `stats` are
    the training counts behind the thresholds.
    """

    positive: int
    negative: int
    clauses: tuple[Clause, ...]
    ldas: tuple[FisherLDA | None, ...]
    fn_lda: FisherLDA | None
    stats: dict = field(default_factory=dict)

    def describe(self, names: Sequence[str] | None = None) -> str:
        """One line: `mode i vs mode j: mode i when C1 [and lda] or C2 ...`."""
        head = f"mode {self.positive} vs mode {self.negative}: mode {self.positive}"
        parts = []
        for clause, lda in zip(self.clauses, self.ldas, strict=True):
            text = clause_body(clause)
            if lda is not None:
                text += f" and {lda_test(lda, names)}"
            parts.append(text)
        if self.fn_lda is not None:
            parts.append(f"(otherwise) {lda_test(self.fn_lda, names)}")
        if not parts:
            return f"{head} never (always mode {self.negative})"
        return f"{head} when " + " or ".join(parts)


def clause_body(clause: Clause) -> str:
    return ", ".join(map(str, clause.body)) if clause.body else "true"


def lda_test(lda: FisherLDA, names: Sequence[str] | None = None, terms: int = 3) -> str:
    """The LDA as a readable test: its largest terms and its decision rule."""
    coef = lda.coef_
    if names is None:
        names = [f"x{j}" for j in range(coef.size)]
    scale = float(np.abs(coef).max()) if coef.size else 0.0
    if scale == 0:
        return "lda(constant state: no)"
    order = np.argsort(-np.abs(coef), kind="stable")[:terms]
    text = ""
    for j in order:
        value = coef[j] / scale
        if abs(value) < 1e-3:
            continue
        mag = format_number(abs(value), 2)
        term = names[j] if mag == "1" else f"{mag}*{names[j]}"
        text += ("-" if value < 0 else "") + term if not text else (
            (" - " if value < 0 else " + ") + term
        )
    if np.count_nonzero(np.abs(coef) > 1e-3 * scale) > len(order):
        text += " + ..."
    if lda.decision == "nearest":
        return f"lda[{text}: nearest training point]"
    return f"lda[{text} > {format_number(lda.threshold_ / scale, 3)}]"


# -- the classifier ----------------------------------------------------------------


class ModeClassifier(Estimator):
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
        bar = _bar(self.progress, len(pairs))
        self.pairs_ = []
        for a, b in pairs:
            self.pairs_.append(self._fit_pair(X, patterns, modes, a, b))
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

    def _fit_pair(self, X, patterns: FactPatterns, modes, a: int, b: int) -> PairRule:
        count_a, count_b = int((modes == a).sum()), int((modes == b).sum())
        positive, negative = (a, b) if count_a <= count_b else (b, a)
        rows = np.flatnonzero((modes == a) | (modes == b))
        is_pos = modes[rows] == positive
        clauses = self._foil(patterns, rows, is_pos, positive, negative)
        rule = self._complete(positive, negative, clauses, X, patterns, rows, is_pos)
        rule.stats["fresh_bits"] = rule.stats["bits"] / max(len(rows), 1)
        rule.stats["fresh_rows"] = len(rows)
        return rule

    def _foil(self, patterns: FactPatterns, rows: np.ndarray, is_pos: np.ndarray,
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

    def _complete(self, positive: int, negative: int, clauses: Sequence[Clause], X,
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
            accepted, _ = _waterfall(rule, covered, Xp, self.cascade, with_fn=False)
            return int((accepted != is_pos).sum()), _rung_errors(rule, covered, Xp, is_pos)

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
        accepted, _ = _waterfall(judged, covered, Xp, self.cascade)
        rule.stats["bits"] = rule_bits(judged, accepted, is_pos)
        return rule

    def _ladder(self, positive: int, negative: int, clauses: Sequence[Clause],
                covered: np.ndarray, Xp: np.ndarray, is_pos: np.ndarray,
                decision: str) -> PairRule:
        """The rule's rungs (`_rungs`) and its final LDA for the positives they miss."""
        rule = self._rungs(positive, negative, clauses, covered, Xp, is_pos, decision)
        stats = rule.stats
        accepted, _ = _waterfall(rule, covered, Xp, self.cascade, with_fn=False)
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
                rule, how = self._fit_pair(X, patterns, modes, a, b), "learned"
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
            accepted, rung = _waterfall(rule, coverage[:, start:stop], X, self.cascade)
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

    # -- files ---------------------------------------------------------------------

    def to_dict(self) -> dict:
        """The fitted classifier as JSON-ready data (clauses as Prolog text)."""
        self._check_fitted()
        return {
            "params": {k: v for k, v in self.get_params().items() if k != "progress"},
            "classes": self.classes_.tolist(),
            "focus": self.focus_,
            "n_features_in": self.n_features_in_,
            "feature_names": list(self.feature_names_),
            "pairs": [
                {
                    "positive": r.positive,
                    "negative": r.negative,
                    "clauses": [str(c) for c in r.clauses],
                    "ldas": [None if lda is None else lda.to_dict() for lda in r.ldas],
                    "fn_lda": None if r.fn_lda is None else r.fn_lda.to_dict(),
                    "stats": copy.deepcopy(r.stats),
                }
                for r in self.pairs_
            ],
        }

    @classmethod
    def from_dict(cls, data: dict) -> ModeClassifier:
        """Rebuild a classifier saved by `to_dict`; ModalError naming what is wrong."""
        from foilkit import parse_clause

        try:
            clf = cls(**data["params"])
            clf._check_params()
            clf.classes_ = np.asarray(data["classes"], dtype=np.int64)
            clf.focus_ = str(data["focus"])
            clf.n_features_in_ = int(data["n_features_in"])
            clf.feature_names_ = tuple(str(n) for n in data["feature_names"])
            classes = clf.classes_.tolist()
            if not classes or clf.classes_.ndim != 1 or min(classes) < 0 or any(
                a >= b for a, b in zip(classes, classes[1:], strict=False)
            ):
                raise ValueError(f"classes {classes} are not increasing mode numbers")
            expected = {(a, b) for i, a in enumerate(classes) for b in classes[i + 1:]}
            if len(data["pairs"]) != len(expected):
                raise ValueError(
                    f"classes {classes} need {len(expected)} pairs, the file has "
                    f"{len(data['pairs'])}"
                )
            pairs = []
            for i, p in enumerate(data["pairs"]):
                pair = (p["positive"], p["negative"])
                if pair not in expected and pair[::-1] not in expected:
                    raise ValueError(
                        f"pairs[{i}] is modes {pair!r}, not a pair of the classes {classes}"
                    )
                expected.discard(pair)
                expected.discard(pair[::-1])
                clauses = tuple(parse_clause(text) for text in p["clauses"])
                if any(c.head.key != (TARGET, 1) for c in clauses):
                    raise ValueError(f"pair {i}: a clause is not a clause of {TARGET}/1")
                ldas = tuple(None if d is None else FisherLDA.from_dict(d) for d in p["ldas"])
                if len(ldas) != len(clauses):
                    raise ValueError(f"pair {i}: {len(clauses)} clauses but {len(ldas)} LDAs")
                fn = None if p["fn_lda"] is None else FisherLDA.from_dict(p["fn_lda"])
                for lda in (*ldas, fn):
                    if lda is not None and lda.n_features_in_ != clf.n_features_in_:
                        raise ValueError(f"pair {i}: an LDA has the wrong number of columns")
                pairs.append(PairRule(int(p["positive"]), int(p["negative"]), clauses, ldas,
                                      fn, dict(p.get("stats", {}))))
            clf.pairs_ = pairs
        except ModalError as err:
            raise ModalError(f"not a saved mode classifier: {err}") from None
        except (KeyError, TypeError, ValueError, AttributeError, FoilkitError) as err:
            raise ModalError(f"not a saved mode classifier: {type(err).__name__}: {err}") from None
        return clf


def _waterfall(rule: PairRule, covered: np.ndarray, X: np.ndarray, cascade: str,
               with_fn: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Figure 4 on every row: (accepted as the positive mode, the rung that decided)."""
    n = X.shape[0]
    accepted = np.zeros(n, dtype=bool)
    decided = np.zeros(n, dtype=bool)
    rung = np.full(n, -2, dtype=np.int64)
    for k, lda in enumerate(rule.ldas):
        hit = covered[:, k] & ~decided
        if not hit.any():
            continue
        yes = hit.copy()
        if lda is not None:
            yes[hit] = lda.predict(X[hit])
        accepted |= yes
        rung[yes] = k
        decided |= hit if cascade == "first" else yes
    if with_fn and rule.fn_lda is not None:
        rest = ~decided
        if rest.any():
            yes = np.zeros(n, dtype=bool)
            yes[rest] = rule.fn_lda.predict(X[rest])
            accepted |= yes
            rung[yes] = -1
    return accepted, rung


def _rung_errors(rule: PairRule, covered: np.ndarray, X: np.ndarray, is_pos: np.ndarray) -> int:
    """Errors of each rung on every row its clause covers, as if it alone decided them.

    The waterfall hides a rung's errors on rows an earlier rung accepted; a new
    row that only the later clause covers then meets them.
    """
    total = 0
    for k, lda in enumerate(rule.ldas):
        hit = covered[:, k]
        yes = lda.predict(X[hit]) if lda is not None else np.ones(int(hit.sum()), dtype=bool)
        total += int((yes != is_pos[hit]).sum())
    return total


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


class _NoBar:
    def update(self, n: int) -> None:
        pass

    def close(self) -> None:
        pass


def _bar(enabled: bool, total: int):
    import sys

    if not (enabled and sys.stderr.isatty()):
        return _NoBar()
    from tqdm import tqdm

    return tqdm(total=total, desc="mode pairs", unit="pair", leave=False)
