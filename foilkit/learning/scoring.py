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

from ..facts.bindings import BATCH_CELLS, Lit, extension_counts, iter_batch_counts
from ..facts.joins import Table
from . import mdl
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
    # Examples (not bindings) that keep a binding once the literal joins the clause.
    kept_pos: int = 0
    kept_neg: int = 0
    # The literal's bits in the clause's encoding (log2 of the candidates, and for a
    # threshold its cut's `mdl.threshold_bits`), and of them the cut's, which FOIL 6
    # charges once the literal is chosen but not in the test of whether the clause
    # may take it (`test_bits`).
    bits: float = 0.0
    cut_bits: float = 0.0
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

    @property
    def test_bits(self) -> float:
        """The bits the encoding test charges for this literal (FOIL 6's `LitBits` when
        `NewClauseBits` is set, before a threshold's cut is known)."""
        return self.bits - self.cut_bits


def _gains(t, p1, n1, p0: int, n0: int) -> np.ndarray:
    with np.errstate(divide="ignore", invalid="ignore"):
        gains = t * (np.log2(p1 / (p1 + n1)) - math.log2(p0 / (p0 + n0)))
    return np.where(p1 > 0, gains, 0.0)


def _notional(gains: np.ndarray, t: np.ndarray, new_vars: int) -> np.ndarray:
    """FOIL 6's gain for a literal with new variables that keeps positive bindings but
    gains (almost) nothing per binding: a token 0.0009 + 0.0001 per new variable, so
    that it can still be chosen, for the variables it brings (a train's second car)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        per_binding = np.where(t > 0, gains / np.maximum(t, 1), 0.0)
    return np.where((t > 0) & (per_binding < 1e-3), 0.0009 + 0.0001 * new_vars, gains)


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


class _Examples:
    """Which bindings belong to which example, to count examples kept per candidate.

    The bindings are ordered positives first and by example, so each example's
    bindings are one run of columns (`starts`), the first `n_pos` runs positive.
    """

    def __init__(self, origin: np.ndarray, pos_rows: np.ndarray) -> None:
        self.order = np.lexsort((origin, ~pos_rows))
        ordered = origin[self.order]
        first = np.ones(len(ordered), dtype=bool)
        first[1:] = ordered[1:] != ordered[:-1]
        self.starts = np.flatnonzero(first)
        self.n_pos = int(np.count_nonzero(pos_rows[self.order][self.starts]))
        # One binding per example (a clause's first literals often keep it so): each
        # example's run is one column, and the per-example reduction is the identity.
        self.one_each = len(self.starts) == len(ordered)

    def kept(self, hits: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(positive, negative) examples with some hit, per row of a (m, bindings) mask."""
        if not hits.shape[1]:
            zero = np.zeros(len(hits), dtype=np.int64)
            return zero, zero
        per_example = hits if self.one_each else np.logical_or.reduceat(hits, self.starts, axis=1)
        pos = np.count_nonzero(per_example[:, : self.n_pos], axis=1)
        return pos, np.count_nonzero(per_example[:, self.n_pos :], axis=1)


