"""Growing one clause: FOIL 6's GrowNewClause, with its backups and its saved clause.

The clause starts with an empty body and takes, step by step, the literal of
highest gain (`foilkit.learning.scoring`), or every determinate literal when nothing
gains enough. Two FOIL 6 mechanisms keep one bad choice from losing a clause:

- **the saved clause**: every candidate that would make a clause accurate
  enough to accept (and that pays for its bits) is a saveable clause; the
  most accurate, then most covering, is kept, and replaces the grown clause
  at the end if the grown one is worse;
- **backups**: literals whose gain comes within `min_alt_frac` of the chosen
  one are remembered (at most `backups` of them, best first by the gain on
  examples since the clause began); when the clause cannot be completed and
  nothing saveable was seen, growing restarts from the best of them.
"""

from __future__ import annotations

import functools
import gc
from dataclasses import dataclass

import numpy as np

from ..facts.bindings import Lit, covered_examples, extend
from ..facts.joins import Table
from . import mdl
from .candidates import literal_shape
from .clause_state import Clause
from .gain import foil_gain, info
from .problem import Problem
from .recursion import Measure, literal_orders
from .scoring import Scored, score_candidates

# Literals whose gains are within this many bits of the best are near ties (at most
# _NEAR_TIES of them), told apart by the examples they separate.
_NEAR_BITS = 1.0
_NEAR_TIES = 8

# Alternatives remembered from one step (FOIL 6's MAXPOSSLIT - 1).
_ALTS_PER_STEP = 4

# Variables of free determinate literals a clause may hold beyond `max_vars`. Each
# widens every later candidate enumeration: on qs44, 4 of them learn the exact theory in
# a quarter of the time that 2 * max_vars takes.
_FREE_VARS = 4
# FOIL 6's MAXVARS: the most variables a clause being grown may name.
_MAX_WIDTH = 52


@dataclass
class _Branch:
    """A clause to grow later: a copy of a clause and the literal to add to it."""

    clause: Clause
    lit: Lit
    cost: float


def without_cyclic_gc(function):
    """`function`, run with Python's cyclic garbage collector paused.

    Each step of growing a clause makes a record for every candidate literal (on ncm
    tens of thousands: `Scored`, `Lit`, their tuples) and drops them at the next step.
    None is in a reference cycle, so reference counting frees them all; but every
    collection of the cyclic collector walks all that are alive, which took a tenth of
    the instructions of a fit on ncm.
    """

    @functools.wraps(function)
    def paused(*args, **kwargs):
        if not gc.isenabled():
            return function(*args, **kwargs)
        gc.disable()
        try:
            return function(*args, **kwargs)
        finally:
            gc.enable()

    return paused


