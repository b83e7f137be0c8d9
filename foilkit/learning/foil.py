"""FOIL: learn a disjunction of Horn clauses by covering, one greedy literal at a time.

Quinlan's algorithm (1990) with the refinements of FOIL 6 (Quinlan and
Cameron-Jones): cover the positives one clause at a time; grow each clause
by the literal of highest information gain, adding determinate literals when
nothing gains enough; stop growing when no negative is left, the clause is
as long as allowed, or its encoding would cost more than the positives it
covers; then prune literals and clauses that do not pay for themselves.

    >>> from foilkit.facts.factbase import FactBase
    >>> from foilkit.learning.task import Task
    >>> bk = FactBase()
    >>> bk.add_tuples("parent", [(f"{x}0", f"{x}1") for x in "abcd"])
    >>> bk.add_tuples("parent", [(f"{x}1", f"{x}2") for x in "abcd"])
    >>> task = Task(bk, "grandparent", 2, pos=[(f"{x}0", f"{x}2") for x in "abcd"])
    >>> print(FOIL().fit(task).theory_)
    grandparent(A,B) :- parent(C,B), parent(A,C).
"""

from __future__ import annotations

import math
import os
import sys
import time
from dataclasses import replace

import numpy as np

from ..errors import FoilkitError, TaskError
from ..estimator import Estimator
from ..facts.bindings import Lit, Store, body_covers, covered_examples
from ..facts.codec import rows_in
from . import mdl
from .candidates import without_literal
from .clauses import clause_from_lits
from .fixpoint import least_model
from .grow import Clause, Grower
from .problem import Problem, build_problem
from .pruning import prune_theory, sift_clauses
from .recursion import Measure, calls_target, measure_after
from .safe_clauses import bind_head_variables
from .search import beam_clause
from .task import Task
from .theory import Theory
from .trace import Trace

# Literals per clause of the beam search when the task sets no max_body.
_BEAM_DEPTH = 6

# Head tuples up to which the partial definition is completed over the whole type domain.
_UNIVERSE_LIMIT = 200_000


