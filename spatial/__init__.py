"""Scenes of 2-D objects, the spatial facts they emit, and the physics room.

- `Shape`, `ObjectSpec`, `Layout`: what the objects are and which columns of
  a state vector hold their numbers (x, y, rotation, sx, sy, then extras).
- `SceneObject`, `Scene`: objects placed in a scene; `Scene.from_state` and
  `scene.to_state` convert exactly; `scene.graph` carries distances/contacts.
- `facts(scene, focus, k)`, `block_facts(states, layout, focus, k)`: ground
  atoms of the predicates in `PREDICATES` plus one type predicate per object,
  restricted to the focus object and its neighbourhood, as `FactSet`s.
- `FactStream(layout, focus, k, moving=...)`: `block_facts` of the same scenes
  step after step, placing only the objects that move.
- `block_factbase(states, layout, focus, k)`: the same facts for a whole
  stack of steps as one interpretations `foilkit.FactBase` (each relation
  with the example id as its first column), without building atoms.

    >>> import spatial
    >>> scene = spatial.Scene([
    ...     spatial.SceneObject("b", "ball", 0.5, x=0, y=0.5),
    ...     spatial.SceneObject("f", "floor", [(-2, -1), (2, -1), (2, 0), (-2, 0)], x=0, y=0),
    ... ])
    >>> scene.to_state().tolist()[:5]
    [0.0, 0.5, 0.0, 1.0, 1.0]
    >>> sorted(str(a) for a in spatial.facts(scene, "b") if a.arity == 2)[:3]
    ['intersect(b,f)', 'intersect(f,b)', 'north_of(b,f)']
"""

from __future__ import annotations

from .errors import SceneError
from .fact_set import FactSet
from .fact_stream import FactStream, block_factbase

# `from .facts import facts` rebinds the name `spatial.facts` from the
# submodule to the function, which is what users call; the module's other
# names stay reachable with `from spatial.facts import ...`.
from .facts import block_facts, facts, neighbours
from .layout import POSE, Layout, ObjectSpec
from .predicates import MARGIN, PREDICATES, Pairs, Predicate, describe
from .scene import Scene, SceneObject
from .shape import Shape

__all__ = [
    "MARGIN",
    "POSE",
    "PREDICATES",
    "FactSet",
    "FactStream",
    "Layout",
    "ObjectSpec",
    "Pairs",
    "Predicate",
    "Scene",
    "SceneError",
    "SceneObject",
    "Shape",
    "block_factbase",
    "block_facts",
    "describe",
    "facts",
    "neighbours",
]
