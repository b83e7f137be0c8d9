"""Pruning a learned theory by its total encoding length (two-part MDL), or as FOIL 6.4.

`prune_theory`: literals go while that shortens the clauses plus their
exceptions; then clauses go that are redundant or cost more bits than listing
the positives only they cover (FOIL's yardstick). A recursive theory is judged
by its own least fixpoint and must keep terminating
(`foilkit.learning.recursion`). `sift_clauses`: FOIL 6.4's `SiftClauses`,
which drops only the clauses that no positive example needs alone.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from ..errors import FoilkitError
from ..facts.bindings import Lit, Store, body_covers
from . import mdl
from .candidates import without_literal
from .fixpoint import least_model
from .problem import Problem
from .recursion import Measure, calls_target, measure_after


def _proved(problem: Problem, judge: Store, tuples: np.ndarray, bodies: list[list[Lit]],
            recursive: bool) -> np.ndarray:
    """Which of `tuples` the clause bodies prove: by the theory's own fixpoint when it
    is recursive, else by any one body."""
    if recursive:
        return least_model(bodies, problem.target, judge, tuples, goal=True)
    covered = np.zeros(len(tuples), bool)
    for body in bodies:
        covered |= body_covers(judge, tuples, body)
    return covered


def _errors(covered_by, bodies, is_pos) -> int:
    try:
        return int((covered_by(bodies) != is_pos).sum())
    except FoilkitError:
        return -1


def prune_theory(
    problem: Problem,
    clauses: list,
    grow: np.ndarray,
    out_of_time: Callable[[], bool] = lambda: False,
) -> list:
    """Remove literals while that shortens the theory's total encoding, then clauses
    that are redundant or do not pay for themselves.

    A recursive theory is judged by its own least fixpoint, not by the
    partial definition, so that a base case is never pruned away. When
    `out_of_time()` turns true, the theory is returned as pruned so far.
    """
    tuples = problem.examples[grow]
    tuples.flags.writeable = False  # asked about again and again: body_covers keeps its digest
    is_pos = problem.is_pos[grow]
    recursive = problem.recursive and any(calls_target(c.body, problem.target) for c in clauses)
    saved = problem.store.rows(problem.target)
    judge = Store(problem.store.facts)

    def covered_by(bodies: list[list[Lit]]) -> np.ndarray:
        return _proved(problem, judge, tuples, bodies, recursive)

    def cost(bodies: list[list[Lit]], bits: list[float]) -> float:
        try:
            covered = covered_by(bodies)
        except FoilkitError:
            return math.inf  # a theory too costly to evaluate is never preferred
        fp = int((covered & ~is_pos).sum())
        fn = int((~covered & is_pos).sum())
        if exact and fp + fn:
            return math.inf
        ncov = int(covered.sum())
        return mdl.theory_bits(bits, ncov, fp, len(tuples) - ncov, fn)

    bodies = [list(c.body) for c in clauses]
    bits = [c.bits for c in clauses]
    # A theory that fits every training example is kept exact, as FOIL 6 prunes: the
    # data hold no noise for shorter clauses to absorb. With errors, the encoding decides.
    exact = False
    exact = cost(bodies, bits) < math.inf and not _errors(covered_by, bodies, is_pos)

    def drop_clauses() -> None:
        # A clause goes when the theory does as well without it, or when it costs
        # more bits than listing the positives only it covers (FOIL's yardstick).
        while clauses and not out_of_time():
            try:
                full = covered_by(bodies)
            except FoilkitError:
                return
            errors = int((full != is_pos).sum())
            worst, worst_excess = None, 0.0
            for k in range(len(clauses)):
                if out_of_time():
                    return
                try:
                    rest = covered_by(bodies[:k] + bodies[k + 1 :])
                except FoilkitError:
                    continue
                if int((rest != is_pos).sum()) <= errors:
                    worst = k
                    break
                only = int((full & ~rest & is_pos).sum())
                excess = bits[k] - mdl.explicit_bits(only, len(tuples))
                if excess > worst_excess:
                    worst, worst_excess = k, excess
            if worst is None:
                return
            del clauses[worst], bits[worst], bodies[worst]

    def terminates(trial: list[Lit], trial_bodies: list[list[Lit]]) -> bool:
        # Pruning a filter may let a recursive call stop decreasing.
        if not calls_target(trial, problem.target):
            return True
        return measure_after(problem, trial_bodies, tuples, Measure()) is not None

    def prune_literals(which: list[int]) -> None:
        current = cost(bodies, bits)
        for k in which:
            clause = clauses[k]
            for i in reversed(range(len(clause.body))):
                if out_of_time():
                    return
                trial = without_literal(clause.body, i, len(problem.head_types))
                if not trial:
                    continue
                costs = clause.costs[:i] + clause.costs[i + 1 :]
                new_bits = [*bits[:k], mdl.clause_bits(costs), *bits[k + 1 :]]
                trial_bodies = [*bodies[:k], trial, *bodies[k + 1 :]]
                new = cost(trial_bodies, new_bits)
                if new < current and terminates(trial, trial_bodies):
                    clause.drop_literal(i, trial)
                    bodies[k], bits[:], current = trial, new_bits, new

    # Each literal trial evaluates the whole theory (to its fixpoint when it is
    # recursive), so the clauses that are going to go are dropped before any
    # literal is tried (under 5% noise a recursive theory grows 20 and more clauses
    # that do not pay), and again before the others are pruned; recursive clauses
    # are pruned first, since they may only pay for themselves once pruned.
    drop_clauses()
    prune_literals([k for k, body in enumerate(bodies) if calls_target(body, problem.target)])
    drop_clauses()
    prune_literals(list(range(len(clauses))))
    drop_clauses()
    problem.store.set_rows(problem.target, saved)
    return clauses


def sift_clauses(problem: Problem, clauses: list, grow: np.ndarray) -> list:
    """FOIL 6.4's `SiftClauses` (prune.c): a clause is needed once some positive
    training example is proved by it alone among the clauses left; while some are
    not needed, the latest of those goes.

    FOIL 6 tests a recursive clause by looking its calls up in the positives, and
    its argument orders keep such a clause from standing in for the base cases. Here
    a recursive theory is judged by its own least fixpoint, as `prune_theory` judges
    it: a clause is needed when the theory proves fewer positives without it (the
    same test, for clauses without recursion). A theory too costly to evaluate is
    kept whole."""
    positives = problem.examples[problem.is_pos & grow]
    if not clauses or not len(positives):
        return clauses
    positives.flags.writeable = False  # asked about again and again: body_covers keeps its digest
    judge = Store(problem.store.facts)
    recursive = problem.recursive and any(calls_target(c.body, problem.target) for c in clauses)

    def proved(keep: list[int]) -> np.ndarray:
        return _proved(problem, judge, positives, [clauses[k].body for k in keep], recursive)

    alive, needed = list(range(len(clauses))), set()
    try:
        while True:
            full = proved(alive)
            for k in reversed(alive):
                if k in needed:
                    continue
                if (full & ~proved([j for j in alive if j != k])).any():
                    needed.add(k)
                    continue
                alive.remove(k)
                break
            else:
                return [clauses[k] for k in alive]
    except FoilkitError:
        return clauses
