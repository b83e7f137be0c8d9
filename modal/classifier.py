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
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np

from foilkit import Atom, Clause, Const, FactBase, Literal, SymbolTable, Var
from foilkit.errors import FoilkitError
from modal.baselines import as_state_matrix
from modal.equations import format_number
from modal.errors import ModalError, NotFittedError
from modal.lda import DECISIONS, FisherLDA
from spatial import FactSet

CASCADES = ("next", "first")
TARGET = "mode"
# The example argument made explicit when clauses are evaluated over many
# scenes at once; FOIL names its variables A, B, ..., A1, so this never clashes.
_EXAMPLE_VAR = Var("Ex")

Fact = tuple[str, tuple]  # (predicate, argument values)


# -- facts of many rows ----------------------------------------------------------


def _fact_key(facts: object, row: int) -> object:
    """A hashable key for one row's facts; rows with equal keys have equal facts.

    Equal fact sets may get different keys (they are then stored twice,
    which costs time, not correctness).
    """
    if isinstance(facts, FactSet):
        # A FactSet hashes by building a set of all its facts in Python (~25 us);
        # the rows array of one produced by block_facts is a cheaper exact key.
        # Its vocabulary and constants are shared tuples kept alive by the
        # FactSets themselves, so their ids are stable while patterns are built.
        rows = getattr(facts, "_rows", None)
        vocab, consts = getattr(facts, "_vocab", None), getattr(facts, "_consts", None)
        if isinstance(rows, np.ndarray) and vocab is not None and consts is not None:
            return (id(vocab), id(consts), rows.shape, rows.tobytes())
        return facts
    if isinstance(facts, str | bytes) or not isinstance(facts, Iterable):
        raise ModalError(f"facts of row {row} must be an iterable of foilkit Atoms, not {facts!r}")
    atoms = []
    for atom in facts:
        if not isinstance(atom, Atom):
            raise ModalError(f"facts of row {row}: {atom!r} is not a foilkit Atom")
        atoms.append(atom)
    return frozenset(atoms)


def _ground(atom: Atom, row: int) -> Fact:
    values = []
    for arg in atom.args:
        if not isinstance(arg, Const):
            raise ModalError(f"facts of row {row}: {atom} is not ground")
        values.append(arg.value)
    return atom.pred, tuple(values)


