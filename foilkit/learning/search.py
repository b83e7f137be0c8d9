"""A beam search for one clause, where greedy growing with backups stops short.

Greedy FOIL keeps one clause (and a few backups); a clause that needs two
literals that each gain little on their own (a piece that is green *and* on
the left of a blue one) is lost. The beam keeps the `width` best clauses of
each length, scored on the same binding tables as the greedy step, extends
each by its best literals, and returns the clause that covers no negative and
the most positives (then the shortest), or None.

Learning from failures: a clause that keeps no positive example is dropped
with all its specialisations (each would cover a subset of nothing), and so
is a clause whose bindings another clause of the beam already has (its
specialisations are the other's). Two clauses that keep the same examples
with different bindings both stay: a literal such as `piece(A,C)` keeps every
example but brings the piece that a later `coord1(C,D)` needs. The
encoding-length stop holds as in greedy growing: no clause longer in bits
than listing the positives it covers, so noise stays uncovered.
"""

from __future__ import annotations

import hashlib

import numpy as np

from . import mdl
from .gain import info
from .grow import Clause, Grower
from .scoring import score_candidates


def beam_clause(grower: Grower, active: np.ndarray, width: int, depth: int) -> Clause | None:
    """The best clause within `depth` literals that covers no negative of `active`."""
    learner, problem = grower.learner, grower.problem
    is_pos = problem.is_pos[active]
    total = len(active)
    p_start = int(is_pos.sum())
    base = float(info(p_start, total - p_start))
    start = grower.start_clause(active)
    beam = [start]
    best: tuple | None = None
    for _ in range(depth):
        children: dict[bytes, tuple] = {}
        for clause in beam:
            if learner.out_of_time():
                break
            pos_rows = is_pos[clause.table.origin]
            scored, n_candidates = score_candidates(
                problem, clause.body, clause.var_types, clause.table, pos_rows,
                max_vars=learner.max_vars, negation=learner.negation,
                equality=learner.equality, thresholds=learner.thresholds,
                depths=clause.depths, max_depth=learner.max_depth,
            )
            bits = mdl.clause_bits([*clause.choices, n_candidates])
            ranked = sorted(scored, key=lambda s: (s.kept_pos * (base - float(
                info(s.kept_pos, s.kept_neg))) if s.kept_pos else -1.0, s.rank), reverse=True)
            taken = 0
            for s in ranked:
                if taken >= width or not s.kept_pos:
                    break
                if s.extensions > learner.max_tuples:
                    continue
                if learner.mdl and bits > mdl.explicit_bits(s.kept_pos, total):
                    continue
                if s.lit.key == problem.target and not grower.terminates(clause, s.lit):
                    continue
                child = clause.copy()
                grower.add_literal(child, s.lit, n_candidates)
                key = _bindings_key(child.table)
                if key in children:
                    continue
                taken += 1
                value = s.kept_pos * (base - float(info(s.kept_pos, s.kept_neg)))
                children[key] = (value, -len(child.body), child, s.kept_pos, s.kept_neg)
        if not children:
            break
        for _value, _, child, kept_pos, kept_neg in children.values():
            if kept_neg == 0:
                candidate = (kept_pos, -len(child.body), -child.bits)
                if best is None or candidate > best[0]:
                    best = (candidate, child)
        open_ = [c for c in children.values() if c[4] > 0]
        open_.sort(key=lambda c: (c[0], c[1]), reverse=True)
        beam = [c[2] for c in open_[:width]]
        if not beam:
            break
    return None if best is None else best[1]


def _bindings_key(table) -> bytes:
    """The clause's binding rows as a set, whatever order they were made in."""
    rows = np.column_stack([table.origin, *table.cols])
    rows = rows[np.lexsort(rows.T[::-1])]
    return hashlib.blake2b(rows.tobytes(), digest_size=16).digest()