def score_candidates(
    problem: Problem,
    body: Sequence[Lit],
    var_types: Sequence[str],
    table: Table,
    pos_rows: np.ndarray,
    *,
    max_vars: int,
    negation: bool | str = True,
    equality: bool = True,
    thresholds: bool = True,
    depths: Sequence[int] | None = None,
    max_depth: int | None = None,
    budget: tuple | None = None,
) -> tuple[list[Scored], float]:
    """The candidate literals that gain or are determinate, scored by FOIL gain, each
    with its bits (`Scored.bits`), and the bits of a choice among the candidates, the
    fewest any candidate's encoding test charges (`Scored.test_bits`).

    With `budget` = (a clause's `_Budget`, its `max_vars`), a candidate is kept only
    when the variables that budget counts with it stay within `max_vars`, or when it
    is determinate and keeps every binding (a free literal)."""
    width = table.width
    p0 = int(pos_rows.sum())
    n0 = len(pos_rows) - p0
    scored: list[Scored] = []
    groups, n = relation_candidates(problem, var_types, body, max_vars=max_vars,
                                    negation=negation, depths=depths, max_depth=max_depth)
    singles: list[Lit] = list(comparison_literals(problem, var_types, body, equality=equality,
                                                  order=thresholds))
    cut_vars = threshold_vars(problem, var_types) if thresholds else []
    # One uniform code over the candidates: a threshold counts once for each side, as
    # FOIL 6 counts one argument list per variable; the cut is named apart (below).
    bits = math.log2(max(n + len(singles) + 2 * len(cut_vars), 1))
    # Positive bindings first, so that each literal's counts split into two views.
    rows_before = len(table.origin)
    examples = _Examples(table.origin, pos_rows)
    order = examples.order
    cols = np.stack(table.cols)[:, order] if width else np.empty((0, len(order)), np.int64)
    for group in groups:
        feeds = group.args[:, list(group.bound)]
        new_vars = group.sig.arity - len(group.bound)
        for rows, counts in iter_batch_counts(problem.store, cols, group.sig.key, group.bound,
                                              feeds):
            for sign, stats in enumerate(_split_stats(counts, p0)):
                places = (group.positive if sign == 0 else group.negated)[rows]
                picked = np.flatnonzero(places >= 0)
                if not len(picked):
                    continue
                p1, n1, t, det = (a[picked] for a in stats)
                gains = _gains(t, p1, n1, p0, n0)
                if sign == 0 and new_vars:
                    gains = _notional(gains, t, new_vars)
                # A literal without gain is never chosen, unless it is determinate.
                useful = (gains > 0) | det
                if not useful.all():
                    picked, p1, n1, t, det, gains = (
                        a[useful] for a in (picked, p1, n1, t, det, gains))
                    if not len(picked):
                        continue
                negated = sign == 1
                if budget is not None:
                    within = budget[0].with_literals(feeds[rows][picked],
                                                     0 if negated else new_vars) <= budget[1]
                    within |= det & (p1 + n1 == rows_before)
                    if not within.all():
                        picked, p1, n1, t, det, gains = (
                            a[within] for a in (picked, p1, n1, t, det, gains))
                        if not len(picked):
                            continue
                rows_kept = counts[picked]
                kept_pos, kept_neg = examples.kept(rows_kept == 0 if negated else rows_kept > 0)
                added = 0 if negated else new_vars
                gains = gains.tolist()
                # Many candidates share a gain (often 0): round each value once.
                rounded = {g: round(g, 9) for g in set(gains)}
                index = picked + rows.start
                name = group.sig.name
                scored += [
                    Scored(Lit(name, tuple(args), negated), gain, added, ext, d, nw, place,
                           kp, kn, bits, 0.0, (rounded[gain], added, not negated, -nw, -place))
                    for args, gain, ext, d, nw, place, kp, kn in zip(
                        group.args[index].tolist(),
                        gains,
                        (p1 + n1).tolist(),
                        det.tolist(),
                        group.newest[index].tolist(),
                        (places[picked] + group.offset).tolist(),
                        kept_pos.tolist(),
                        kept_neg.tolist(),
                        strict=True,
                    )
                ]
    cut_bits: dict[Lit, float] = {}
    for var in cut_vars:
        values = problem.store.numeric(table.cols[var])
        lows, highs, gain_le, gain_gt = threshold_gains(values, pos_rows, p0, n0)
        # Only the best cut of each kind is kept, but any cut could have been chosen.
        for op, gains in (("=<", gain_le), (">", gain_gt)):
            if len(gains):
                j = int(np.argmax(gains))
                lit = Lit(op, (var,), const=short_cut(lows[j], highs[j]))
                singles.append(lit)
                cut_bits[lit] = mdl.threshold_bits(len(lows))
    paired = _equality_stats(singles, cols, p0, n0, examples, problem.store.symbols)
    paired.update(_order_stats(singles, cols, p0, n0, examples, problem.store))
    for lit in singles:
        if budget is not None and budget[0].with_literal(lit) > budget[1]:
            n += 1
            continue
        stats = paired.get((lit.pred, lit.args, type(lit.const), lit.const))
        if stats is None:
            counts = extension_counts(problem.store, table, lit)[None, :]
            p1, n1, t, _ = _stats(counts, pos_rows)
            kept_pos, kept_neg = examples.kept(counts[:, order] > 0)
            stats = (float(_gains(t, p1, n1, p0, n0)[0]), int(p1[0] + n1[0]), int(kept_pos[0]),
                     int(kept_neg[0]))
        cut = cut_bits.get(lit, 0.0)
        scored.append(Scored(lit, stats[0], 0, stats[1], False, _newest(lit, width), n,
                             stats[2], stats[3], bits + cut, cut))
        n += 1
    return scored, bits


