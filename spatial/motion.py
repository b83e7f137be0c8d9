"""Contacts that part: a touching pair whose velocities carry it apart is not in contact.

A ball that bounced off the ceiling still touches it on the next step while
it falls away, and the geometry of that step is the geometry of the step
that hit it. A contact that parts exerts no force (a physics engine's contact
constraint acts only while the pair approaches or rests), so the contact
predicates (`intersect`, `on_top`) hold only for pairs that do not move
apart. Objects are read from the state's `vx` and `vy` properties where
they have them, at rest otherwise, so a scene without velocities keeps every
geometric contact.

The direction of parting is the side A is on, from the directional tests
the predicates share (`Pairs`): +x where A is east of B, -x where west, +y
north, -y south, summed at a corner; a pair whose boxes overlap on both axes
(a ball on a slope) has no side and keeps its contact. A pair parts when its
relative velocity along that direction exceeds `PARTING_SPEED`.

    >>> from spatial import Scene, SceneObject, facts
    >>> floor = SceneObject("f", "floor", [(-2, -1), (2, -1), (2, 0), (-2, 0)], 0, 0)
    >>> rising = SceneObject("b", "ball", 0.5, 0, 0.5, props={"vx": 0.0, "vy": 0.5})
    >>> "intersect(b,f)" in facts(Scene([rising, floor]), "b")
    False
    >>> falling = rising.replace(props={"vx": 0.0, "vy": -0.5})
    >>> "intersect(b,f)" in facts(Scene([falling, floor]), "b")
    True
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import numpy as np

from .layout import Layout
from .predicates import Pairs

VELOCITY = ("vx", "vy")
"""The properties an object's velocity is read from."""

PARTING_SPEED = 1e-3
"""Slowest relative speed (length units of the state per time unit: m/s in the physics
room) at which a touching pair counts as parting. Slower, the contact still acts: a
ball settling on the floor leaves it at under 5e-4 m/s, and gravity brings it back
within the step, so pymunk's solver bounces it (vy' = -0.81*vy) though it moves away;
a bounce leaves at 2.5e-3 m/s or more. Chosen on the development seeds (train 300-302,
test 400 ... train 350-352, test 450): 1e-3 and 3e-3 gave the same, the contact
distance (1e-8) lost settling balls."""


@lru_cache(maxsize=64)
def velocity_columns(layout: Layout) -> np.ndarray | None:
    """(objects, 2) state columns of each object's vx and vy, -1 where it has none;
    None when no object has a velocity."""
    cols = np.full((len(layout), 2), -1, dtype=np.int64)
    for i, spec in enumerate(layout):
        for j, prop in enumerate(VELOCITY):
            if prop in spec.props:
                cols[i, j] = layout.index(spec.name, prop)
    if (cols < 0).all():
        return None
    cols.setflags(write=False)
    return cols


def velocities(states: np.ndarray, layout: Layout) -> np.ndarray | None:
    """(steps, objects, 2) velocities of a (steps, layout.size) state array, 0 where an
    object has none; None when no object has a velocity."""
    cols = velocity_columns(layout)
    if cols is None:
        return None
    return np.where(cols >= 0, states[:, np.maximum(cols, 0)], 0.0)


def parting(pairs: Pairs, dvx: Any, dvy: Any) -> Any:
    """Whether each pair moves apart: A's velocity relative to B (`dvx`, `dvy`, floats
    or arrays like the pairs' bounds) along the side A is on exceeds `PARTING_SPEED`."""
    side_x = np.subtract(pairs.after_x, pairs.before_x, dtype=np.float64)
    side_y = np.subtract(pairs.after_y, pairs.before_y, dtype=np.float64)
    return side_x * dvx + side_y * dvy > PARTING_SPEED


def drop_parting(pairs: Pairs, dvx: Any, dvy: Any) -> None:
    """Take the contact off the pairs that part (see the module's docstring)."""
    pairs.contact = pairs.contact & ~parting(pairs, dvx, dvy)