class FactPatterns:
    """The fact sets of many rows, stored once per distinct set.

    Steps of a scene repeat a few neighbourhoods, so clauses are evaluated on
    the distinct sets (`patterns`), `row[i]` says which one row i has and
    `first_row[p]` is the first row with pattern p (for error messages).
    """

    def __init__(self, facts: Sequence[object]) -> None:
        self.facts = facts
        self._index: dict[object, int] = {}
        self.patterns: list[tuple[Fact, ...]] = []
        self.row = np.zeros(0, dtype=np.int64)
        self.first_row = np.zeros(0, dtype=np.int64)
        self._add(facts, 0)

    def extend(self, facts: Sequence[object]) -> None:
        """Add the fact sets of more rows (an online learner's new examples)."""
        self.facts = [*self.facts, *facts]
        self._add(facts, len(self.row))

    def _add(self, facts: Sequence[object], offset: int) -> None:
        index, patterns = self._index, self.patterns
        known = len(patterns)
        rows = np.empty(len(facts), dtype=np.int64)
        for i, f in enumerate(facts):
            key = _fact_key(f, offset + i)
            p = index.get(key)
            if p is None:
                p = index[key] = len(patterns)
                atoms = key if isinstance(key, frozenset) else f
                patterns.append(tuple(sorted({_ground(a, offset + i) for a in atoms}, key=repr)))
            rows[i] = p
        self.row = np.concatenate([self.row, rows])
        # Patterns are numbered in order of first appearance, so unique ids are 0..P-1.
        new = np.unique(rows, return_index=True)
        fresh = new[0] >= known
        self.first_row = np.concatenate([self.first_row, offset + new[1][fresh]])

    def background(
        self, example_patterns: np.ndarray, predicates: Iterable[tuple[str, int]] = ()
    ) -> FactBase:
        """One fact base in which example e has the facts of pattern `example_patterns[e]`.

        Every relation gets the example id as its first column, as
        `foilkit.Task.from_interpretations` stores interpretations; `predicates`
        (visible arity) are declared even where no example has a fact of them.
        """
        symbols = SymbolTable()
        base = FactBase(symbols=symbols)
        n = len(example_patterns)
        eids = symbols.intern_many(range(n))
        by_key: dict[tuple[str, int], tuple[list[int], list[tuple]]] = {}
        for p, pattern in enumerate(self.patterns):
            for pred, args in pattern:
                owners, values = by_key.setdefault((pred, len(args)), ([], []))
                owners.append(p)
                values.append(args)
        counts_all = np.bincount(example_patterns, minlength=len(self.patterns))
        for (pred, arity), (owners, values) in by_key.items():
            owner = np.asarray(owners, dtype=np.int64)
            ids = symbols.intern_many(v for t in values for v in t).reshape(len(values), arity)
            order = np.argsort(owner, kind="stable")
            owner, ids = owner[order], ids[order]
            per_pattern = np.bincount(owner, minlength=len(self.patterns))
            start = np.concatenate(([0], np.cumsum(per_pattern)[:-1]))
            reps = per_pattern[example_patterns]
            if not reps.sum() or not counts_all.any():
                base.declare(pred, arity + 1)
                continue
            example = np.repeat(np.arange(n), reps)
            first = np.repeat(start[example_patterns] - np.cumsum(reps) + reps, reps)
            fact = first + np.arange(len(example))
            out = np.empty((len(example), arity + 1), dtype=np.int64)
            out[:, 0] = eids[example]
            out[:, 1:] = ids[fact]
            base.add_rows((pred, arity + 1), out)
        for pred, arity in predicates:
            base.declare(pred, arity + 1)
        return base


def explicit_clause(clause: Clause) -> Clause:
    """`clause` with the hidden example argument written out as a first argument.

    `mode(A) :- intersect(A,B).` becomes `mode(Ex,A) :- intersect(Ex,A,B).`, a
    plain clause over a background that stores interpretations side by side.
    """
    from foilkit.terms import COMPARISONS

    head = Atom(clause.head.pred, (_EXAMPLE_VAR, *clause.head.args))
    body = tuple(
        lit
        if lit.atom.pred in COMPARISONS
        else Literal(Atom(lit.atom.pred, (_EXAMPLE_VAR, *lit.atom.args)), lit.negated)
        for lit in clause.body
    )
    return Clause(head, body)


def body_predicates(clauses: Iterable[Clause]) -> set[tuple[str, int]]:
    """The `(name, arity)` of every relation the clause bodies use (comparisons aside)."""
    from foilkit.terms import COMPARISONS

    return {lit.atom.key for c in clauses for lit in c.body if lit.atom.pred not in COMPARISONS}


def clause_coverage(
    clauses: Sequence[Clause], patterns: FactPatterns, focus: str
) -> np.ndarray:
    """(patterns, clauses) booleans: does clause k hold in fact set p about `focus`?"""
    from foilkit import Theory

    out = np.zeros((len(patterns.patterns), len(clauses)), dtype=bool)
    if not clauses or not patterns.patterns:
        return out
    ids = np.arange(len(patterns.patterns))
    base = patterns.background(ids, body_predicates(clauses))
    tuples = [(int(p), focus) for p in ids]
    for k, clause in enumerate(clauses):
        theory = Theory([explicit_clause(clause)], TARGET, 2)
        out[:, k] = theory.covers(tuples, base)
    return out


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