def _equality_stats(singles: Sequence[Lit], cols: np.ndarray, p0: int, n0: int,
                    examples: _Examples, symbols) -> dict:
    """(gain, extensions, examples kept) of every `X = Y`, `X \\= Y`, `X = c` and `X \\= c`
    among `singles`, by (op, args, constant's type, constant), from comparison
    matrices over `cols` (positive bindings first): `\\=` is the negation of `=`."""
    # Keyed by the constant's type too: 1 and 1.0 are different symbols.
    pairs = list(dict.fromkeys(
        (lit.args, type(lit.const), lit.const) for lit in singles
        if lit.pred in ("=", "\\=") and len(lit.args) == (2 if lit.const is None else 1)
    ))
    out: dict[tuple, tuple[float, int, int, int]] = {}
    step = max(1, BATCH_CELLS // max(cols.shape[1], 1))

    def record(chunk: list, equal: np.ndarray) -> None:
        for op, (p1, n1, t, _), hits in zip(("=", "\\="), _split_stats(equal, p0),
                                            (equal, ~equal), strict=True):
            gains = _gains(t, p1, n1, p0, n0).tolist()
            extensions = (p1 + n1).tolist()
            kept_pos, kept_neg = examples.kept(hits)
            for j, (args, kind, const) in enumerate(chunk):
                out[(op, args, kind, const)] = (gains[j], extensions[j], int(kept_pos[j]),
                                                int(kept_neg[j]))

    variables = [p for p in pairs if p[2] is None]
    for lo in range(0, len(variables), step):
        chunk = variables[lo : lo + step]
        part = np.array([args for args, _, _ in chunk], dtype=np.int64)
        record(chunk, cols[part[:, 0]] == cols[part[:, 1]])
    constants = [p for p in pairs if p[2] is not None]
    for lo in range(0, len(constants), step):
        chunk = constants[lo : lo + step]
        xs = np.array([args[0] for args, _, _ in chunk], dtype=np.int64)
        # A constant never interned matches no value (ids are >= 0).
        ids = np.array([_ident(symbols, const) for _, _, const in chunk], dtype=np.int64)
        record(chunk, cols[xs] == ids[:, None])
    return out


def _order_stats(singles: Sequence[Lit], cols: np.ndarray, p0: int, n0: int,
                 examples: _Examples, store) -> dict:
    """`_equality_stats` of every threshold `X =< c`, `X > c` and every `X > Y`,
    `X =< Y` among `singles`, from one comparison matrix over the numeric values of
    `cols` (positive bindings first; a value that is not a number compares false)."""
    lits = [lit for lit in singles if lit.pred in ("=<", ">")]
    out: dict[tuple, tuple[float, int, int, int]] = {}
    if not lits:
        return out
    numbers: dict[int, np.ndarray] = {}

    def numeric(var: int) -> np.ndarray:
        if var not in numbers:
            numbers[var] = store.numeric(cols[var])
        return numbers[var]

    step = max(1, BATCH_CELLS // max(cols.shape[1], 1))
    for lo in range(0, len(lits), step):
        chunk = lits[lo : lo + step]
        left = np.stack([numeric(lit.args[0]) for lit in chunk])
        right = np.stack([np.full(cols.shape[1], float(lit.const)) if lit.const is not None
                          else numeric(lit.args[1]) for lit in chunk])
        with np.errstate(invalid="ignore"):
            greater = np.array([lit.pred == ">" for lit in chunk])[:, None]
            hits = np.where(greater, left > right, left <= right)
        p1 = hits[:, :p0].sum(axis=1)
        n1 = hits[:, p0:].sum(axis=1)
        gains = _gains(p1, p1, n1, p0, n0).tolist()
        extensions = (p1 + n1).tolist()
        kept_pos, kept_neg = examples.kept(hits)
        for j, lit in enumerate(chunk):
            out[(lit.pred, lit.args, type(lit.const), lit.const)] = (
                gains[j], extensions[j], int(kept_pos[j]), int(kept_neg[j]))
    return out


def _ident(symbols, value) -> int:
    ident = symbols.lookup(value)
    return -1 if ident is None else ident
