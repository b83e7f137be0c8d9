"""What FOIL does while it learns, for `FOIL(verbose=...)` and `foilkit learn -v`.

Level 1 reports each pass, each clause grown (accepted or not, with the
examples it covers) and the theory each pass leaves after pruning; level 2
adds every literal as it joins the clause, with its gain and the examples
still covered. Lines go to standard error, so a theory printed on standard
output stays parseable.

    >>> from foilkit.facts.factbase import FactBase
    >>> from foilkit.learning.task import Task
    >>> from foilkit.learning.foil import FOIL
    >>> import contextlib, io, sys
    >>> bk = FactBase()
    >>> bk.add_tuples("parent", [("a", "b"), ("b", "c"), ("d", "e"), ("e", "f")])
    >>> task = Task(bk, "grandparent", 2, pos=[("a", "c"), ("d", "f")])
    >>> err = io.StringIO()
    >>> with contextlib.redirect_stderr(err):
    ...     _ = FOIL(verbose=1, recursion=False).fit(task)
    >>> print(err.getvalue().splitlines()[1])
    foil: clause 1 from 2+ 34-
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

import numpy as np

from ..facts.bindings import Lit, covered_examples
from ..facts.joins import Table
from .clauses import clause_from_lits


class Trace:
    """Writes the learner's steps at or below `level` (0 writes nothing)."""

    def __init__(self, level: int, problem) -> None:
        self.level = level
        self._target = problem.target[0]
        self._arity = problem.target[1] - problem.hidden
        self._hidden = problem.hidden
        self._clauses = 0

    def _say(self, level: int, text: str) -> None:
        if self.level >= level:
            print(f"foil: {text}", file=sys.stderr, flush=True)

    def clause_text(self, body: Sequence[Lit]) -> str:
        return str(clause_from_lits(self._target, self._arity, self._hidden, body))

    def _literal(self, body: Sequence[Lit], i: int) -> str:
        return str(clause_from_lits(self._target, self._arity, self._hidden, body[: i + 1]).body[i])

    def start(self, task, n_pos: int, n_neg: int) -> None:
        self._say(1, f"{task.target}/{task.arity}: {n_pos} positive and {n_neg} negative examples")

    def pass_(self, what: str) -> None:
        self._clauses = 0
        self._say(1, f"pass: {what}")

    def pass_note(self, text: str) -> None:
        self._say(1, text)

    def growing(self, n_pos: int, n_neg: int) -> None:
        self._clauses += 1
        self._say(1, f"clause {self._clauses} from {n_pos}+ {n_neg}-")

    def added(self, body: Sequence[Lit], count: int, gain: float | None,
              table: Table, is_pos: np.ndarray) -> None:
        """The last `count` literals of `body` joined the clause (determinate when no gain)."""
        if self.level < 2:
            return
        covered = covered_examples(table, len(is_pos))
        pos, neg = int((covered & is_pos).sum()), int((covered & ~is_pos).sum())
        why = "determinate" if gain is None else f"gain {gain:.2f}"
        for i in range(len(body) - count, len(body)):
            self._say(2, f"  {self._literal(body, i)}  ({why})")
        self._say(2, f"    covers {pos}+ {neg}-")

    def recover(self, body: Sequence[Lit]) -> None:
        """Growing restarts from a backup: this body, its last literal the alternative."""
        self._say(1, f"clause {self._clauses} cannot be completed; back up to "
                     f"{self.clause_text(body)}")

    def saved(self, body: Sequence[Lit]) -> None:
        self._say(1, f"clause {self._clauses} replaced by the saved clause "
                     f"{self.clause_text(body)}")

    def clause(self, body: Sequence[Lit], new: int, false: int, verdict: str) -> None:
        self._say(1, f"clause {self._clauses} {verdict}: {self.clause_text(body)}  "
                     f"(covers {new} open positives, {false} negatives)")

    def theory(self, what: str, bodies: Sequence[Sequence[Lit]], cost: tuple) -> None:
        if self.level < 1:
            return
        self._say(1, f"{what}: {len(bodies)} clause{'s' if len(bodies) != 1 else ''}, "
                     f"{_cost(cost)}")
        for body in bodies:
            self._say(1, f"  {self.clause_text(body)}")


def _cost(cost: tuple) -> str:
    # The learner's cost is (bits, errors, size), or (errors, size) without MDL.
    errors = cost[-2]
    text = f"{errors} training errors" if errors != float("inf") else "too costly to evaluate"
    return f"{cost[0]:.1f} bits, {text}" if len(cost) == 3 and errors != float("inf") else text
