"""Facts of scenes that change step after step (`FactStream`), and a whole block's
facts written straight into one interpretations `foilkit.FactBase` (`block_factbase`)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from foilkit import FactBase, SymbolTable

from .errors import SceneError
from .fact_set import FactSet
from .facts import (
    FEW_STEPS,
    block_rows,
    check_k,
    check_predicates,
    emit,
    focus_index,
    scene_facts,
    scene_vocabulary,
    velocity_rows,
)
from .layout import Layout, check_contact_eps
from .motion import velocities
from .placed_scene import PlacedScene
from .placement import Placement
from .predicates import PREDICATES, Predicate

Key = tuple[str, int]



class FactStream:
    """`block_facts` of the same scenes step after step, when only some objects move.

    A rollout or a planner advances a stack of scenes (one per row) in which
    most objects stay put. Called with each new (scenes, layout.size) state
    array, the stream places the objects outside `moving` once, with the
    distances between them, and from then on only the moving ones; the fact
    sets are those `block_facts(states, layout, focus, k)` gives, fact for
    fact and in the same order. When the pose of a non-moving object changes
    (or the number of scenes does), it starts again from those states.

        >>> from spatial import Scene, SceneObject, block_facts
        >>> scene = Scene([SceneObject("b", "ball", 0.5, 0, 0.5),
        ...                SceneObject("f", "box", [(-1, -1), (1, -1), (1, 0), (-1, 0)], 0, 0)])
        >>> stream = FactStream(scene.layout, "b", moving=["b"])
        >>> states = np.tile(scene.to_state(), (3, 1))
        >>> states[:, 1] = [0.5, 2.0, 0.4]
        >>> [len(fs) for fs in stream(states)] == [len(fs) for fs in block_facts(
        ...     states, scene.layout, "b")]
        True
    """

    def __init__(
        self,
        layout: Layout,
        focus: str | None = None,
        k: int = 1,
        *,
        moving: Sequence[str],
        contact_eps: float | None = None,
        predicates: Sequence[Predicate] = PREDICATES,
    ) -> None:
        if not isinstance(layout, Layout):
            raise SceneError(f"FactStream needs a spatial.Layout, not {type(layout).__name__}")
        self.layout = layout
        self.focus = focus
        self._index = None if focus is None else focus_index(layout, focus)
        self.k = check_k(k)
        if isinstance(moving, str):
            raise SceneError(f"moving must be a list of object names, not the string {moving!r}")
        mask = np.zeros(len(layout), dtype=bool)
        for name in moving:
            mask[focus_index(layout, name)] = True
        self.moving = tuple(n for n, m in zip(layout.names, mask.tolist(), strict=True) if m)
        self._mask = mask
        # Only poses place an object: the other objects' extra properties may change.
        self._fixed = layout.pose_columns()[~mask].reshape(-1)
        self.contact_eps = check_contact_eps(contact_eps)
        self.predicates = check_predicates(predicates)
        self._base: Placement | None = None
        self._values: np.ndarray | None = None

    def __call__(self, states: np.ndarray) -> list[FactSet]:
        """The fact sets of every row of `states`, as `block_facts` gives them."""
        arr = np.asarray(states, dtype=np.float64)
        if arr.ndim != 2:
            raise SceneError(f"a FactStream takes a (scenes, {self.layout.size}) array, not "
                             f"{arr.shape}")
        arr = self.layout.check_states(arr)
        if len(arr) <= FEW_STEPS:
            # As in block_facts: a scene or two cost less one by one than as a block.
            return [scene_facts(PlacedScene.from_state(row, self.layout, self.contact_eps),
                                 self.layout.names, self.layout.types, self._index, self.k,
                                 self.predicates, v)
                    for row, v in zip(arr, velocity_rows(arr, self.layout), strict=True)]
        fixed = arr[:, self._fixed]
        if self._base is None or len(arr) != self._base.steps or not np.array_equal(
                fixed, self._values):
            self._base = placed = Placement(arr, self.layout, self.contact_eps)
            self._values = fixed.copy()
        else:
            placed = self._base.moved(arr, self._mask)
        return emit(placed, self._index, self.k, self.predicates, velocities(arr, self.layout))


def block_factbase(
    states: np.ndarray,
    layout: Layout,
    focus: str | None = None,
    k: int = 1,
    *,
    contact_eps: float | None = None,
    predicates: Sequence[Predicate] = PREDICATES,
    symbols: SymbolTable | None = None,
    first_id: int = 0,
) -> FactBase:
    """The facts of every step of `states`, as one interpretations `foilkit.FactBase`.

    Row `r` is example `first_id + r`: each of its facts `p(a,b)` is stored
    as `p(first_id + r, a, b)`, a type fact `ball(b)` as `ball(first_id + r, b)`,
    without building atoms. With the default `symbols=None` and `first_id=0`
    the result is id for id the background that
    `foilkit.Task.from_interpretations` builds from
    `block_facts(states, layout, focus, k)`; with a shared `symbols`, values
    are interned in the order that task would intern them. As there, a
    relation that holds at no step is absent, not declared empty.

        >>> from spatial import Scene, SceneObject
        >>> scene = Scene([SceneObject("b", "ball", 0.5, 0, 0.5),
        ...                SceneObject("f", "box", [(-1, -1), (1, -1), (1, 0), (-1, 0)], 0, 0)])
        >>> fb = block_factbase(np.tile(scene.to_state(), (3, 1)), scene.layout, "b")
        >>> fb.contains_tuple("on_top", (2, "b", "f")), fb.predicates()[:2]
        (True, [('ball', 2), ('box', 2)])
    """
    if not isinstance(layout, Layout):
        raise SceneError(f"block_factbase() needs a spatial.Layout, not {type(layout).__name__}")
    arr = np.asarray(states, dtype=np.float64)
    if arr.ndim != 2:
        raise SceneError(
            f"block_factbase() takes a (steps, {layout.size}) array, not {arr.shape}")
    index = None if focus is None else focus_index(layout, focus)
    k = check_k(k)
    preds = check_predicates(predicates)
    contact_eps = check_contact_eps(contact_eps)
    if symbols is not None and not isinstance(symbols, SymbolTable):
        raise SceneError(f"symbols must be a foilkit.SymbolTable, not {type(symbols).__name__}")
    if isinstance(first_id, bool) or not isinstance(first_id, int | np.integer) or first_id < 0:
        raise SceneError(f"first_id (the first example id) must be an int >= 0, not {first_id!r}")
    if len(arr) <= FEW_STEPS:
        arr = layout.check_states(arr)
        vocab, type_of, keep, step, rows = _few_rows(arr, layout, index, k, preds, contact_eps)
    else:
        vocabulary, keep, step, rows = block_rows(
            Placement(arr, layout, contact_eps), index, k, preds, velocities(arr, layout))
        vocab, type_of = vocabulary[0], vocabulary[2]
    base = FactBase(symbols=symbols)
    eids, name_ids = _intern_examples(base.symbols, keep, layout.names, type_of, int(first_id))
    # Every fact is unique by construction: sort all of them once, by predicate
    # and then by ids, and hand each relation its slice (the order FactBase keeps).
    table = np.empty((len(rows), 4), dtype=np.int64)
    table[:, 0] = rows[:, 0]
    table[:, 1] = eids[step]
    table[:, 2:] = name_ids[rows[:, 1:]]
    table = table[np.lexsort(table.T[::-1])]
    cuts = np.searchsorted(table[:, 0], np.arange(len(vocab) + 1)).tolist()
    for p, (name, arity) in enumerate(vocab):
        if cuts[p] < cuts[p + 1]:
            base.put_unique_rows((name, arity + 1), table[cuts[p]:cuts[p + 1], 1:2 + arity].copy())
    return base


def _few_rows(
    arr: np.ndarray,
    layout: Layout,
    focus: int | None,
    k: int,
    predicates: tuple[Predicate, ...],
    contact_eps: float | None,
) -> tuple[tuple[Key, ...], tuple[int, ...], np.ndarray, np.ndarray, np.ndarray]:
    """`block_rows` for a few steps, through the single-scene path."""
    vocab, _, type_of, _ = scene_vocabulary(layout.names, layout.types, predicates)
    keep = np.zeros((len(arr), len(layout)), dtype=bool)
    steps, rows = [], []
    for s, (state, velocity) in enumerate(zip(arr, velocity_rows(arr, layout), strict=True)):
        placed = PlacedScene.from_state(state, layout, contact_eps)
        fs = scene_facts(placed, layout.names, layout.types, focus, k, predicates, velocity)
        keep[s, [layout.position(o) for o in fs.objects]] = True
        steps.append(np.full(len(fs), s))
        rows.append(fs.rows)
    if not rows:
        return vocab, type_of, keep, np.zeros(0, np.int64), np.zeros((0, 3), np.int64)
    return vocab, type_of, keep, np.concatenate(steps), np.concatenate(rows)


def _intern_examples(
    symbols: SymbolTable,
    keep: np.ndarray,
    names: tuple[str, ...],
    type_of: Sequence[int],
    first_id: int,
) -> tuple[np.ndarray, np.ndarray]:
    """Ids of the example numbers (steps,) and of the object names (objects,; -1 for an
    object no step keeps), interned in `Task.from_interpretations`' order: each
    example's number, then the names its facts mention first, in the order of
    its atoms (type facts grouped by type, in order of first appearance)."""
    steps, n = keep.shape
    seen = keep.any(axis=0)
    first = np.where(seen, keep.argmax(axis=0), steps) if steps else np.zeros(n, np.int64)
    name_ids = np.full(n, -1, dtype=np.int64)
    parts = []
    start = 0
    for s in sorted(set(first[seen].tolist())):
        parts.append(symbols.intern_many(range(first_id + start, first_id + s + 1)))
        kept = np.flatnonzero(keep[s]).tolist()
        rank: dict[int, int] = {}
        for i in kept:
            rank.setdefault(type_of[i], len(rank))
        for j in sorted((j for j in kept if first[j] == s), key=lambda j: (rank[type_of[j]], j)):
            name_ids[j] = symbols.intern(names[j])
        start = s + 1
    parts.append(symbols.intern_many(range(first_id + start, first_id + steps)))
    return np.concatenate(parts), name_ids
