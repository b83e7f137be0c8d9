"""Termination of learned recursion: every recursive call decreases one measure.

FOIL admits a recursive literal only when some argument it passes is smaller
than the head's, in a well-founded order, on every binding; and across the
whole definition the same argument must decrease in every recursive literal
(Cameron-Jones and Quinlan 1993), so that any chain of calls, through any of
the clauses, is finite and the printed program also terminates when it is
run top-down. On a numeric type the order is `<`; on any other it is the
order the pairs (head value -> call value) form, which must stay acyclic as
the pairs of the definition's literals accumulate.

    >>> import numpy as np
    >>> cols = [np.array([3, 2]), np.array([2, 1])]  # head value, call value
    >>> sorted(call_orders(cols, head=[0], call=[1], numbers=[None]))
    [0]
    >>> m = Measure()
    >>> m.commit(call_orders(cols, [0], [1], [None]))
    >>> bool(m.admits(call_orders([np.array([1]), np.array([3])], [0], [1], [None])))
    False
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

# Head position -> the (head value, call value) pairs of its order, or None for `<`.
Orders = dict[int, np.ndarray | None]


def call_orders(
    cols: Sequence[np.ndarray],
    head: Sequence[int],
    call: Sequence[int],
    numbers: Sequence[np.ndarray | None],
) -> Orders:
    """The head positions at which a recursive call's argument decreases on every binding.

    `cols` are the binding columns with the call's variables bound; `head` the
    head positions where the call takes an existing variable and `call` those
    variables; `numbers` each position's numeric value per symbol id, or None
    for a type that is not numeric.
    """
    out: Orders = {}
    for h, c, values in zip(head, call, numbers, strict=True):
        if h == c:
            continue
        if values is not None:
            if np.all(values[cols[c]] < values[cols[h]]):
                out[h] = None
            continue
        pairs = np.unique(np.stack([cols[h], cols[c]], axis=1), axis=0)
        if len(pairs) and _acyclic(pairs[:, 0], pairs[:, 1]):
            out[h] = pairs
    return out


class Measure:
    """The positions that still decrease in every recursive literal admitted so far."""

    def __init__(self) -> None:
        self._orders: Orders | None = None  # None: no recursive literal yet

    def copy(self) -> Measure:
        other = Measure()
        other._orders = None if self._orders is None else dict(self._orders)
        return other

    def admits(self, orders: Orders) -> Orders:
        """The positions of `orders` that keep the measure well founded, with the
        pairs merged; empty when the literal would break termination."""
        if self._orders is None:
            return dict(orders)
        out: Orders = {}
        for pos, pairs in orders.items():
            if pos not in self._orders:
                continue
            have = self._orders[pos]
            if pairs is None or have is None:
                if pairs is None and have is None:
                    out[pos] = None
                continue
            both = np.unique(np.concatenate([have, pairs]), axis=0)
            if _acyclic(both[:, 0], both[:, 1]):
                out[pos] = both
        return out

    def commit(self, orders: Orders) -> None:
        """Narrow the measure to a literal it admits."""
        self._orders = self.admits(orders)


def _acyclic(src: np.ndarray, dst: np.ndarray) -> bool:
    # Peel edges leaving nodes that nothing points to; a cycle is what never peels.
    while len(src):
        free = ~np.isin(src, dst)
        if not free.any():
            return False
        src, dst = src[~free], dst[~free]
    return True