class Grower:
    """Grows clauses for one covering pass of `learner` (a `FOIL`) on `problem`."""

    def __init__(self, learner, problem: Problem, measure: Measure, universe: int) -> None:
        self.learner = learner
        self.problem = problem
        self.measure = measure
        # The training examples at the start of the covering, FOIL 6's `AllTuples`: the
        # positives a clause covers are coded among all of them, for every clause.
        self.universe = universe

    # -- one clause, with backups -------------------------------------------------

    @without_cyclic_gc
    def grow(self, active: np.ndarray) -> Clause | None:
        """Specialise the most general clause on the `active` examples until it covers
        no negative; None when no literal could be added."""
        problem, learner = self.problem, self.learner
        self._is_pos = problem.is_pos[active]
        self._total = len(active)
        self._p_start = int(self._is_pos.sum())
        self._n_start = self._total - self._p_start
        self._alternatives: list[tuple[float, int, _Branch]] = []
        self._saved: tuple[tuple, _Branch] | None = None
        clause = self.start_clause(active)
        recovers = learner.backups
        while self._extend(clause) and self._saved is None and self._alternatives \
                and recovers > 0 and not learner.out_of_time():
            recovers -= 1
            branch = self._alternatives.pop(0)[2]
            clause = self._restore(branch)
            learner.trace.recover(clause.body)
        clause = self._better_of(clause)
        return clause if clause.body else None

    def start_clause(self, active: np.ndarray) -> Clause:
        """The most general clause: an empty body over the `active` examples."""
        head = self.problem.head_types
        return Clause([], list(head), [0] * len(head),
                      Table.start(self.problem.examples[active]), measure=self.measure.copy())

    def _extend(self, clause: Clause) -> bool:
        """Add literals to `clause` until it covers no negative or none may be added;
        True when it still covers negatives (it could not be completed)."""
        learner, is_pos, total = self.learner, self._is_pos, self._total
        best_state = (self._total, 0, clause.table, 0)  # negatives covered, body length, ...
        stalled = 0
        while not self._full(clause) and not learner.out_of_time():
            pos_rows = is_pos[clause.table.origin]
            p0 = int(pos_rows.sum())
            n0 = len(pos_rows) - p0
            if n0 == 0 or p0 == 0:
                return False
            scored, cheapest = self._score(clause, pos_rows)
            self._note_saveable(clause, scored)
            best = max(scored, key=lambda s: s.rank, default=None)
            max_gain = p0 * float(info(p0, n0))
            if learner.determinate and (best is None
                                        or best.gain < learner.determinate_ratio * max_gain):
                added = self._add_determinate_literals(clause, scored)
                if added:
                    learner.trace.added(clause.body, added, None, clause.table, is_pos)
                    continue
            choices = self._choose_literals(clause, scored, cheapest)
            if not choices:
                break
            for alternative in choices[1:]:
                self._remember(clause, alternative)
            chosen = choices[0]
            self.add_literal(clause, chosen.lit, chosen.bits)
            learner.trace.added(clause.body, 1, chosen.gain, clause.table, is_pos)
            # Literals that multiply bindings without excluding a negative example
            # are how noise makes FOIL ramble; after a few, go back and stop.
            negatives = int((covered_examples(clause.table, total) & ~is_pos).sum())
            if negatives < best_state[0]:
                best_state = (negatives, len(clause.body), clause.table, len(clause.var_types))
                stalled = 0
            else:
                stalled += 1
                if stalled >= learner.max_weak:
                    _, length, clause.table, n_vars = best_state
                    del clause.body[length:], clause.costs[length:], clause.free[length:]
                    del clause.var_types[n_vars:], clause.depths[n_vars:]
                    break
        pos_rows = is_pos[clause.table.origin]
        return bool(len(pos_rows)) and not pos_rows.all()

    def _score(self, clause: Clause, pos_rows: np.ndarray) -> tuple[list[Scored], float]:
        """The candidates within the variable budget, scored. Variables of free
        determinate literals that nothing reads yet do not count; a candidate that reads
        one pays for it and for what its literal introduced."""
        learner, problem = self.learner, self.problem
        head = len(problem.head_types)
        budget = clause.var_budget(head)
        slack = clause.table.width - budget.count
        return score_candidates(
            problem, clause.body, clause.var_types, clause.table, pos_rows,
            max_vars=min(learner.max_vars + slack, self._scratch_vars()),
            negation=learner.negation, equality=learner.equality,
            thresholds=learner.thresholds, depths=clause.depths, max_depth=learner.max_depth,
            budget=(budget, learner.max_vars) if slack else None,
        )

    def _scratch_vars(self) -> int:
        """The table's width limit, free determinate variables included."""
        return max(self.learner.max_vars, min(self.learner.max_vars + _FREE_VARS, _MAX_WIDTH))

    # -- choosing literals ----------------------------------------------------------

    def _choose_literals(self, clause: Clause, scored: list[Scored], cheapest: float):
        """The allowed literals (positive gain, affordable, terminating), best first: the
        one to add, then those within `min_alt_frac` of its gain, the backups.
        `cheapest`: the fewest bits a candidate's encoding test charges.

        Once the clause is accurate enough to be accepted, a literal that loses
        positive examples must save more bits on the clause's false positives than
        it takes to encode (its `bits`, before the clause's discount for order), or
        it only chases noise. The positives it loses are not charged: they stay open
        for the next clause.
        """
        learner, total = self.learner, self._total
        covered = covered_examples(clause.table, total)
        covered_pos = int((covered & self._is_pos).sum())
        n_covered = int(covered.sum())
        accurate = n_covered and covered_pos >= learner.min_accuracy * n_covered

        def errors_bits(pos: int, neg: int) -> float:
            return mdl.exception_bits(pos + neg, neg, 0, 0)  # the covered examples only

        before = errors_bits(covered_pos, n_covered - covered_pos)
        floor = learner.mdl and accurate
        bits = clause.bits
        # No literal keeps more positives than the clause covers; C(n, p) peaks at
        # p = n / 2. When even that many do not pay for the cheapest, none will.
        if not self.affordable(bits + mdl.added_bits(clause.costs, cheapest),
                               min(covered_pos, self.universe // 2)):
            return []
        ranked = sorted(scored, key=lambda s: s.rank, reverse=True)
        out: list[Scored] = []
        for s in _near_ties_by_examples(ranked, covered_pos, n_covered):
            if s.gain <= 0 or (out and (s.gain < learner.min_alt_frac * out[0].gain
                                        or len(out) > _ALTS_PER_STEP)):
                break
            if s.extensions > learner.max_tuples:
                continue
            if floor and s.kept_pos < covered_pos:
                if before - errors_bits(s.kept_pos, s.kept_neg) <= max(s.bits, 1.0):
                    if not out:
                        return []
                    continue
            if not self.affordable(bits + mdl.added_bits(clause.costs, s.test_bits), s.kept_pos):
                continue
            if s.lit.key == self.problem.target and not self.terminates(clause, s.lit):
                continue
            out.append(s)
        return out

    def _remember(self, clause: Clause, s: Scored) -> None:
        """Keep `clause` + `s.lit` as a backup, valued by its gain on the examples since
        the clause began (FOIL 6's `Remember`)."""
        value = s.kept_pos * float(info(self._p_start, self._n_start)
                                   - info(s.kept_pos, s.kept_neg))
        alternatives = self._alternatives
        if len(alternatives) >= self.learner.backups and (
                not alternatives or value <= alternatives[-1][0]):
            return
        alternatives.append((value, -len(alternatives), _Branch(clause.copy(), s.lit, s.bits)))
        alternatives.sort(key=lambda a: (a[0], a[1]), reverse=True)
        del alternatives[self.learner.backups:]

    def _note_saveable(self, clause: Clause, scored: list[Scored]) -> None:
        """Remember the most accurate, then most covering, clause one literal away that is
        accurate enough to accept and pays for its bits (FOIL 6's saved clause)."""
        learner = self.learner
        bits = clause.bits
        best = self._saved[0] if self._saved is not None else None
        found = None
        for s in scored:
            kept = s.kept_pos + s.kept_neg
            if not s.kept_pos or s.kept_pos < learner.min_accuracy * kept:
                continue
            key = (s.kept_pos / kept, s.kept_pos, -(bits + mdl.added_bits(clause.costs, s.bits)))
            if (best is not None and key <= best) or s.extensions > learner.max_tuples:
                continue
            if not self.affordable(bits + mdl.added_bits(clause.costs, s.test_bits), s.kept_pos):
                continue
            if s.lit.key == self.problem.target and not self.terminates(clause, s.lit):
                continue
            best, found = key, s
        if found is not None:
            self._saved = (best, _Branch(clause.copy(), found.lit, found.bits))

    def _better_of(self, clause: Clause) -> Clause:
        """The grown clause, or the saved one when that is more accurate, or as accurate
        and more covering, or both and shorter to encode."""
        if self._saved is None:
            return clause
        covered = covered_examples(clause.table, self._total)
        pos = int((covered & self._is_pos).sum())
        n = int(covered.sum())
        key = (pos / n if n else 0.0, pos, -clause.bits)
        if self._saved[0] > key:
            saved = self._restore(self._saved[1])
            self.learner.trace.saved(saved.body)
            return saved
        return clause

    def _restore(self, branch: _Branch) -> Clause:
        clause = branch.clause.copy()
        self.add_literal(clause, branch.lit, branch.cost)
        return clause

    # -- determinate literals -------------------------------------------------------

    def _add_determinate_literals(self, clause: Clause, scored: list[Scored]) -> int:
        """Add every determinate literal: new variables, exactly one extension per positive
        binding and at most one per negative. They cost no bits (FOIL 6); pruning drops the
        ones that end up unused. Returns how many were added."""
        problem, learner = self.problem, self.learner
        width = clause.table.width
        present = set()
        w = len(problem.head_types)
        for lit in clause.body:
            present.add(literal_shape(lit, w))
            w += lit.new_vars(w)
        added = 0
        candidates = [s for s in scored if s.determinate and s.new_vars
                      and not s.lit.is_comparison and not s.lit.negated]
        head = len(problem.head_types)
        for s in sorted(candidates, key=lambda s: _determinate_priority(s, problem.target)):
            if self._full(clause):
                break
            if clause.table.width + s.new_vars > self._scratch_vars():
                continue
            shape = literal_shape(s.lit, width)
            if shape in present:
                continue
            present.add(shape)
            shift = clause.table.width - width
            lit = Lit(s.lit.pred, tuple(a + shift if a >= width else a for a in s.lit.args))
            if lit.key == problem.target and not self.terminates(clause, lit):
                continue
            table = extend(problem.store, clause.table, lit)
            if _duplicates_a_column(table, clause.table.width):
                continue
            free = len(table.origin) == len(clause.table.origin)
            if not free and clause.var_budget(head).with_literal(lit) > learner.max_vars:
                continue
            self.add_literal(clause, lit, 0, table, free=free)
            added += 1
        return added

    # -- helpers ----------------------------------------------------------------------

    def _full(self, clause: Clause) -> bool:
        limit = self.learner.max_body
        return limit is not None and len(clause.body) >= limit

    def add_literal(self, clause: Clause, lit: Lit, cost: float, table=None,
                    free: bool = False) -> None:
        problem = self.problem
        width = clause.table.width
        if lit.key == problem.target and not lit.is_comparison:
            clause.measure.commit(literal_orders(problem, clause.table, lit))
        clause.table = extend(problem.store, clause.table, lit) if table is None else table
        if not lit.is_comparison and not lit.negated:
            sig = next(s for s in problem.signatures if s.key == lit.key)
            depth = 1 + max((clause.depths[a] for a in lit.args if a < width), default=0)
            seen = set()
            for var, tname in zip(lit.args, sig.types, strict=True):
                if var >= width and var not in seen:
                    seen.add(var)
                    clause.var_types.append(tname)
                    clause.depths.append(depth)
        clause.body.append(lit)
        clause.costs.append(cost)
        clause.free.append(free)

    def affordable(self, bits: float, kept_pos: int) -> bool:
        """Under `mdl`, may a clause of `bits` that keeps `kept_pos` positives grow? Only
        while it takes fewer bits than it may for them (`mdl.clause_allowance`)."""
        learner = self.learner
        return not learner.mdl or bits < mdl.clause_allowance(kept_pos, self.universe,
                                                              learner.allowance)

    def terminates(self, clause: Clause, lit: Lit) -> bool:
        """FOIL's guard on a recursive literal: some argument it takes from the clause must
        decrease in a well-founded order over the bindings, in a lexicographic measure that
        every recursive literal of the theory so far decreases too
        (`foilkit.learning.recursion`)."""
        return clause.measure.admits(literal_orders(self.problem, clause.table, lit))


def _near_ties_by_examples(ranked: list[Scored], p0: int, covered: int) -> list[Scored]:
    """`ranked` with the literals within a bit of the best gain reordered by their gain
    counted on examples instead of bindings (`p0` of the `covered` examples are
    positive).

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
        return round(float(foil_gain(s.kept_pos, p0, covered - p0, s.kept_pos,
                                     s.kept_neg)), 9)

    head = sorted(ranked[:near], key=lambda s: (example_gain(s), s.rank), reverse=True)
    return head + ranked[near:]


def _determinate_priority(s: Scored, target: tuple) -> tuple:
    # Recursive calls and literals on the newest variables first: they lead deeper.
    return (s.lit.key != target, -s.newest, s.new_vars, s.order)


def _duplicates_a_column(table: Table, width: int) -> bool:
    """Does a column from `width` on repeat an earlier column (a variable we already have)?"""
    for new in table.cols[width:]:
        if any(np.array_equal(new, old) for old in table.cols[:width]):
            return True
    return False
