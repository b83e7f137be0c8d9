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
specialisations are the other's). Clauses that keep the same examples with
other bindings are not the same: a literal such as `piece(A,C)` keeps every
example but brings the piece that a later `coord1(C,D)` needs. The beam holds
`width` sets of kept examples and up to `VARIANTS` clauses for each, so that
such variants do not crowd out other sets. The encoding-length stop holds as
in greedy growing: no clause longer in bits than listing the positives it
covers, so noise stays uncovered.
"""

from __future__ import annotations

import hashlib
from typing import NamedTuple

import numpy as np

from ..facts.bindings import covered_examples
from . import mdl
from .clause_state import Clause
from .gain import info
from .grow import Grower, without_cyclic_gc
from .scoring import score_candidates

#: Clauses the beam keeps per set of kept examples. One lost zendo2's rule (its
#: `piece(A,C)` keeps the examples of the clause before it); with no bound the
#: variants crowded the beam: two of Popper's noisy tasks ran past 120 s.
VARIANTS = 3


class _Child(NamedTuple):
    value: float
    length: int  # minus the body's length: shorter sorts first among equals
    clause: Clause
    kept_pos: int
    kept_neg: int
    examples: bytes  # the kept examples, packed


@without_cyclic_gc
def beam_clause(grower: Grower, active: np.ndarray, width: int, depth: int) -> Clause | None:
    """The best clause within `depth` literals that covers no negative of `active`."""
    learner, problem = grower.learner, grower.problem
    is_pos = problem.is_pos[active]
    total = len(active)
    p_start = int(is_pos.sum())
    base = float(info(p_start, total - p_start))
    start = grower.start_clause(active)

    def value(s) -> float:
        # FOIL's gain on examples, from the start of the clause; -1 for no positive left.
        return s.kept_pos * (base - float(info(s.kept_pos, s.kept_neg))) if s.kept_pos else -1.0

    beam = [start]
    best: tuple | None = None
    for _ in range(depth):
        children: dict[bytes, _Child] = {}
        variants: dict[bytes, int] = {}
        for clause in beam:
            if learner.out_of_time():
                break
            pos_rows = is_pos[clause.table.origin]
            scored, _ = score_candidates(
                problem, clause.body, clause.var_types, clause.table, pos_rows,
                max_vars=learner.max_vars, negation=learner.negation,
                equality=learner.equality, thresholds=learner.thresholds,
                depths=clause.depths, max_depth=learner.max_depth,
            )
            bits = clause.bits
            ranked = sorted(scored, key=lambda s: (value(s), s.rank), reverse=True)
            taken = 0
            for s in ranked:
                if taken >= width * VARIANTS or not s.kept_pos:
                    break
                if s.extensions > learner.max_tuples:
                    continue
                if not grower.affordable(bits + mdl.added_bits(clause.costs, s.test_bits),
                                         s.kept_pos):
                    continue
                if s.lit.key == problem.target and not grower.terminates(clause, s.lit):
                    continue
                child = clause.copy()
                grower.add_literal(child, s.lit, s.bits)
                key = _bindings_key(child.table)
                if key in children:
                    continue
                kept = np.packbits(covered_examples(child.table, total)).tobytes()
                if variants.get(kept, 0) >= VARIANTS:
                    continue
                variants[kept] = variants.get(kept, 0) + 1
                taken += 1
                children[key] = _Child(value(s), -len(child.body), child, s.kept_pos,
                                       s.kept_neg, kept)
        if not children:
            break
        for c in children.values():
            if c.kept_neg == 0:
                candidate = (c.kept_pos, c.length, -c.clause.bits)
                if best is None or candidate > best[0]:
                    best = (candidate, c.clause)
        open_ = sorted((c for c in children.values() if c.kept_neg > 0),
                       key=lambda c: (c.value, c.length), reverse=True)
        # Children already hold at most VARIANTS clauses per set of kept examples.
        sets: set[bytes] = set()
        beam = []
        for c in open_:
            if c.examples not in sets:
                if len(sets) >= width:
                    continue
                sets.add(c.examples)
            beam.append(c.clause)
        if not beam:
            break
    return None if best is None else best[1]


def _bindings_key(table) -> bytes:
    """The clause's binding rows as a set, whatever order they were made in."""
    rows = np.column_stack([table.origin, *table.cols])
    rows = rows[np.lexsort(rows.T[::-1])]
    return hashlib.blake2b(rows.tobytes(), digest_size=16).digest()