class ModeClassifier:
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
    `min_per_class` (2) of the LDAs;
    `cascade` "next" (Figure 4: a clause whose LDA says no hands on to the
    next clause) or "first" (the original's code: the first clause that holds
    decides); `foil`: further `foilkit.FOIL` hyper-parameters; `seed`.

    Learned: `classes_` (the modes, sorted), `pairs_` (one `PairRule` per
    pair), `focus_`, `n_features_in_`, `feature_names_`.
    """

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
        self.foil = foil
        self.seed = seed
        self.progress = progress

    def get_params(self) -> dict:
        return {k: getattr(self, k) for k in _PARAMS}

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
        options = {"negatives": "given", "max_body": max_body or self.max_body,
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
        """The pair's rule from its clauses: each clause's LDA, the final LDA, the counts."""
        covered = clause_coverage(clauses, patterns, self.focus_)[patterns.row[rows]]
        Xp = X[rows]
        ldas: list[FisherLDA | None] = []
        stats: dict = {"positives": int(is_pos.sum()), "negatives": int((~is_pos).sum()),
                       "clauses": []}
        for k in range(len(clauses)):
            hit = covered[:, k]
            tp, fp = int((hit & is_pos).sum()), int((hit & ~is_pos).sum())
            rate = fp / (tp + fp) if tp + fp else 0.0
            stats["clauses"].append({"tp": tp, "fp": fp})
            lda = None
            if rate > self.lda_fp_rate and min(tp, fp) >= self.min_per_class:
                lda = self._lda().fit(Xp[hit], is_pos[hit])
            ldas.append(lda)
        rule = PairRule(positive, negative, tuple(clauses), tuple(ldas), None, stats)
        accepted, _ = _waterfall(rule, covered, Xp, self.cascade, with_fn=False)
        missed = ~accepted
        fn, tn = int((missed & is_pos).sum()), int((missed & ~is_pos).sum())
        stats["fn"], stats["tn"] = fn, tn
        stats["uncovered"] = int((is_pos & ~covered.any(axis=1)).sum())
        if is_pos.sum() and fn / is_pos.sum() > self.lda_fn_rate and min(fn, tn) >= (
            self.min_per_class
        ):
            rule.fn_lda = self._lda().fit(Xp[missed], is_pos[missed])
        accepted, _ = _waterfall(rule, covered, Xp, self.cascade)
        stats["bits"] = _rule_bits(rule, accepted, is_pos)
        return rule

    # -- revising ------------------------------------------------------------------

    def revise(self, X: object, facts: Sequence[object] | FactPatterns, modes: object,
               kept: dict[tuple[int, int], PairRule]) -> ModeClassifier:
        """Learn from all rows again, but keep and revise the rules in `kept`.

        `kept[(a, b)]` is an earlier rule of the pair of modes a and b (in
        these rows' numbering). Its clauses are checked on every row: a clause
        that covered no negative when it was learned and now covers some, or
        whose share of negatives grew by more than `lda_fp_rate`, is
        specialised (FOIL on the rows it covers, its body kept in front); when
        the clauses leave more positives uncovered than before, FOIL adds
        clauses for the uncovered ones (against all negatives); the LDAs are
        refitted. The pair is learned afresh only when the revision's encoding
        length per example exceeds that of the rule's last fresh theory by
        more than `REVISE_SLACK`. Pairs not in `kept` are learned afresh.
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
                rule, how = self._revise_pair(X, patterns, modes, old)
            self.pairs_.append(rule)
            self.revised_.append(how)
        return self

    def _revise_pair(self, X, patterns: FactPatterns, modes, old: PairRule
                     ) -> tuple[PairRule, str]:
        positive, negative = old.positive, old.negative
        rows = np.flatnonzero((modes == positive) | (modes == negative))
        is_pos = modes[rows] == positive
        covered = clause_coverage(old.clauses, patterns, self.focus_)[patterns.row[rows]]
        clauses: list[Clause] = []
        how = []
        learned = old.stats.get("clauses", ())
        for k, clause in enumerate(old.clauses):
            hit = covered[:, k]
            before = learned[k] if k < len(learned) else {"tp": 1, "fp": 0}
            rate = before["fp"] / max(before["tp"] + before["fp"], 1)
            fp = int((hit & ~is_pos).sum())
            # FOIL grows a clause until it covers no negative: one that covered none and
            # now does, or whose share of negatives grew past the LDAs' tolerance, grows on.
            grown = fp > 0 and (before["fp"] == 0 or fp / max(int(hit.sum()), 1) > (
                rate + self.lda_fp_rate))
            if grown and len(clause.body) < self.max_body:
                body = self._foil(patterns, rows[hit], is_pos[hit], positive, negative,
                                  self.max_body - len(clause.body))
                if body:
                    clauses.extend(_conjoin(clause, extra) for extra in body)
                    how.append("specialised")
                    continue
            clauses.append(clause)
        if how:
            covered = clause_coverage(clauses, patterns, self.focus_)[patterns.row[rows]]
        missed = is_pos & ~covered.any(axis=1)
        # New positives that no clause covers: FOIL's covering loop would go on for them.
        if missed.sum() > old.stats.get("uncovered", 0):
            part = missed | ~is_pos
            extra = self._foil(patterns, rows[part], is_pos[part], positive, negative)
            if extra:
                clauses.extend(extra)
                how.append("extended")
        rule = self._complete(positive, negative, clauses, X, patterns, rows, is_pos)
        fresh = old.stats.get("fresh_bits")
        if fresh is None or rule.stats["bits"] / max(len(rows), 1) > fresh * (1 + REVISE_SLACK):
            a, b = sorted((positive, negative))
            return self._fit_pair(X, patterns, modes, a, b), "relearned"
        rule.stats["fresh_bits"] = fresh
        return rule, "+".join(how) or "kept"

    def _lda(self) -> FisherLDA:
        return FisherLDA(self.decision, self.ridge, self.min_per_class)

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


_PARAMS = (
    "max_body", "prune_split", "max_fp_rate", "min_accuracy", "mdl", "lda_fp_rate",
    "lda_fn_rate", "decision",
    "ridge", "min_per_class", "cascade", "foil", "seed", "progress",
)  # fmt: skip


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


REVISE_SLACK = 0.25
"""`revise` relearns a pair when the revision's bits per example exceed the last fresh
theory's by this share."""

_LITERAL_BITS = 8.0
"""Bits charged per body literal in `_rule_bits`: about log2 of the candidate literals of
the spatial vocabulary (a dozen predicates over a few variables)."""


def _rule_bits(rule: PairRule, accepted: np.ndarray, is_pos: np.ndarray) -> float:
    """The rule's two-part encoding length: its literals (and one rung per LDA), then
    its errors on the pair's rows (`foilkit.mdl.exception_bits`)."""
    from foilkit import mdl

    size = sum(len(c.body) for c in rule.clauses) + sum(lda is not None for lda in rule.ldas)
    size += rule.fn_lda is not None
    fp = int((accepted & ~is_pos).sum())
    fn = int((~accepted & is_pos).sum())
    return size * _LITERAL_BITS + mdl.exception_bits(int(accepted.sum()), fp,
                                                     int((~accepted).sum()), fn)


def _conjoin(clause: Clause, extra: Clause) -> Clause:
    """`clause` with the body of `extra` added, its variables other than the head's
    renamed apart from those of `clause`."""
    used = {v.name for lit in clause.body for v in _variables(lit.atom)}
    used |= {v.name for v in _variables(clause.head)}
    head_vars = {v.name for v in _variables(extra.head)}
    fresh = (name for name in _var_names() if name not in used)
    renamed = {}
    for lit in extra.body:
        for v in _variables(lit.atom):
            if v.name not in head_vars and v.name not in renamed:
                renamed[v.name] = next(fresh)

    def rename(term):
        return Var(renamed[term.name]) if isinstance(term, Var) and term.name in renamed else term

    body = tuple(Literal(Atom(lit.atom.pred, tuple(rename(a) for a in lit.atom.args)),
                         lit.negated) for lit in extra.body)
    return Clause(clause.head, clause.body + body)


def _variables(atom: Atom) -> list[Var]:
    return [a for a in atom.args if isinstance(a, Var)]


def _var_names():
    """A, B, ..., Z, A1, B1, ...: FOIL's variable names, in order."""
    import itertools
    import string

    for n in itertools.count():
        for letter in string.ascii_uppercase:
            yield letter if n == 0 else f"{letter}{n}"