class FOIL(Estimator):
    """Quinlan's FOIL as refined in FOIL 6, on vectorised binding tables.

    Hyper-parameters (None takes the task's bias, then the default):
    `max_body` literals per clause (10), `max_vars` visible variables per
    clause (head arity + 12), `max_clauses`; `min_accuracy` of an accepted
    clause; `mdl` encoding-length stopping and pruning, a clause growing only
    while its bits stay under `allowance` times those of listing the positives it
    covers among all the training examples (FOIL 6.4: 1.1); `negatives` "auto"
    (given when the task has them), "given" or "closed_world", with
    `max_negatives` sampled by `seed`; `negation` True (negated literals,
    their new variables anonymous: `\\+ parent(A,_)`), "bound" (over the
    clause's variables only), False, or "auto" ("bound" for interpretations,
    whose facts describe a neighbourhood, where a missing fact is no
    evidence of a false one; True otherwise); `equality`, `thresholds`,
    `determinate` (added when the best gain is under `determinate_ratio` of
    the maximum possible), `recursion`; `backups` alternatives kept while a
    clause grows, each within `min_alt_frac` of the chosen literal's gain;
    `max_depth` of a variable (None: any); `max_weak` literals in a row that
    exclude no negative example; `search` "greedy" (FOIL 6's), "beam" (a beam of
    `beam_width` clauses, `foilkit.learning.search`) or "auto" (the default: the
    beam too where the greedy clause still covers negatives); `prune` True (the
    theory's literals and clauses while that shortens its two-part encoding,
    `foilkit.learning.pruning`), "foil6" (FOIL 6.4's: then only the clauses that no
    positive example needs alone go) or False; every clause's literals are pruned
    while its errors do not rise, whatever `prune` says; `prune_split` > 0 holds out
    that fraction of the examples to prune literals on (as the modal layer
    does, 0.25) and drops clauses whose false-positive rate there exceeds
    `max_fp_rate`; `time_limit` seconds (for a recursive target, the pass
    without recursion gets half); `max_tuples` rows a clause's binding table
    may reach (a literal that would join it into more is not chosen: with the
    fixpoints' `MODEL_LIMIT`, the learner's memory budget); `progress` bar on a terminal;
    `verbose` 1 or 2 reports the learner's steps on standard error
    (`foilkit.learning.trace`).

    `FOIL.foil6()` sets FOIL 6.4's defaults (docs/foil6.md). Literals are
    chosen by FOIL gain. Gains within a bit of the best count as
    ties: these go to the literal that separates more examples (its gain
    counted on examples, not bindings), then to more new variables, then to
    positive literals. A recursive literal is admitted, and kept by pruning,
    only while all the theory's recursive literals decrease one lexicographic
    measure of the arguments, each position in a well-founded order, so
    learned programs also terminate when run top-down (on a type that is not
    numeric, while new data keep the order its pairs formed;
    `foilkit.learning.recursion`).

    Learned: `theory_`, `n_examples_`, `seconds_`, `timed_out_`. The search
    state of a fit (its problem, trace, deadline, partial definition) lives in
    a `Covering` that `fit` drops, so a fitted FOIL holds its theory only.
    `predict` and `score` apply `theory_` (`Theory.covers`, `Theory.score`).
    """

    param_error = TaskError

    def __init__(
        self,
        *,
        max_body: int | None = None,
        max_vars: int | None = None,
        max_clauses: int | None = None,
        min_accuracy: float = 0.8,
        mdl: bool = True,
        allowance: float = 1.0,
        negatives: str = "auto",
        max_negatives: int = 20000,
        negation: bool | str = "auto",
        equality: bool = True,
        thresholds: bool = True,
        determinate: bool = True,
        determinate_ratio: float = 0.5,
        recursion: bool = True,
        backups: int = 20,
        min_alt_frac: float = 0.8,
        max_depth: int | None = None,
        max_weak: int = 3,
        search: str = "auto",
        beam_width: int = 5,
        prune: bool | str = True,
        prune_split: float = 0.0,
        max_fp_rate: float | None = None,
        seed: int = 0,
        time_limit: float | None = None,
        max_tuples: int = 100_000,
        progress: bool = False,
        verbose: int = 0,
    ) -> None:
        self.max_tuples = max_tuples
        self.max_body = max_body
        self.max_vars = max_vars
        self.max_clauses = max_clauses
        self.min_accuracy = min_accuracy
        self.mdl = mdl
        self.allowance = allowance
        self.negatives = negatives
        self.max_negatives = max_negatives
        self.negation = negation
        self.equality = equality
        self.thresholds = thresholds
        self.determinate = determinate
        self.determinate_ratio = determinate_ratio
        self.recursion = recursion
        self.backups = backups
        self.min_alt_frac = min_alt_frac
        self.max_depth = max_depth
        self.max_weak = max_weak
        self.search = search
        self.beam_width = beam_width
        self.prune = prune
        self.prune_split = prune_split
        self.max_fp_rate = max_fp_rate
        self.seed = seed
        self.time_limit = time_limit
        self.progress = progress
        self.verbose = verbose

    @classmethod
    def foil6(cls, **params) -> FOIL:
        """FOIL with FOIL 6.4's defaults (its `-a 80 -f 80 -g 80 -d 4 -w 3 -t 20 -V 52`),
        its clause allowance and its pruning, where foilkit has the option; `params`
        override them."""
        defaults = dict(min_accuracy=0.8, min_alt_frac=0.8, determinate_ratio=0.8,
                        max_depth=4, max_weak=3, backups=20, max_vars=52, max_body=None,
                        search="greedy", allowance=mdl.FOIL6_ALLOWANCE, prune="foil6")
        return cls(**{**defaults, **params})

    # -- the estimator ---------------------------------------------------------

    def fit(self, task) -> FOIL:
        """Learn a theory of `task.target` from its examples; returns self."""
        start = time.perf_counter()
        self._check_params()
        if not isinstance(task, Task):
            hint = " (Task.from_directory(path) reads a task directory)" if isinstance(
                task, str | os.PathLike) else ""
            raise TypeError(f"FOIL.fit: task must be a foilkit Task{hint}, not "
                            f"{type(task).__name__}")
        covering = Covering(self, task, start)
        self.theory_ = covering.run()
        self.n_examples_ = len(covering.problem.examples)
        self.timed_out_ = covering.timed_out_
        self.seconds_ = time.perf_counter() - start
        return self

    def predict(self, X, background=None) -> np.ndarray:
        """Which examples `theory_` proves, as a boolean array: a Task's (its positives,
        then its negatives, as `Theory.covers_task`), or tuples over `background`
        (`Theory.covers`)."""
        theory = self._fitted("predict")
        if isinstance(X, Task):
            if background is not None:
                raise TypeError("FOIL.predict: a Task brings its own background; "
                                "give background only with tuples")
            return theory.covers_task(X)[0]
        return theory.covers(X, background)

    def score(self, task) -> float:
        """The accuracy of `theory_` on `task`'s examples (`Theory.score` gives
        precision, recall and the counts as well)."""
        return self._fitted("score").score(task)["accuracy"]

    def _fitted(self, method: str) -> Theory:
        theory = self.__dict__.get("theory_")
        if theory is None:
            raise FoilkitError(f"FOIL.{method}: this FOIL is not fitted yet; call fit(task) first")
        return theory

    def _check_params(self) -> None:
        for name in ("max_body", "max_vars", "max_clauses"):
            value = getattr(self, name)
            if value is not None and (not isinstance(value, int) or value < 1):
                raise TaskError(f"FOIL: {name} must be a positive int or None, not {value!r}")
        if self.search not in ("greedy", "beam", "auto"):
            raise TaskError(f"FOIL: search must be 'greedy', 'beam' or 'auto', not "
                            f"{self.search!r}")
        if isinstance(self.beam_width, bool) or not isinstance(self.beam_width, int) \
                or self.beam_width < 1:
            raise TaskError(f"FOIL: beam_width must be a positive int, not {self.beam_width!r}")
        if self.negation not in (True, False, "bound", "auto"):
            raise TaskError(f"FOIL: negation must be True, False, 'bound' or 'auto', not "
                            f"{self.negation!r}")
        if self.prune not in (True, False, "foil6"):
            raise TaskError(f"FOIL: prune must be True, False or 'foil6', not {self.prune!r}")
        if isinstance(self.allowance, bool) or not isinstance(self.allowance, int | float) \
                or not self.allowance > 0:
            raise TaskError(f"FOIL: allowance must be a number > 0, not {self.allowance!r}")
        if not 0 <= self.min_accuracy <= 1:
            raise TaskError(f"FOIL: min_accuracy must be in [0, 1], not {self.min_accuracy!r}")
        if not 0 <= self.prune_split < 1:
            raise TaskError(f"FOIL: prune_split must be in [0, 1), not {self.prune_split!r}")
        for name in ("max_depth",):
            value = getattr(self, name)
            if value is not None and (isinstance(value, bool) or not isinstance(value, int)
                                      or value < 1):
                raise TaskError(f"FOIL: {name} must be a positive int or None, not {value!r}")
        for name in ("backups", "max_weak"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise TaskError(f"FOIL: {name} must be an int >= 0, not {value!r}")
        for name in ("max_negatives", "max_tuples"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise TaskError(f"FOIL: {name} must be a positive int, not {value!r}")
        for name in ("determinate_ratio", "max_fp_rate", "min_alt_frac"):
            value = getattr(self, name)
            if value is not None and not 0 <= value <= 1:
                raise TaskError(f"FOIL: {name} must be in [0, 1], not {value!r}")
        if self.time_limit is not None and not self.time_limit >= 0:
            raise TaskError(f"FOIL: time_limit must be >= 0 seconds or None, not "
                            f"{self.time_limit!r}")
        if isinstance(self.verbose, bool) or not isinstance(self.verbose, int) or self.verbose < 0:
            raise TaskError(f"FOIL: verbose must be 0, 1 or 2, not {self.verbose!r}")


class Covering:
    """One fit of FOIL: the task as a Problem, the trace, the deadline, the partial
    definition recursive literals look up, and the covering loop over them.

    It holds the estimator's hyper-parameters as attributes of its own (the
    growers and the beam read them there), with `max_body`, `max_vars` (hidden
    argument included) and `negation` resolved for this task; `trace` and
    `out_of_time()` serve the growers too. `run` returns the learned Theory.
    """

    def __init__(self, params: FOIL, task: Task, start: float) -> None:
        self.__dict__.update(params.get_params(deep=False))
        problem = build_problem(
            task,
            negatives=self.negatives,
            max_negatives=self.max_negatives,
            recursion=self.recursion,
            seed=self.seed,
        )
        self.task = task
        self.problem = problem
        self.trace = Trace(self.verbose, problem)
        self._deadline = None if self.time_limit is None else start + self.time_limit
        self.timed_out_ = self._pass_cut = False
        self._pass_deadline = None
        hidden = 1 if problem.hidden else 0
        self.negation = ("bound" if problem.hidden else True) if self.negation == "auto" \
            else self.negation
        self.max_body = self.max_body or task.max_body
        visible_vars = self.max_vars or task.max_vars or (task.arity + 12)
        self.max_vars = max(visible_vars, task.arity) + hidden

    # -- the covering loop ----------------------------------------------------

    def run(self) -> Theory:
        """Cover, prune and choose among the passes; the theory as a program."""
        task, problem = self.task, self.problem
        self.trace.start(task, int(problem.is_pos.sum()), int((~problem.is_pos).sum()))
        max_clauses = self.max_clauses or task.max_clauses or len(problem.examples)
        grow, test = self._split(problem)
        self._universe = int(grow.sum())
        clauses = self._learn(problem, grow, test, max_clauses)
        self.timed_out_ = self.timed_out_ or self._pass_cut
        # Every head variable bound by a positive literal: the theory runs as a program.
        bodies = [bind_head_variables(problem, c.body, problem.examples[grow]) for c in clauses]
        return Theory(
            [clause_from_lits(task.target, task.arity, problem.hidden, b) for b in bodies],
            target=task.target,
            arity=task.arity,
            interpretations=problem.hidden,
        )

    def _learn(self, problem: Problem, grow, test, max_clauses: int) -> list[Clause]:
        """Cover and prune; for a recursive target, in up to three passes.

        FOIL's partial definition (the target's extension that recursive
        literals look up) is the positive examples. When those are a sample of
        the relation, a first pass without recursion learns clauses whose
        consequences complete the sample; a recursive pass looks up that
        completion, extended by each clause it accepts. The completion may
        hold the flat clauses' coincidences rather than missing positives, and
        these can hide the recursion: when it adds tuples and that pass learns
        no recursive clause nor a theory that fits every training example, a
        last pass looks up the positives alone and unextended, as FOIL does.
        A theory that fits every training example beats one that does not (the
        data are then consistent, and errors are not noise); else the shortest
        (by encoding length, else by errors and size) wins; ties go to the
        earlier pass.
        """
        positives = problem.examples[problem.is_pos]
        self._known, self._extend_known = positives, True
        problem.store.set_rows(problem.target, positives)
        if not problem.recursive:
            return self._cover_and_prune(problem, grow, test, max_clauses)
        flat_problem = replace(
            problem, signatures=[s for s in problem.signatures if s.key != problem.target]
        )
        self.trace.pass_("without recursion")
        # Under a time limit the flat pass gets half of it: else a target whose flat clauses
        # go on and on (reachability: one clause per path length) leaves no time for the
        # recursive pass, which finds its two clauses at once.
        self._share_time(0.5)
        flat = self._cover_and_prune(flat_problem, grow, test, max_clauses)
        self._share_time(None)
        if self.out_of_time():
            return flat
        best = (self._theory_cost(problem, flat, grow), flat)
        completion = self._completion(problem, flat, positives)
        lookups = [completion] if len(completion) == len(positives) else [completion, positives]
        recursive = False
        for known in lookups:
            # Errors are next to last in the cost, with or without its leading bits.
            if known is positives and (recursive or best[0][-2] == 0) or self.out_of_time():
                break
            self._known, self._extend_known = known, known is completion
            problem.store.set_rows(problem.target, known)
            self.trace.pass_(
                f"recursive, calls look up the positives and what those clauses derive "
                f"({len(known)} tuples)"
                if known is completion else f"recursive, calls look up the {len(known)} positives"
            )
            self._share_time(0.5 if known is not lookups[-1] else None)
            theory = self._cover_and_prune(problem, grow, test, max_clauses)
            self._share_time(None)
            recursive = any(calls_target(c.body, problem.target) for c in theory)
            cost = self._theory_cost(problem, theory, grow)
            if _exact_first(cost) < _exact_first(best[0]):
                best = (cost, theory)
        self.trace.theory("chosen", [c.body for c in best[1]], best[0])
        return best[1]

    def _cover_and_prune(self, problem: Problem, grow, test, max_clauses: int) -> list[Clause]:
        clauses = self._cover(problem, grow, test, max_clauses)
        if self.prune == "foil6":
            clauses = sift_clauses(problem, clauses, grow)
        elif self.prune and self.mdl and self.prune_split == 0:
            clauses = prune_theory(problem, clauses, grow, self.out_of_time)
        if self.trace.level:
            cost = self._theory_cost(problem, clauses, grow)
            self.trace.theory("after pruning", [c.body for c in clauses], cost)
        return clauses

    def _completion(self, problem: Problem, clauses: list[Clause], base: np.ndarray):
        """`base` and what `clauses` derive from it, minus the known negatives (`base`
        alone when the clauses cannot be evaluated within the fixpoint's limits)."""
        queries = problem.universe(_UNIVERSE_LIMIT)
        if queries is None:
            queries = problem.examples
        try:
            derived = least_model([c.body for c in clauses], problem.target, problem.store,
                                  queries, base)
        except FoilkitError:
            # Clauses the Datalog engine refuses (a head variable only a negated literal
            # binds) and that are too costly top-down over the whole domain: the recursive
            # pass looks up the positives alone, as FOIL does.
            return base
        negatives = problem.examples[~problem.is_pos]
        return derived[~rows_in(derived, negatives)]

    def _theory_cost(self, problem: Problem, clauses: list[Clause], grow) -> tuple:
        """How a theory compares: by encoding length under its own semantics (a recursive
        theory evaluated to its fixpoint), else by errors, then by literals."""
        theory = Theory(
            [
                clause_from_lits(problem.target[0], problem.target[1] - problem.hidden,
                                 problem.hidden, c.body)
                for c in clauses
            ],
            problem.target[0],
            problem.target[1] - problem.hidden,
            problem.hidden,
        )
        try:
            covered = theory.covers_ids(Store(problem.store.facts), problem.examples[grow])
        except FoilkitError:
            return (math.inf, math.inf, math.inf)  # a theory we cannot evaluate loses
        is_pos = problem.is_pos[grow]
        errors = int((covered != is_pos).sum())
        size = sum(len(c.body) for c in clauses)
        if not self.mdl:
            return (errors, size)
        ncov = int(covered.sum())
        fp = int((covered & ~is_pos).sum())
        bits = mdl.theory_bits([c.bits for c in clauses], ncov, fp, len(covered) - ncov,
                               errors - fp)
        return (bits, errors, size)

    def _cover(self, problem: Problem, grow: np.ndarray, test: np.ndarray, max_clauses: int):
        """Add clauses until the positives are covered or no acceptable clause is left."""
        remaining = problem.is_pos & grow
        clauses: list[Clause] = []
        bar = _progress_bar(self.progress and not self.verbose, int(remaining.sum()))
        trace = self.trace
        self._measure = Measure()
        while remaining.any() and len(clauses) < max_clauses and not self.out_of_time():
            active = remaining | (grow & ~problem.is_pos)
            trace.growing(int(remaining.sum()), int((grow & ~problem.is_pos).sum()))
            clause = self._find_clause(problem, np.flatnonzero(active))
            if clause is None:
                trace.pass_note("no literal gains: covering stops")
                break
            clause = self._prune_clause(problem, clause, active, test)
            covered = body_covers(problem.store, problem.examples, clause.body)
            new = covered & remaining
            false = covered & grow & ~problem.is_pos
            n_new, n_false = int(new.sum()), int(false.sum())
            if not n_new or n_new < self.min_accuracy * (n_new + n_false):
                trace.clause(clause.body, n_new, n_false, "rejected, too inaccurate")
                break
            if not self._passes_test_split(problem, covered, test):
                trace.clause(clause.body, n_new, n_false, "dropped by the held-out split")
                remaining &= ~covered
                continue
            measure = measure_after(problem, [clause.body], problem.examples[active],
                                          self._measure)
            if measure is None:
                trace.clause(clause.body, n_new, n_false, "rejected, its recursion could loop")
                break
            trace.clause(clause.body, n_new, n_false, "accepted")
            self._measure = measure
            clauses.append(clause)
            if problem.recursive and self._extend_known:
                self._update_partial_definition(problem, clauses)
                covered = body_covers(problem.store, problem.examples, clause.body)
            remaining &= ~covered
            bar.update(int(new.sum()))
        bar.close()
        return clauses

    def _find_clause(self, problem: Problem, active: np.ndarray) -> Clause | None:
        """Grow a clause greedily (with backups); with `search` "beam", or "auto" when the
        greedy clause still covers negatives, also search a beam and keep the beam's
        clause where it encodes the active examples in fewer bits (its literals, the
        negatives it covers, the positives it leaves): an exact clause that only
        chases noise costs more than the errors it removes."""
        grower = Grower(self, problem, self._measure, self._universe)
        clause = grower.grow(active) if self.search != "beam" else None
        if self.search == "greedy" or self.out_of_time():
            return clause
        is_pos = problem.is_pos[active]
        if clause is not None and self.search == "auto":
            covered = covered_examples(clause.table, len(active))
            if not (covered & ~is_pos).any():
                return clause
        beamed = beam_clause(grower, active, self.beam_width, self.max_body or _BEAM_DEPTH)
        if beamed is None:
            return clause
        if clause is not None and self._clause_cost(clause, is_pos) <= \
                self._clause_cost(beamed, is_pos):
            return clause
        self.trace.pass_note(f"beam search found {self.trace.clause_text(beamed.body)}")
        return beamed

    def _clause_cost(self, clause: Clause, is_pos: np.ndarray) -> float:
        covered = covered_examples(clause.table, len(is_pos))
        n = int(covered.sum())
        fp = int((covered & ~is_pos).sum())
        fn = int((~covered & is_pos).sum())
        return clause.bits + mdl.exception_bits(n, fp, len(is_pos) - n, fn)

    def _update_partial_definition(self, problem: Problem, clauses: list[Clause]) -> None:
        """Extend the partial definition by what the accepted clauses derive."""
        try:
            problem.store.set_rows(problem.target, self._completion(problem, clauses, self._known))
        except FoilkitError:
            problem.store.set_rows(problem.target, self._known)  # too costly to complete

    # -- pruning --------------------------------------------------------------

    def _prune_clause(self, problem, clause: Clause, active: np.ndarray, test: np.ndarray):
        """Drop literals, last first, whose removal admits no more negatives; on a held-out
        test split, whose removal does not raise the false-positive rate there."""
        store, examples = problem.store, problem.examples
        held_out = bool(test.any())
        judge = test if held_out else active
        tuples = examples[judge]
        tuples.flags.writeable = False  # asked about again and again: body_covers keeps its digest
        neg = ~problem.is_pos[judge]

        def errors(body: list[Lit]) -> float:
            covered = body_covers(store, tuples, body)
            fp = int((covered & neg).sum())
            return fp / max(int(covered.sum()), 1) if held_out else fp

        def terminates(body: list[Lit]) -> bool:
            return measure_after(problem, [body], examples[active],
                                       self._measure) is not None

        current = errors(clause.body)
        for i in reversed(range(len(clause.body))):
            trial = without_literal(clause.body, i, len(problem.head_types))
            if not trial:
                continue
            if self.out_of_time():
                break
            score = errors(trial)
            if score <= current and terminates(trial):
                clause.drop_literal(i, trial)
                current = score
        return clause

    # -- helpers --------------------------------------------------------------

    def _split(self, problem: Problem) -> tuple[np.ndarray, np.ndarray]:
        """Grow and test masks over the examples; a stratified, seeded split."""
        n = len(problem.examples)
        if not self.prune_split:
            return np.ones(n, bool), np.zeros(n, bool)
        rng = np.random.default_rng(self.seed)
        test = np.zeros(n, bool)
        for label in (True, False):
            idx = np.flatnonzero(problem.is_pos == label)
            k = int(round(len(idx) * self.prune_split))
            if len(idx) - k >= 1:
                test[rng.choice(idx, size=k, replace=False)] = True
        return ~test, test

    def _passes_test_split(self, problem: Problem, covered: np.ndarray, test: np.ndarray) -> bool:
        if self.max_fp_rate is None or not test.any():
            return True
        hits = covered & test
        if not hits.any():
            return True
        return (hits & ~problem.is_pos).sum() / hits.sum() <= self.max_fp_rate

    def _share_time(self, share: float | None) -> None:
        """Give the next pass `share` of the time left (None: all of it); a pass cut
        short marks the result as timed out."""
        self._pass_deadline = None
        if share is not None and self._deadline is not None:
            now = time.perf_counter()
            self._pass_deadline = now + share * max(self._deadline - now, 0.0)

    def out_of_time(self) -> bool:
        now = time.perf_counter()
        if self._deadline is not None and now > self._deadline:
            self.timed_out_ = True
        if self._pass_deadline is not None and now > self._pass_deadline:
            self._pass_cut = True
            return True
        return self.timed_out_


def _exact_first(cost: tuple) -> tuple:
    # Errors are next to last in a theory's cost.
    return (cost[-2] != 0, *cost)


class _NoBar:
    def update(self, n: int) -> None:
        pass

    def close(self) -> None:
        pass


def _progress_bar(enabled: bool, total: int):
    if not (enabled and sys.stderr.isatty()):
        return _NoBar()
    try:
        from tqdm import tqdm
    except ImportError:  # tqdm is not a core dependency: no bar without it
        return _NoBar()

    return tqdm(total=total, desc="FOIL positives covered", unit="ex", leave=False)
