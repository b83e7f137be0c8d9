"""The spatial predicates: one table, each entry a vectorised geometric test.

Every binary predicate is a function of a `Pairs` batch of ordered object
pairs (A, B) that returns one boolean per pair. It reads the axis-aligned
bounds of the placed shapes, the distance between them and the contact
distance. y points up, so north is larger y. To add a predicate, write such a
function with its geometric definition as the docstring and add it to
`PREDICATES`.

Besides these, every object yields one unary type predicate named by its
type: an object `b` of type `ball` gives `ball(b)`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

MARGIN = 0.05
"""Directional slack, as a fraction of the smaller of the two extents on the axis."""

class Pairs:
    """Ordered object pairs (A, B) and the geometry the predicates test.

    `a` and `b` are A's and B's axis-aligned bounds `(min x, min y, max x,
    max y)`, `distance` the distance between the placed shapes and `eps` the
    contact distance. Each bound is a float (one pair) or an array (many
    pairs, broadcasting), and every attribute below is then a bool or a bool
    array. The tests several predicates share are computed once:

    - `margin_x`, `margin_y`: MARGIN times the smaller of A's and B's extents;
    - `before_x`: A's max x <= B's min x + margin_x (`before_y` likewise);
    - `after_x`: A's min x >= B's max x - margin_x (`after_y` likewise);
    - `overlap_x`, `overlap_y`: neither before nor after on that axis;
    - `contact`: distance <= eps.
    """

    __slots__ = ("a", "b", "distance", "eps", "margin_x", "margin_y", "before_x", "before_y",
                 "after_x", "after_y", "overlap_x", "overlap_y", "contact")

    def __init__(self, a: Sequence, b: Sequence, distance: Any, eps: Any) -> None:
        ax0, ay0, ax1, ay1 = a
        bx0, by0, bx1, by1 = b
        self.a, self.b, self.distance, self.eps = a, b, distance, eps
        # Builtin min() on floats is far cheaper than a numpy call on scalars.
        smaller = np.minimum if isinstance(ax0, np.ndarray) else min
        self.margin_x = mx = MARGIN * smaller(ax1 - ax0, bx1 - bx0)
        self.margin_y = my = MARGIN * smaller(ay1 - ay0, by1 - by0)
        self.before_x = ax1 <= bx0 + mx
        self.before_y = ay1 <= by0 + my
        self.after_x = ax0 >= bx1 - mx
        self.after_y = ay0 >= by1 - my
        # `^ True` negates a bool and a bool array alike (`~` breaks on bool).
        self.overlap_x = (self.before_x | self.after_x) ^ True
        self.overlap_y = (self.before_y | self.after_y) ^ True
        self.contact = distance <= eps


def intersect(p: Pairs) -> Any:
    """A and B touch: distance(A, B) <= contact eps, and not parting (motion). Symmetric."""
    return p.contact


def west_of(p: Pairs) -> Any:
    """A's max x <= B's min x + m, m = 5% of the smaller of the two widths."""
    return p.before_x


def east_of(p: Pairs) -> Any:
    """A's min x >= B's max x - m, m = 5% of the smaller of the two widths."""
    return p.after_x


def north_of(p: Pairs) -> Any:
    """A's min y >= B's max y - m, m = 5% of the smaller of the two heights (y up)."""
    return p.after_y


def south_of(p: Pairs) -> Any:
    """A's max y <= B's min y + m, m = 5% of the smaller of the two heights (y up)."""
    return p.before_y


def x_overlap(p: Pairs) -> Any:
    """Neither west_of(A, B) nor east_of(A, B): the x extents overlap. Symmetric."""
    return p.overlap_x


def y_overlap(p: Pairs) -> Any:
    """Neither north_of(A, B) nor south_of(A, B): the y extents overlap. Symmetric."""
    return p.overlap_y


def on_top(p: Pairs) -> Any:
    """intersect(A, B) and A's min y >= B's max y - 5% of the smaller of the two heights."""
    return p.contact & p.after_y


@dataclass(frozen=True, slots=True)
class Predicate:
    """A named binary spatial relation; `doc` is its geometric definition."""

    name: str
    test: Callable[[Pairs], Any]
    symmetric: bool = False

    @property
    def doc(self) -> str:
        return (self.test.__doc__ or "").strip()


PREDICATES: tuple[Predicate, ...] = (
    Predicate("intersect", intersect, symmetric=True),
    Predicate("west_of", west_of),
    Predicate("east_of", east_of),
    Predicate("north_of", north_of),
    Predicate("south_of", south_of),
    Predicate("x_overlap", x_overlap, symmetric=True),
    Predicate("y_overlap", y_overlap, symmetric=True),
    Predicate("on_top", on_top),
)
"""The fixed, domain-independent relations, in the order facts are emitted."""


def describe(predicates: tuple[Predicate, ...] = PREDICATES) -> str:
    """One line per predicate, `name(A,B): definition`, plus the type predicates."""
    lines = [f"{p.name}(A,B): {p.doc}" for p in predicates]
    lines.append("<type>(A): A's type, e.g. ball(b) for an object b of type ball")
    return "\n".join(lines)
