"""FOIL: learn a disjunction of Horn clauses by covering, one greedy literal at a time.

Quinlan's algorithm (1990) with the refinements of FOIL 6 (Quinlan and
Cameron-Jones): cover the positives one clause at a time; grow each clause
by the literal of highest information gain, adding determinate literals when
nothing gains enough; stop growing when no negative is left, the clause is
as long as allowed, or its encoding would cost more than the positives it
covers; then prune literals and clauses that do not pay for themselves.

    >>> from foilkit.facts import FactBase
    >>> from foilkit.task import Task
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
from dataclasses import dataclass, field, replace

import numpy as np

from . import mdl
from .bindings import (
    Lit,
    Store,
    Table,
    body_covers,
    covered_examples,
    extend,
    extension_counts,
)
from .candidates import literal_shape, without_literal
from .errors import FoilkitError, TaskError
from .gain import foil_gain, info
from .problem import Problem, build_problem
from .pruning import prune_theory
from .recursion import Measure, calls_target, literal_orders, measure_after
from .scoring import Scored, score_candidates
from .task import Task
from .theory import Theory, clause_from_lits, derive, row_keys
from .trace import Trace

# Chosen literals in a row that may leave the negative examples covered unchanged.
_PATIENCE = 3

# Literals whose gains are within this many bits of the best are near ties (at most
# _NEAR_TIES of them), told apart by the examples they separate.
_NEAR_BITS = 1.0
_NEAR_TIES = 8

# Head tuples up to which the partial definition is completed over the whole type domain.
_UNIVERSE_LIMIT = 200_000


@dataclass
class _Clause:
    """A clause being grown: its body, variable types, bindings and encoding cost."""

    body: list[Lit]
    var_types: list[str]
    table: Table
    # Candidates each literal was chosen from; 0 for determinate literals, which
    # cost nothing (FOIL 6): they only name values that the clause already fixes.
    choices: list[int] = field(default_factory=list)
    # Where the theory's recursive literals, this clause's included, all decrease.
    measure: Measure = field(default_factory=Measure)

    @property
    def bits(self) -> float:
        return mdl.clause_bits(self.choices)


class FOIL:
    """Quinlan's FOIL as refined in FOIL 6, on vectorised binding tables.

    Hyper-parameters (None takes the task's bias, then the default):
    `max_body` literals per clause (10), `max_vars` visible variables per
    clause (head arity + 10), `max_clauses`; `min_accuracy` of an accepted
    clause; `mdl` encoding-length stopping and pruning; `negatives` "auto"
    (given when the task has them), "given" or "closed_world", with
    `max_negatives` sampled by `seed`; `negation`, `equality`, `thresholds`,
    `determinate` (added when the best gain is under `determinate_ratio` of
    the maximum possible), `recursion`; `prune`; `prune_split` > 0 holds out
    that fraction of the examples to prune literals on (as the modal layer
    does, 0.25) and drops clauses whose false-positive rate there exceeds
    `max_fp_rate`; `time_limit` seconds; `progress` bar on a terminal;
    `verbose` 1 or 2 reports the learner's steps on standard error
    (`foilkit.trace`).

    Literals are chosen by FOIL gain. Gains within a bit of the best count as
    ties: these go to the literal that separates more examples (its gain
    counted on examples, not bindings), then to more new variables, then to
    positive literals. A recursive literal is admitted, and kept by pruning,
    only while all the theory's recursive literals decrease one lexicographic
    measure of the arguments, each position in a well-founded order, so
    learned programs also terminate when run top-down (on a type that is not
    numeric, while new data keep the order its pairs formed;
    `foilkit.recursion`).

    Learned: `theory_`, `n_examples_`, `seconds_`, `timed_out_`.
    """

    def __init__(
        self,
        *,
        max_body: int | None = None,
        max_vars: int | None = None,
        max_clauses: int | None = None,
        min_accuracy: float = 0.8,
        mdl: bool = True,
        negatives: str = "auto",
        max_negatives: int = 20000,
        negation: bool = True,
        equality: bool = True,
        thresholds: bool = True,
        determinate: bool = True,
        determinate_ratio: float = 0.5,
        recursion: bool = True,
        prune: bool = True,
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
        self.negatives = negatives
        self.max_negatives = max_negatives
        self.negation = negation
        self.equality = equality
        self.thresholds = thresholds
        self.determinate = determinate
        self.determinate_ratio = determinate_ratio
        self.recursion = recursion
        self.prune = prune
        self.prune_split = prune_split
        self.max_fp_rate = max_fp_rate
        self.seed = seed
        self.time_limit = time_limit
        self.progress = progress
        self.verbose = verbose

    # -- the covering loop ----------------------------------------------------

    def fit(self, task) -> FOIL:
        """Learn a theory of `task.target` from its examples; returns self."""
        start = time.perf_counter()
        self._check_params()
        if not isinstance(task, Task):
            hint = " (Task.from_directory(path) reads a task directory)" if isinstance(
                task, str | os.PathLike) else ""
            raise TypeError(f"FOIL.fit: task must be a foilkit Task{hint}, not "
                            f"{type(task).__name__}")
        problem = build_problem(
            task,
            negatives=self.negatives,
            max_negatives=self.max_negatives,
            recursion=self.recursion,
            seed=self.seed,
        )
        self._problem = problem
        self._trace = Trace(self.verbose, problem)
        self._trace.start(task, int(problem.is_pos.sum()), int((~problem.is_pos).sum()))
        self._deadline = None if self.time_limit is None else start + self.time_limit
        self.timed_out_ = False
        hidden = 1 if problem.hidden else 0
        self._max_body = self.max_body or task.max_body
        visible_vars = self.max_vars or task.max_vars or (task.arity + 10)
        self._max_vars = max(visible_vars, task.arity) + hidden
        max_clauses = self.max_clauses or task.max_clauses or len(problem.examples)
        grow, test = self._split(problem)
        clauses = self._learn(problem, grow, test, max_clauses)
        self.theory_ = Theory(
            [clause_from_lits(task.target, task.arity, problem.hidden, c.body) for c in clauses],
            target=task.target,
            arity=task.arity,
            interpretations=problem.hidden,
        )
        self.n_examples_ = len(problem.examples)
        self.seconds_ = time.perf_counter() - start
        return self

    def _learn(self, problem: Problem, grow, test, max_clauses: int) -> list[_Clause]:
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
        The shortest theory (by encoding length, else by errors and size)
        wins; ties go to the earlier pass.
        """
        positives = problem.examples[problem.is_pos]
        self._known, self._extend_known = positives, True
        problem.store.set_rows(problem.target, positives)
        if not problem.recursive:
            return self._cover_and_prune(problem, grow, test, max_clauses)
        flat_problem = replace(
            problem, signatures=[s for s in problem.signatures if s.key != problem.target]
        )
        self._trace.pass_("without recursion")
        flat = self._cover_and_prune(flat_problem, grow, test, max_clauses)
        best = (self._theory_cost(problem, flat, grow), flat)
        completion = self._completion(problem, flat, positives)
        lookups = [completion] if len(completion) == len(positives) else [completion, positives]
        recursive = False
        for known in lookups:
            # Errors are next to last in the cost, with or without its leading bits.
            if known is positives and (recursive or best[0][-2] == 0):
                break
            self._known, self._extend_known = known, known is completion
            problem.store.set_rows(problem.target, known)
            self._trace.pass_(
                f"recursive, calls look up the positives and what those clauses derive "
                f"({len(known)} tuples)"
                if known is completion else f"recursive, calls look up the {len(known)} positives"
            )
            theory = self._cover_and_prune(problem, grow, test, max_clauses)
            recursive = any(calls_target(c.body, problem.target) for c in theory)
            cost = self._theory_cost(problem, theory, grow)
            if cost < best[0]:
                best = (cost, theory)
        self._trace.theory("chosen", [c.body for c in best[1]], best[0])
        return best[1]

    def _cover_and_prune(self, problem: Problem, grow, test, max_clauses: int) -> list[_Clause]:
        clauses = self._cover(problem, grow, test, max_clauses)
        if self.prune and self.mdl and self.prune_split == 0:
            clauses = prune_theory(problem, clauses, grow)
        if self._trace.level:
            cost = self._theory_cost(problem, clauses, grow)
            self._trace.theory("after pruning", [c.body for c in clauses], cost)
        return clauses

    def _completion(self, problem: Problem, clauses: list[_Clause], base: np.ndarray):
        """`base` and what `clauses` derive from it, minus the known negatives."""
        queries = problem.universe(_UNIVERSE_LIMIT)
        if queries is None:
            queries = problem.examples
        derived = derive([c.body for c in clauses], problem.target, problem.store, queries,
                              base)
        negatives = problem.examples[~problem.is_pos]
        return derived[~np.isin(row_keys(derived), row_keys(negatives))]

    def _theory_cost(self, problem: Problem, clauses: list[_Clause], grow) -> tuple:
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
            covered = theory._covers_ids(Store(problem.store.facts), problem.examples[grow])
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
        clauses: list[_Clause] = []
        bar = _progress_bar(self.progress and not self.verbose, int(remaining.sum()))
        trace = self._trace
        self._measure = Measure()
        while remaining.any() and len(clauses) < max_clauses and not self._out_of_time():
            active = remaining | (grow & ~problem.is_pos)
            trace.growing(int(remaining.sum()), int((grow & ~problem.is_pos).sum()))
            clause = self._grow_clause(problem, np.flatnonzero(active))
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

    # -- growing one clause ---------------------------------------------------

    def _grow_clause(self, problem: Problem, active: np.ndarray) -> _Clause | None:
        """Specialise the most general clause until it covers no negative."""
        tuples = problem.examples[active]
        clause = _Clause([], list(problem.head_types), Table.start(tuples),
                         measure=self._measure.copy())
        is_pos = problem.is_pos[active]
        total = len(active)
        best_state = (len(active), 0, clause.table, 0)  # negatives covered, body length, ...
        stalled = 0
        while not self._full(clause) and not self._out_of_time():
            pos_rows = is_pos[clause.table.origin]
            p0 = int(pos_rows.sum())
            n0 = len(pos_rows) - p0
            if n0 == 0 or p0 == 0:
                break
            scored, n_candidates = score_candidates(
                problem,
                clause.body,
                clause.var_types,
                clause.table,
                pos_rows,
                max_vars=self._max_vars,
                negation=self.negation,
                equality=self.equality,
                thresholds=self.thresholds,
            )
            best = max(scored, key=lambda s: s.rank, default=None)
            max_gain = p0 * float(info(p0, n0))
            if self.determinate and (best is None or best.gain < self.determinate_ratio * max_gain):
                added = self._add_determinate_literals(problem, clause, scored)
                if added:
                    self._trace.added(clause.body, added, None, clause.table, is_pos)
                    continue
            chosen = self._choose_literal(problem, clause, scored, is_pos, total, n_candidates)
            if chosen is None:
                break
            self._add_literal(problem, clause, chosen.lit, n_candidates)
            self._trace.added(clause.body, 1, chosen.gain, clause.table, is_pos)
            # Literals that multiply bindings without excluding a negative example
            # are how noise makes FOIL ramble; after a few, go back and stop.
            negatives = int((covered_examples(clause.table, total) & ~is_pos).sum())
            if negatives < best_state[0]:
                best_state = (negatives, len(clause.body), clause.table, len(clause.var_types))
                stalled = 0
            else:
                stalled += 1
                if stalled >= _PATIENCE:
                    _, length, clause.table, n_vars = best_state
                    del clause.body[length:], clause.choices[length:], clause.var_types[n_vars:]
                    break
        return clause if clause.body else None

    def _choose_literal(self, problem, clause, scored, is_pos, total, n_candidates):
        """The literal of highest gain that is allowed: positive gain, affordable, terminating.

        Once the clause is accurate enough to be accepted, a literal that loses
        positive examples must save more bits on the clause's false positives than
        it takes to encode, or it only chases noise. The positives it loses are
        not charged: they stay open for the next clause.
        """
        covered = covered_examples(clause.table, total)
        covered_pos = int((covered & is_pos).sum())
        n_covered = int(covered.sum())
        accurate = n_covered and covered_pos >= self.min_accuracy * n_covered

        def errors_bits(pos: int, neg: int) -> float:
            return mdl.exception_bits(pos + neg, neg, 0, 0)  # the covered examples only

        before = errors_bits(covered_pos, n_covered - covered_pos)
        floor = math.log2(max(n_candidates, 2)) if self.mdl and accurate else None
        bits = mdl.clause_bits([*clause.choices, n_candidates])
        # No literal keeps more positives than the clause covers; C(total, p) peaks at
        # p = total / 2. When even that many do not pay for the clause, none will.
        if self.mdl and bits > mdl.explicit_bits(min(covered_pos, total // 2), total):
            return None
        ranked = sorted(scored, key=lambda s: s.rank, reverse=True)
        kept_by: dict[Lit, np.ndarray] = {}

        def kept_of(lit: Lit) -> np.ndarray:
            """The examples that keep a binding once `lit` joins the clause."""
            if lit not in kept_by:
                counts = extension_counts(problem.store, clause.table, lit)
                kept_by[lit] = np.zeros(total, dtype=bool)
                kept_by[lit][clause.table.origin[counts > 0]] = True
            return kept_by[lit]

        near_ties = _near_ties_by_examples(ranked, is_pos, covered_pos, n_covered, kept_of)
        for s in near_ties:
            if s.gain <= 0:
                return None
            if s.extensions > self.max_tuples:
                continue
            kept = kept_of(s.lit)
            kept_pos = int((kept & is_pos).sum())
            if floor is not None and kept_pos < covered_pos:
                kept_neg = int((kept & ~is_pos).sum())
                if before - errors_bits(kept_pos, kept_neg) <= floor:
                    return None
            if self.mdl and bits > mdl.explicit_bits(kept_pos, total):
                continue
            if s.lit.key == problem.target and not self._terminates(problem, clause, s.lit):
                continue
            return s
        return None

    def _add_determinate_literals(self, problem, clause: _Clause, scored):
        """Add every determinate literal: new variables, exactly one extension per positive
        binding and at most one per negative. They cost no bits (FOIL 6); pruning drops the
        ones that end up unused. Returns how many were added."""
        width = clause.table.width
        present = set()
        w = len(problem.head_types)
        for lit in clause.body:
            present.add(literal_shape(lit, w))
            w += lit.new_vars(w)
        added = 0
        for s in sorted(scored, key=lambda s: _determinate_priority(s, width, problem.target)):
            if s.lit.is_comparison or s.lit.negated or s.new_vars == 0:
                continue
            if clause.table.width + s.new_vars > self._max_vars or self._full(clause):
                break
            if not s.determinate:
                continue
            shape = literal_shape(s.lit, width)
            if shape in present:
                continue
            present.add(shape)
            shift = clause.table.width - width
            lit = Lit(s.lit.pred, tuple(a + shift if a >= width else a for a in s.lit.args))
            if lit.key == problem.target and not self._terminates(problem, clause, lit):
                continue
            table = extend(problem.store, clause.table, lit)
            if _duplicates_a_column(table, clause.table.width):
                continue
            self._add_literal(problem, clause, lit, 0, table)
            added += 1
        return added

    def _full(self, clause: _Clause) -> bool:
        return self._max_body is not None and len(clause.body) >= self._max_body

    def _add_literal(self, problem, clause: _Clause, lit: Lit, n_candidates: int, table=None):
        width = clause.table.width
        if lit.key == problem.target and not lit.is_comparison:
            clause.measure.commit(literal_orders(problem, clause.table, lit))
        clause.table = extend(problem.store, clause.table, lit) if table is None else table
        if not lit.is_comparison:
            sig = next(s for s in problem.signatures if s.key == lit.key)
            seen = set()
            for var, tname in zip(lit.args, sig.types, strict=True):
                if var >= width and var not in seen:
                    seen.add(var)
                    clause.var_types.append(tname)
        clause.body.append(lit)
        clause.choices.append(n_candidates)

    def _update_partial_definition(self, problem: Problem, clauses: list[_Clause]) -> None:
        """Extend the partial definition by what the accepted clauses derive."""
        try:
            problem.store.set_rows(problem.target, self._completion(problem, clauses, self._known))
        except FoilkitError:
            problem.store.set_rows(problem.target, self._known)  # too costly to complete

    def _terminates(self, problem: Problem, clause: _Clause, lit: Lit) -> bool:
        """FOIL's guard on a recursive literal: some argument it takes from the clause must
        decrease in a well-founded order over the bindings, in a lexicographic measure that
        every recursive literal of the theory so far decreases too (`foilkit.recursion`)."""
        return clause.measure.admits(literal_orders(problem, clause.table, lit))

    # -- pruning --------------------------------------------------------------

    def _prune_clause(self, problem, clause: _Clause, active: np.ndarray, test: np.ndarray):
        """Drop literals, last first, whose removal admits no more negatives; on a held-out
        test split, whose removal does not raise the false-positive rate there."""
        store, examples = problem.store, problem.examples
        held_out = bool(test.any())
        judge = test if held_out else active
        tuples = examples[judge]
        neg = ~problem.is_pos[judge]

        def errors(body: list[Lit]) -> float:
            covered = body_covers(store, tuples, body)
            fp = int((covered & neg).sum())
            return fp / max(int(covered.sum()), 1) if held_out else fp

        def terminates(body: list[Lit]) -> bool:
            return measure_after(problem, [body], examples[active],
                                       self._measure) is not None

        body, choices = list(clause.body), list(clause.choices)
        current = errors(body)
        for i in reversed(range(len(body))):
            trial = without_literal(body, i, len(problem.head_types))
            if not trial:
                continue
            score = errors(trial)
            if score <= current and terminates(trial):
                body, choices, current = trial, choices[:i] + choices[i + 1 :], score
        clause.body, clause.choices = body, choices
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

    def _out_of_time(self) -> bool:
        if self._deadline is not None and time.perf_counter() > self._deadline:
            self.timed_out_ = True
        return self.timed_out_

    def _check_params(self) -> None:
        for name in ("max_body", "max_vars", "max_clauses"):
            value = getattr(self, name)
            if value is not None and (not isinstance(value, int) or value < 1):
                raise TaskError(f"FOIL: {name} must be a positive int or None, not {value!r}")
        if not 0 <= self.min_accuracy <= 1:
            raise TaskError(f"FOIL: min_accuracy must be in [0, 1], not {self.min_accuracy!r}")
        if not 0 <= self.prune_split < 1:
            raise TaskError(f"FOIL: prune_split must be in [0, 1), not {self.prune_split!r}")
        for name in ("max_negatives", "max_tuples"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise TaskError(f"FOIL: {name} must be a positive int, not {value!r}")
        for name in ("determinate_ratio", "max_fp_rate"):
            value = getattr(self, name)
            if value is not None and not 0 <= value <= 1:
                raise TaskError(f"FOIL: {name} must be in [0, 1], not {value!r}")
        if self.time_limit is not None and not self.time_limit >= 0:
            raise TaskError(f"FOIL: time_limit must be >= 0 seconds or None, not "
                            f"{self.time_limit!r}")
        if isinstance(self.verbose, bool) or not isinstance(self.verbose, int) or self.verbose < 0:
            raise TaskError(f"FOIL: verbose must be 0, 1 or 2, not {self.verbose!r}")


def _near_ties_by_examples(ranked: list[Scored], is_pos: np.ndarray, p0: int, covered: int,
                           kept_of) -> list[Scored]:
    """`ranked` with the literals within a bit of the best gain reordered by their gain
    counted on examples instead of bindings (`p0` of the `covered` examples are
    positive; `kept_of(lit)` flags the examples left once `lit` joins the clause).

    Tuple-weighted gain rewards a literal that multiplies positive bindings more than
    negative ones; on a few examples that is often coincidence (how many parents a
    person happens to have), not separation. A bit is below what the encoding can tell
    apart, so among such near ties the literal that separates more examples wins.
    """
    if not ranked or ranked[0].gain <= 0:
        return ranked
    near = 0
    while (near < min(len(ranked), _NEAR_TIES)
           and ranked[near].gain >= ranked[0].gain - _NEAR_BITS):
        near += 1
    if near < 2:
        return ranked
    def example_gain(s: Scored) -> float:
        kept = kept_of(s.lit)
        p1 = int((kept & is_pos).sum())
        return round(float(foil_gain(p1, p0, covered - p0, p1, int(kept.sum()) - p1)), 9)

    head = sorted(ranked[:near], key=lambda s: (example_gain(s), s.rank), reverse=True)
    return head + ranked[near:]


def _determinate_priority(s: Scored, width: int, target: tuple) -> tuple:
    # Recursive calls and literals on the newest variables first: they lead deeper.
    return (s.lit.key != target, -s.newest, s.new_vars, s.order)


def _duplicates_a_column(table: Table, width: int) -> bool:
    """Does a column from `width` on repeat an earlier column (a variable we already have)?"""
    for new in table.cols[width:]:
        if any(np.array_equal(new, old) for old in table.cols[:width]):
            return True
    return False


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
