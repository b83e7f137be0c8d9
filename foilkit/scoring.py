"""Scoring every candidate literal of a clause on its binding table.

Candidates of one join layout (same predicate, same bound positions) are
counted together: one `searchsorted` over a (candidates x bindings) key
matrix, in chunks of bounded size. Only the statistics FOIL needs are kept
per candidate (positive and negative extensions, positive bindings kept,
determinacy); the per-binding counts are recomputed for the few literals
that are actually tried.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from .bindings import _BATCH_CELLS, Lit, Table, extension_counts, iter_batch_counts
from .candidates import comparison_literals, relation_candidates, threshold_vars
from .gain import short_cut, threshold_gains
from .problem import Problem


@dataclass(slots=True)
class Scored:
    """One candidate literal with its counts on the current bindings."""

    lit: Lit
    gain: float
    new_vars: int
    extensions: int  # rows of the table after adding the literal
    determinate: bool  # one extension per positive binding, at most one per negative
    newest: int  # the highest existing variable the literal uses
    order: int  # place in the candidate enumeration, the last tie-break
    # Ties go to more new variables, then to positive literals, then to literals on
    # variables nearer the head (which read more simply), then to the first found.
    # Fixed at creation (the learner sorts by it more than once); computed from the
    # fields above when not given.
    rank: tuple | None = field(default=None, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.rank is None:
            self.rank = (
                round(self.gain, 9), self.new_vars, not self.lit.negated, -self.newest,
                -self.order,
            )


def _gains(t, p1, n1, p0: int, n0: int) -> np.ndarray:
    with np.errstate(divide="ignore", invalid="ignore"):
        gains = t * (np.log2(p1 / (p1 + n1)) - math.log2(p0 / (p0 + n0)))
    return np.where(p1 > 0, gains, 0.0)


def _newest(lit: Lit, width: int) -> int:
    return max((a for a in lit.args if a < width), default=0)


def _stats(counts: np.ndarray, pos_rows: np.ndarray):
    """Per row of a counts matrix: (p1, n1, t, determinate)."""
    pos_counts = counts[:, pos_rows]
    neg_counts = counts[:, ~pos_rows]
    p1 = pos_counts.sum(axis=1)
    n1 = neg_counts.sum(axis=1)
    t = np.count_nonzero(pos_counts, axis=1)
    det = np.all(pos_counts == 1, axis=1) & np.all(neg_counts <= 1, axis=1)
    return p1, n1, t, det


def _split_stats(counts: np.ndarray, p0: int):
    """`_stats` of a counts matrix whose first p0 columns are the positive bindings, for
    the literals and for their negations (count 0 <-> 1).

    A literal is determinate when no binding has two extensions and every
    positive one has one; its negation, when no positive binding has any.
    """
    pos_counts, neg_counts = counts[:, :p0], counts[:, p0:]
    p1 = pos_counts.sum(axis=1)
    n1 = neg_counts.sum(axis=1)
    t = np.count_nonzero(pos_counts, axis=1)
    t_neg = np.count_nonzero(neg_counts, axis=1)
    most = counts.max(axis=1, initial=0)
    det = (t == p0) & (most <= 1)
    n0 = counts.shape[1] - p0
    return (p1, n1, t, det), (p0 - t, n0 - t_neg, p0 - t, t == 0)


def score_candidates(
    problem: Problem,
    body: Sequence[Lit],
    var_types: Sequence[str],
    table: Table,
    pos_rows: np.ndarray,
    *,
    max_vars: int,
    negation: bool = True,
    equality: bool = True,
    thresholds: bool = True,
) -> tuple[list[Scored], int]:
    """Every candidate literal scored by FOIL gain, and the size of the candidate space."""
    width = table.width
    p0 = int(pos_rows.sum())
    n0 = len(pos_rows) - p0
    scored: list[Scored] = []
    groups, n = relation_candidates(problem, var_types, body, max_vars=max_vars,
                                    negation=negation)
    # Positive bindings first, so that each literal's counts split into two views.
    order = np.argsort(~pos_rows, kind="stable")
    cols = np.stack(table.cols)[:, order] if width else np.empty((0, len(order)), np.int64)
    for group in groups:
        feeds = group.args[:, list(group.bound)]
        new_vars = group.sig.arity - len(group.bound)
        newest = group.newest
        for rows, counts in iter_batch_counts(problem.store, cols, group.sig.key, group.bound,
                                              feeds):
            for sign, stats in enumerate(_split_stats(counts, p0)):
                places = (group.positive if sign == 0 else group.negated)[rows]
                picked = np.flatnonzero(places >= 0)
                if not len(picked):
                    continue
                p1, n1, t, det = (a[picked] for a in stats)
                negated = sign == 1
                lits = group.negations if negated else group.literals
                added = 0 if negated else new_vars
                gains = _gains(t, p1, n1, p0, n0).tolist()
                # Many candidates share a gain (often 0): round each value once.
                rounded = {g: round(g, 9) for g in set(gains)}
                scored += [
                    Scored(lits[i], gain, added, ext, d, newest[i], place,
                           (rounded[gain], added, not negated, -newest[i], -place))
                    for i, gain, ext, d, place in zip(
                        (picked + rows.start).tolist(),
                        gains,
                        (p1 + n1).tolist(),
                        det.tolist(),
                        (places[picked] + group.offset).tolist(),
                        strict=True,
                    )
                ]
    singles: list[Lit] = list(comparison_literals(problem, var_types, body, equality=equality))
    space = n + len(singles)
    if thresholds:
        for var in threshold_vars(problem, var_types):
            values = problem.store.numeric(table.cols[var])
            lows, highs, gain_le, gain_gt = threshold_gains(values, pos_rows, p0, n0)
            # Only the best cut of each kind is kept, but any cut could have been chosen.
            space += 2 * len(lows)
            for op, gains in (("=<", gain_le), (">", gain_gt)):
                if len(gains):
                    j = int(np.argmax(gains))
                    singles.append(Lit(op, (var,), const=short_cut(lows[j], highs[j])))
    paired = _equality_stats(singles, cols, p0, n0)
    for lit in singles:
        stats = paired.get((lit.pred, lit.args)) if lit.const is None else None
        if stats is None:
            counts = extension_counts(problem.store, table, lit)[None, :]
            p1, n1, t, _ = _stats(counts, pos_rows)
            stats = (float(_gains(t, p1, n1, p0, n0)[0]), int(p1[0] + n1[0]))
        scored.append(Scored(lit, stats[0], 0, stats[1], False, _newest(lit, width), n))
        n += 1
    return scored, space


def _equality_stats(singles: Sequence[Lit], cols: np.ndarray, p0: int, n0: int) -> dict:
    """(gain, extensions) of every `X = Y` and `X \\= Y` among `singles`, from one
    comparison matrix over `cols` (positive bindings first): `\\=` is the
    negation of `=`."""
    pairs = list(dict.fromkeys(
        lit.args for lit in singles
        if lit.pred in ("=", "\\=") and lit.const is None and len(lit.args) == 2
    ))
    out: dict[tuple, tuple[float, int]] = {}
    step = max(1, _BATCH_CELLS // max(cols.shape[1], 1))
    for lo in range(0, len(pairs), step):
        part = np.array(pairs[lo : lo + step], dtype=np.int64)
        equal = cols[part[:, 0]] == cols[part[:, 1]]
        for op, (p1, n1, t, _) in zip(("=", "\\="), _split_stats(equal, p0), strict=True):
            gains = _gains(t, p1, n1, p0, n0).tolist()
            extensions = (p1 + n1).tolist()
            for j, args in enumerate(pairs[lo : lo + step]):
                out[(op, args)] = (gains[j], extensions[j])
    return out
