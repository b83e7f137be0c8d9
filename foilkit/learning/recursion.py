"""Termination of learned recursion: every chain of recursive calls is finite.

FOIL admits a recursive literal only when some argument it passes is smaller
than the head's, in a well-founded order, on every binding, and it keeps the
definition's recursive literals consistent with one another (Cameron-Jones
and Quinlan 1993), so that any chain of calls, through any of the clauses,
is finite and the printed program also terminates when run top-down. Here
the literals must share a lexicographic measure: an order of argument
positions such that each literal, at the first position where it does not
pass the head's own variable, passes a smaller value. On a numeric type
smaller means `<`; on any other it is the order the pairs (head value ->
call value) form, which must stay acyclic as the pairs of all the literals
decreasing there accumulate.

    >>> import numpy as np
    >>> cols = [np.array([3, 2]), np.array([2, 1])]  # head value, call value
    >>> sorted(call_orders(cols, head=[0], call=[1], numbers=[None]))
    [0]
    >>> m = Measure()
    >>> m.commit(call_orders(cols, [0], [1], [None]))
    >>> m.admits(call_orders([np.array([1]), np.array([3])], [0], [1], [None]))
    False
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..facts.bindings import Lit, existence_only, extend
from ..facts.joins import Table
from ..facts.rows import unique_rows
from .fixpoint import CALL_LIMIT

# Head position -> how the call's argument there compares with the head's: SAME (the
# head's own variable), None (smaller as a number), or the (head value, call value)
# pairs of an acyclic order.
Orders = dict[int, "np.ndarray | None | str"]
SAME = "same"


def call_orders(
    cols: Sequence[np.ndarray],
    head: Sequence[int],
    call: Sequence[int],
    numbers: Sequence[np.ndarray | None],
) -> Orders:
    """How a recursive call's arguments compare with the head's on every binding.

    `cols` are the binding columns with the call's variables bound; `head` the
    head positions where the call takes an existing variable and `call` those
    variables; `numbers` each position's numeric value per symbol id, or None
    for a type that is not numeric. Positions where the argument is neither
    the same nor smaller are left out.
    """
    out: Orders = {}
    for h, c, values in zip(head, call, numbers, strict=True):
        if h == c:
            out[h] = SAME
        elif values is not None:
            if np.all(values[cols[c]] < values[cols[h]]):
                out[h] = None
        else:
            pairs = unique_rows(np.stack([cols[h], cols[c]], axis=1))
            if len(pairs) and _acyclic(pairs[:, 0], pairs[:, 1]):
                out[h] = pairs
    return out


def calls_target(body: Sequence[Lit], target: tuple[str, int]) -> bool:
    """Does a clause body call the target, that is, is the clause recursive?"""
    return any(lit.key == target and not lit.is_comparison for lit in body)


def decreases(orders: Orders) -> bool:
    """Does the call pass a smaller value at some position?"""
    return any(o is not SAME for o in orders.values())


def lexicographic(literals: Sequence[Orders]) -> bool:
    """Is there an order of positions that every literal decreases lexicographically?

    Greedy and complete for this form: any position at which every remaining
    literal is the same or smaller, and some is smaller (their pairs acyclic
    together), may come next, and the literals smaller there are done.
    """
    left = list(literals)
    used: set[int] = set()
    while left:
        for pos in sorted({p for o in left for p in o} - used):
            if any(pos not in o for o in left):
                continue
            smaller = [o for o in left if o[pos] is not SAME]
            if not smaller:
                continue
            pairs = [o[pos] for o in smaller if o[pos] is not None]
            if pairs:
                both = unique_rows(np.concatenate(pairs))
                if not _acyclic(both[:, 0], both[:, 1]):
                    continue
            used.add(pos)
            left = [o for o in left if o[pos] is SAME]
            break
        else:
            return False
    return True


class Measure:
    """The recursive literals admitted so far, which must share a lexicographic measure."""

    def __init__(self) -> None:
        self._literals: list[Orders] = []

    def copy(self) -> Measure:
        other = Measure()
        other._literals = list(self._literals)
        return other

    def admits(self, orders: Orders) -> bool:
        """Would a recursive literal comparing so keep every chain of calls finite?"""
        return decreases(orders) and lexicographic([*self._literals, orders])

    def commit(self, orders: Orders) -> None:
        """Add a literal that `admits` accepted."""
        self._literals.append(orders)


def literal_orders(problem, table: Table, lit: Lit) -> Orders:
    """`call_orders` of the recursive literal `lit` on a clause's bindings `table`."""
    width = table.width
    new = lit.new_vars(width)
    if new and len(table) * float(len(problem.store.symbols)) ** new > CALL_LIMIT:
        return {}  # its calls could not be evaluated: every value of a new variable
    pairs = [(h, a) for h, a in enumerate(lit.args) if a < width]
    if all(h == a for h, a in pairs):
        return {}
    # Only existing variables are compared, so the rows that have some match will do.
    table = extend(problem.store, table, lit, exists=True)
    numeric = problem.store.symbols.numeric
    numbers = [
        numeric if problem.head_types[h] in problem.numeric_types else None for h, _ in pairs
    ]
    return call_orders(table.cols, [h for h, _ in pairs], [a for _, a in pairs], numbers)

def measure_after(problem, bodies, tuples: np.ndarray, measure: Measure) -> Measure | None:
    """`measure` narrowed by the recursive literals of `bodies` on the bindings of
    `tuples`; None when one of them would break termination."""
    measure = measure.copy()
    for body in bodies:
        if not calls_target(body, problem.target):
            continue
        table = Table.start(tuples)
        for lit, exists in zip(body, existence_only(body, table.width), strict=True):
            if not len(table):
                break
            if lit.key == problem.target and not lit.is_comparison:
                orders = literal_orders(problem, table, lit)
                if not measure.admits(orders):
                    return None
                measure.commit(orders)
            table = extend(problem.store, table, lit, exists)
    return measure


def _acyclic(src: np.ndarray, dst: np.ndarray) -> bool:
    # Peel edges leaving nodes that nothing points to; a cycle is what never peels.
    while len(src):
        free = ~np.isin(src, dst)
        if not free.any():
            return False
        src, dst = src[~free], dst[~free]
    return True
