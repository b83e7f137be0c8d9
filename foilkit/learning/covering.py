"""FOIL's covering loop: clauses grown one at a time until the positives are covered.

`Covering` is one fit of `foilkit.learning.foil.FOIL`: it resolves the
estimator's hyper-parameters for the task, runs the loop (in up to three passes
for a recursive target), prunes, and returns the learned `Theory`. The
estimator keeps only that theory; this search state is dropped with the fit.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

from ..errors import FoilkitError
from ..estimator import Estimator
from ..facts.bindings import Lit, Store, body_covers, covered_examples
from ..facts.codec import rows_in
from ..progress import progress_bar
from . import mdl
from .candidates import without_literal
from .clause_state import Clause
from .clauses import clause_from_lits
from .fixpoint import least_model
from .grow import Grower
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

# What a theory must save on the empty one's code to count as compressing the examples:
# less than a bit is below what the encoding tells apart (as for the grower's near ties).
_SAVED_BITS = 1.0

# Head tuples up to which the partial definition is completed over the whole type domain.
_UNIVERSE_LIMIT = 200_000


class Covering:
    """One fit of FOIL: the task as a Problem, the trace, the deadline, the partial
    definition recursive literals look up, and the covering loop over them.

    It holds the estimator's hyper-parameters as attributes of its own (the
    growers and the beam read them there), with `max_body`, `max_vars` (hidden
    argument included) and `negation` resolved for this task; `trace` and
    `out_of_time()` serve the growers too. `run` returns the learned Theory and
    sets `exact_` (it fits every training example) and `compresses_` (under `mdl`,
    whether a theory with training errors encodes the examples in fewer bits than
    the empty one, which lists the positives; None when not asked).
    """

    def __init__(self, params: Estimator, task: Task, start: float,
                 use_mdl: bool | None = None) -> None:
        self.__dict__.update(params.get_params(deep=False))
        self.mdl = bool(self.mdl) if use_mdl is None else use_mdl  # "auto" runs with it first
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
        cost = self._theory_cost(problem, clauses, grow)
        self.exact_ = cost[-2] == 0
        self.compresses_ = None
        if self.mdl and not self.exact_:
            n, p = int(grow.sum()), int((problem.is_pos & grow).sum())
            self.compresses_ = cost[0] < mdl.theory_bits([], 0, 0, n, p) - _SAVED_BITS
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
        bar = progress_bar(self.progress and not self.verbose, int(remaining.sum()),
                           "FOIL positives covered", "ex")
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
