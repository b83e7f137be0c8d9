"""Splitting a contact clause by direction, so that its LDA can separate what the facts cannot.

FOIL picks literals by the gain of their symbolic coverage, blind to whether
the numeric classifier paired with a clause can then tell the clause's true
from its false positives. On the physics room the vertical-bounce clause is
`intersect(A,B), y_overlap(A,B)`: it holds at a bounce and at the step after,
while the ball separates (the overlap outlasts the bounce by a step), and the
two differ only in the approach direction: toward B. That is the sign of vx
for a wall on the right and its opposite for one on the left, which no
linear function of the state separates; each half alone is separable by
vx's sign. So where a clause's LDA leaves training errors, the clause is
replaced by `clause, d(A,V)` and `clause, \\+ d(A,V)` for the directional
literal d (`west_of`, `east_of`, `north_of`, `south_of`) and body variable V
that most lower the pair's training errors; each half gets its own LDA.
The two halves cover exactly what the clause covered.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from foilkit import Atom, Clause, Literal, Var

DIRECTIONS = ("west_of", "east_of", "north_of", "south_of")


def candidates(clause: Clause) -> list[tuple[Clause, Clause]]:
    """(clause + d(A,V), clause + \\+ d(A,V)) for every direction d and bound body variable V."""
    head = clause.head.args[0]
    bound: list[Var] = []
    for lit in clause.body:
        if lit.negated:
            continue
        for v in lit.atom.vars:
            if v != head and v not in bound and v.name != "_":
                bound.append(v)
    present = {(lit.atom.pred, lit.atom.args) for lit in clause.body}
    out = []
    for v in bound:
        for d in DIRECTIONS:
            if (d, (head, v)) in present:
                continue
            atom = Atom(d, (head, v))
            out.append((Clause(clause.head, (*clause.body, Literal(atom))),
                        Clause(clause.head, (*clause.body, Literal(atom, True)))))
    return out


def split_clauses(
    clauses: Sequence[Clause],
    coverage: Callable[[Sequence[Clause]], np.ndarray],
    errors: Callable[[Sequence[Clause], np.ndarray], tuple[int, int]],
) -> tuple[Clause, ...]:
    """The clauses, each split in two where that lowers `errors`.

    `coverage(clauses)` gives (rows, clauses) booleans over the pair's
    examples; `errors(clauses, covered)` the training errors of the rule
    they make (with their LDAs), then those of its rungs each on every row
    its clause covers; a split is taken when it lowers the first, or keeps
    it and lowers the second. The second is what finds a clause to split
    when another clause accepts the same false positives: two corner clauses
    (a wall and the floor) that both accept the separating steps each leave
    the rule's errors where they were when split alone (development seeds
    3-5, vx). Each clause is tried once, in order.
    """
    clauses = list(clauses)
    covered = coverage(clauses)
    best = errors(clauses, covered)
    k = 0
    while k < len(clauses) and any(best):
        choice = None
        for first, second in candidates(clauses[k]):
            parts = coverage([first, second])
            trial_cov = np.hstack([covered[:, :k], parts, covered[:, k + 1:]])
            trial = [*clauses[:k], first, second, *clauses[k + 1:]]
            err = errors(trial, trial_cov)
            if err < best and (choice is None or err < choice[0]):
                choice = (err, trial, trial_cov)
        if choice is None:
            k += 1
            continue
        best, clauses, covered = choice
        k += 2
    return tuple(clauses)
