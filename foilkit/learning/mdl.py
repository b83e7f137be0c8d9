"""Encoding lengths in bits, for FOIL's stopping rule and for pruning.

A clause may only grow while its own encoding is shorter than the bits
needed to list, explicitly, the positive examples it covers (Quinlan 1990),
times an allowance (FOIL 6.4's is 1.1: `clause_allowance`). Pruning compares whole
theories by total length: the clauses plus the exceptions (false positives
among the covered, false negatives among the rest), the two-part code of minimum description length.

    >>> round(explicit_bits(1, 8), 3)
    6.0
"""

from __future__ import annotations

import math
from collections.abc import Sequence


def log2_binomial(n: int, k: int) -> float:
    """log2 of n choose k."""
    if k < 0 or k > n:
        return math.inf
    return (math.lgamma(n + 1) - math.lgamma(k + 1) - math.lgamma(n - k + 1)) / math.log(2)


def explicit_bits(p: int, total: int) -> float:
    """Bits to pick out `p` positive tuples among `total`: log2(total) + log2 C(total, p)."""
    return math.log2(max(total, 1)) + log2_binomial(total, p)


# FOIL 6.4 lets a clause take 10% more bits than listing its positives: its `Encode` is
# `Except(AllTuples, p)`, and `Except` multiplies by 1.1 (defns.i).
FOIL6_ALLOWANCE = 1.1


def clause_allowance(p: int, universe: int, allowance: float = 1.0) -> float:
    """The bits a clause that covers `p` of the positives may take: `allowance` times
    `explicit_bits(p, universe)`, `universe` the number of training examples at the
    start of the covering (FOIL 6.4's `AllTuples`: the same for every clause, not only
    the examples still open). With `FOIL6_ALLOWANCE`, FOIL 6.4's `Encode(p)`."""
    return allowance * explicit_bits(p, universe)


def threshold_bits(cuts: int) -> float:
    """The bits to name one of `cuts` possible thresholds (FOIL 6.4's `PossibleCuts`:
    the distinct values on the current bindings, less one), which a threshold literal
    adds to the bits of its choice among the candidates (evaluatelit.c)."""
    return math.log2(cuts) if cuts > 0 else 0.0


def added_bits(costs: Sequence[float], bits: float) -> float:
    """The bits a literal of `bits` adds to a clause body whose literals cost `costs`
    (`clause_bits`): its own less log2 of its place among the paid literals."""
    place = 1 + sum(1 for c in costs if c > 0)
    return max(bits - math.log2(place), 0.0)


def clause_bits(costs: Sequence[float]) -> float:
    """Bits for a clause body whose i-th literal costs `costs[i]` bits (log2 of the
    candidates it was chosen from, and a threshold's `threshold_bits`).

    A cost of 0 marks a free literal (a determinate one). As in FOIL 6.4
    (`CodingCost`), the k-th paid literal is charged log2(k) less, since
    the order of the literals carries no information, and never below 0.
    """
    total, place = 0.0, 0
    for c in costs:
        if c > 0:
            place += 1
            total += max(c - math.log2(place), 0.0)
    return total


def exception_bits(covered: int, fp: int, uncovered: int, fn: int) -> float:
    """Bits for the errors of a theory: which covered are negative, which others positive."""
    return (
        math.log2(covered + 1)
        + log2_binomial(covered, fp)
        + math.log2(uncovered + 1)
        + log2_binomial(uncovered, fn)
    )


def theory_bits(clauses: Sequence[float], covered: int, fp: int, uncovered: int, fn: int) -> float:
    """Total description length of a theory with these clause lengths and errors."""
    return sum(clauses) + exception_bits(covered, fp, uncovered, fn)
