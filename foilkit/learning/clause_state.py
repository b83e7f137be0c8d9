"""A clause being grown: its body over variable indices, the types and depths of
its variables, its bindings, and what its literals cost.

`foilkit.learning.grow` extends it literal by literal; `var_budget` says what
its variables count against `max_vars` when determinate literals that nothing
reads yet go free.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..facts.bindings import Lit
from ..facts.joins import Table
from . import mdl
from .recursion import Measure


@dataclass
class Clause:
    """A clause being grown: its body, variable types and depths, bindings and cost."""

    body: list[Lit]
    var_types: list[str]
    depths: list[int]
    table: Table
    # Each literal's bits (`Scored.bits`); 0 for determinate literals, which cost
    # nothing (FOIL 6): they only name values that the clause already fixes.
    costs: list[float] = field(default_factory=list)
    # Where the theory's recursive literals, this clause's included, all decrease.
    measure: Measure = field(default_factory=Measure)
    # Per literal: a determinate literal that extended every binding exactly once. It
    # changes no coverage, so pruning drops it unless a later literal reads one of its
    # variables; until then its variables do not count against `max_vars`.
    free: list[bool] = field(default_factory=list)

    @property
    def bits(self) -> float:
        return mdl.clause_bits(self.costs)

    def copy(self) -> Clause:
        return Clause(list(self.body), list(self.var_types), list(self.depths), self.table,
                      list(self.costs), self.measure.copy(), list(self.free))

    def drop_literal(self, i: int, body: list[Lit]) -> None:
        """Take `body`, this clause's body without its literal `i` (renumbered by
        `candidates.without_literal`), with that literal's cost and flag gone too."""
        self.body = body
        del self.costs[i], self.free[i]

    def var_budget(self, head: int) -> _Budget:
        """What the clause's variables cost against `max_vars` (`_Budget`)."""
        starts, width = [], head
        for lit in self.body:
            starts.append(width)
            width += lit.new_vars(width)
        # Backwards: a free literal is kept when a kept literal after it reads it.
        read: set[int] = set()
        kept = [True] * len(self.body)
        count = head
        for i in reversed(range(len(self.body))):
            lit, start = self.body[i], starts[i]
            introduced = {a for a in lit.args if a >= start} if not lit.negated else set()
            if self.free[i] and not introduced & read:
                kept[i] = False
                continue
            count += len(introduced)
            read.update(a for a in lit.args if a < start)
        # Forwards: reading a variable of a dropped literal keeps that literal, and the
        # dropped literals it reads in turn.
        masks = [0] * width
        for i, lit in enumerate(self.body):
            if kept[i]:
                continue
            start = starts[i]
            mask = 0
            for a in lit.args:
                mask |= (1 << a) if a >= start else masks[a]
            for a in lit.args:
                if a >= start:
                    masks[a] = mask
        return _Budget(count, masks)


@dataclass(frozen=True)
class _Budget:
    """The variables a clause keeps once its free literals that nothing reads are dropped
    (`count`), and per variable the bit set of those that reading it would keep too."""

    count: int
    masks: list[int]

    def with_literal(self, lit: Lit) -> int:
        """The variables counted once `lit` joins the clause."""
        width = len(self.masks)
        extra = 0
        for a in lit.args:
            if a < width:
                extra |= self.masks[a]
        return self.count + lit.new_vars(width) + extra.bit_count()

    def with_literals(self, bound: np.ndarray, new_vars: int) -> np.ndarray:
        """`with_literal` of many literals at once: per row of `bound`, the existing
        variables a literal takes, when it introduces `new_vars`."""
        masks = np.array(self.masks, dtype=np.int64)
        if bound.shape[1] and len(masks):
            extra = np.bitwise_count(np.bitwise_or.reduce(masks[bound], axis=1))
        else:
            extra = np.zeros(len(bound), dtype=np.int64)
        return self.count + new_vars + extra.astype(np.int64)
