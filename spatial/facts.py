"""Ground spatial facts of scenes, restricted to the focus object's neighbourhood.

`facts(scene, focus, k)` keeps the objects that intersect the focus object,
or, when none does, the `k` nearest ones (no action at a distance). It emits
the relational predicates of `spatial.predicates` for every ordered pair among
the focus and those neighbours, and the type predicate of each of them.
`facts(scene)` does the same for all objects and every pair.
`block_facts(states, layout, focus, k)` does it for a whole block of steps
that share a layout, in one vectorised pass; `block_factbase` writes those
facts straight into one interpretations `foilkit.FactBase`. Where the state
gives objects velocities (`vx`, `vy`), a touching pair that moves apart is
not in contact: `intersect` and `on_top` leave it (`spatial.motion`).

    >>> from spatial import Scene, SceneObject
    >>> scene = Scene([
    ...     SceneObject("b", "ball", 0.5, x=0, y=0.5),
    ...     SceneObject("f", "floor", [(-2, -1), (2, -1), (2, 0), (-2, 0)], x=0, y=0),
    ...     SceneObject("w", "wall", [(0, 0), (1, 0), (1, 3), (0, 3)], x=5, y=0),
    ... ])
    >>> print(facts(scene, "b"))
    ball(b).
    floor(f).
    intersect(b,f).
    intersect(f,b).
    north_of(b,f).
    on_top(b,f).
    south_of(f,b).
    x_overlap(b,f).
    x_overlap(f,b).
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import lru_cache

import numpy as np

from foilkit import Const

from .errors import SceneError
from .fact_set import FactSet
from .layout import Layout, check_contact_eps
from .motion import drop_parting, parting, velocities
from .placed_scene import PlacedScene
from .placement import Placement
from .predicates import PREDICATES, Pairs, Predicate
from .scene import Scene

Key = tuple[str, int]

FEW_STEPS = 2
"""Steps up to which a block's facts are made scene by scene: the block machinery's fixed
cost is that of about three single scenes."""


# Predicates (the types, then the table); each object's type id, as an array and
# as a tuple; each object's constant.
Vocabulary = tuple[tuple[Key, ...], np.ndarray, tuple[int, ...], tuple[Const, ...]]


def scene_vocabulary(
    names: tuple[str, ...], types: tuple[str, ...], predicates: tuple[Predicate, ...]
) -> Vocabulary:
    """The `Vocabulary` of a scene's objects under a predicate table."""
    if predicates is PREDICATES:
        # Hashing the default table on every call would cost more than the lookup saves.
        return _default_vocabulary(names, types)
    return _cached_vocabulary(names, types, predicates)


@lru_cache(maxsize=256)
def _cached_vocabulary(
    names: tuple[str, ...], types: tuple[str, ...], predicates: tuple[Predicate, ...]
) -> Vocabulary:
    kinds = list(dict.fromkeys(types))
    vocab = tuple((t, 1) for t in kinds) + tuple((p.name, 2) for p in predicates)
    ids = tuple(kinds.index(t) for t in types)
    type_pid = np.array(ids, dtype=np.int64)
    type_pid.setflags(write=False)
    return vocab, type_pid, ids, tuple(Const(n) for n in names)


@lru_cache(maxsize=256)
def _default_vocabulary(names: tuple[str, ...], types: tuple[str, ...]) -> Vocabulary:
    return _cached_vocabulary(names, types, PREDICATES)


def check_k(k: object) -> int:
    """`k` as an int >= 0, else a SceneError."""
    if isinstance(k, bool) or not isinstance(k, int | np.integer) or k < 0:
        raise SceneError(f"k (the number of nearest objects) must be an int >= 0, not {k!r}")
    return int(k)


def check_predicates(predicates: Sequence[Predicate]) -> tuple[Predicate, ...]:
    """`predicates` as a tuple of distinct `Predicate`s, else a SceneError."""
    if predicates is PREDICATES:
        return PREDICATES
    preds = tuple(predicates)
    for p in preds:
        if not isinstance(p, Predicate):
            raise SceneError(f"predicates must be spatial.Predicate entries, not {p!r}")
    names = [p.name for p in preds]
    if len(set(names)) != len(names):
        raise SceneError(f"predicate names repeat: {names}")
    return preds


def _selection(
    placed: Placement, focus: int | None, k: int
) -> tuple[np.ndarray, np.ndarray | None]:
    """(steps, objects) which objects each step keeps, and the distances from the
    focus that were measured (+inf elsewhere). Measures only objects that may
    touch the focus or be among its `k` nearest, by the rule of
    `PlacedScene.neighbourhood`."""
    steps, n = placed.steps, len(placed.layout)
    if focus is None:
        return np.ones((steps, n), dtype=bool), None
    lower, upper = placed.gaps_from(focus)
    slack = placed.slack[:, None]
    eps = placed.eps[:, None]
    near = np.full((steps, n), np.inf)
    close = lower <= eps + slack
    _measure(placed, focus, near, *np.nonzero(close))
    keep = near <= eps
    alone = np.flatnonzero(~keep.any(axis=1))
    want = min(k, n - 1)
    if want > 0 and len(alone):
        limit = np.partition(upper[alone], want - 1, axis=1)[:, want - 1, None] + slack[alone]
        rows, cols = np.nonzero((lower[alone] <= limit) & ~close[alone])
        _measure(placed, focus, near, alone[rows], cols)
        # Stable sort: equally near objects are taken in layout order.
        nearest = np.argsort(near[alone], axis=1, kind="stable")[:, :want]
        keep[alone[:, None], nearest] = True
    keep[:, focus] = True
    return keep, near


def _measure(placed: Placement, focus: int, near: np.ndarray, t: np.ndarray, j: np.ndarray) -> None:
    if len(t):
        near[t, j] = placed.distance(t, np.full_like(j, focus), j)


def block_rows(
    placed: Placement, focus: int | None, k: int, predicates: tuple[Predicate, ...],
    velocity: np.ndarray | None,
) -> tuple[Vocabulary, np.ndarray, np.ndarray, np.ndarray]:
    """(vocabulary, keep, step, rows): which objects each step keeps, and every
    fact of the block as its step and a (pred, A, B) row, B repeating A for a
    type fact. Type facts come first (step by step, in layout order), then the
    relations in table order. `velocity` is the objects' (steps, objects, 2)
    velocities (`spatial.motion`): pairs that part are not in contact."""
    n = len(placed.layout)
    vocabulary = scene_vocabulary(placed.layout.names, placed.layout.types, predicates)
    vocab, type_pid = vocabulary[0], vocabulary[1]
    keep, near = _selection(placed, focus, k)

    # The kept ordered pairs of all steps, as flat arrays: (step, A, B).
    t, a, b = np.nonzero(keep[:, :, None] & keep[:, None, :] & _off_diagonal(n))
    if near is None:
        dist = _pair_distances(placed, t, a, b)
    else:
        # Distances from the focus are known; only pairs of neighbours are new.
        dist = near[t, np.where(a == focus, b, a)]
        rest = np.flatnonzero((a != focus) & (b != focus))
        if len(rest):
            dist[rest] = _pair_distances(placed, t[rest], a[rest], b[rest])
    pairs = Pairs([p[t, a] for p in placed.bounds], [p[t, b] for p in placed.bounds], dist,
                  placed.eps[t])
    if velocity is not None:
        dv = velocity[t, a] - velocity[t, b]
        drop_parting(pairs, dv[:, 0], dv[:, 1])
    pid, row = np.nonzero(_table(pairs, predicates, len(t)))

    ts, objs = np.nonzero(keep)
    n_types = len(vocab) - len(predicates)
    step = np.concatenate([ts, t[row]])
    rows = np.empty((len(step), 3), dtype=np.int64)
    rows[: len(ts), 0] = type_pid[objs]
    rows[: len(ts), 1] = rows[: len(ts), 2] = objs
    rows[len(ts):, 0] = pid + n_types
    rows[len(ts):, 1] = a[row]
    rows[len(ts):, 2] = b[row]
    return vocabulary, keep, step, rows


def emit(
    placed: Placement, focus: int | None, k: int, predicates: tuple[Predicate, ...],
    velocity: np.ndarray | None,
) -> list[FactSet]:
    """The fact sets of every step of a block (`block_rows` cut step by step)."""
    (vocab, _, _, consts), keep, step, rows = block_rows(placed, focus, k, predicates,
                                                          velocity)
    names = placed.layout.names
    focus_name = None if focus is None else names[focus]
    # Steps mostly repeat a few neighbourhoods: name each distinct one once.
    patterns, first, which = np.unique(_pattern_codes(keep), return_index=True,
                                       return_inverse=True)
    kept = [tuple(names[i] for i in np.flatnonzero(keep[s]).tolist()) for s in first.tolist()]
    which = which.reshape(-1).tolist()
    order = np.argsort(step, kind="stable")
    rows = rows[order]
    # Each fact set's rows are a view of this array (FactSet.rows hands them out).
    rows.setflags(write=False)
    cuts = np.searchsorted(step[order], np.arange(placed.steps + 1)).tolist()
    return [
        FactSet(vocab, consts, rows[cuts[s]:cuts[s + 1]], kept[which[s]], focus_name)
        for s in range(placed.steps)
    ]


def _pattern_codes(keep: np.ndarray) -> np.ndarray:
    """One integer per row of a (steps, objects) bool array, equal when the rows are:
    the row's bits (a 1-D unique is far cheaper than one over rows), or for
    more than 62 objects the row's bytes."""
    if keep.shape[1] <= 62:
        return keep @ (np.int64(1) << np.arange(keep.shape[1], dtype=np.int64))
    return np.unique(keep, axis=0, return_inverse=True)[1].reshape(-1)


def _pair_distances(placed: Placement, t: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distances of ordered pairs that come in both orders, each measured once."""
    n = len(placed.layout)
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    _, first, back = np.unique((t * n + lo) * n + hi, return_index=True, return_inverse=True)
    return placed.distance(t[first], lo[first], hi[first])[back.reshape(-1)]


@lru_cache(maxsize=16)
def _off_diagonal(n: int) -> np.ndarray:
    return ~np.eye(n, dtype=bool)


def _table(pairs: Pairs, predicates: tuple[Predicate, ...], n: int) -> np.ndarray:
    """(predicates, pairs) booleans: which predicate holds for which pair."""
    out = np.empty((len(predicates), n), dtype=bool)
    for i, pred in enumerate(predicates):
        out[i] = pred.test(pairs)
    return out


# Below this many ordered pairs a scene's predicates are tested pair by pair
# on Python floats; above it, as arrays (numpy's per-call cost then pays off).
_SCALAR_PAIRS = 12


def scene_facts(
    placed: PlacedScene,
    names: tuple[str, ...],
    types: tuple[str, ...],
    focus: int | None,
    k: int,
    predicates: tuple[Predicate, ...],
    velocity: list | None,
) -> FactSet:
    """The facts of one placed scene; `velocity` is each object's [vx, vy] (or None):
    pairs that part are not in contact (`spatial.motion`)."""
    n = len(names)
    vocab, _, type_of, consts = scene_vocabulary(names, types, predicates)
    if focus is None:
        kept = list(range(n))
        known: dict[int, float] = {}
    else:
        others, known = placed.neighbourhood(focus, k)
        kept = sorted({focus, *others})
    # Distances from the focus are known; measure each other pair once.
    todo = [(i, j) for x, i in enumerate(kept) for j in kept[x + 1:] if focus not in (i, j)]
    between: dict[tuple[int, int], float] = {}
    if todo:
        measured = placed.distances([i for i, _ in todo], [j for _, j in todo])
        for (i, j), d in zip(todo, measured, strict=True):
            between[i, j] = between[j, i] = d
    a: list[int] = []
    b: list[int] = []
    dist: list[float] = []
    for i in kept:
        for j in kept:
            if i != j:
                a.append(i)
                b.append(j)
                dist.append(known[j] if i == focus else known[i] if j == focus else between[i, j])
    n_types = len(vocab) - len(predicates)
    rows = [(type_of[i], i, i) for i in kept]
    bounds = placed.bounds
    if len(a) <= _SCALAR_PAIRS:
        eps = placed.eps
        pairs = [(i, j, Pairs(bounds[i], bounds[j], d, eps))
                 for i, j, d in zip(a, b, dist, strict=True)]
        if velocity is not None:
            for i, j, p in pairs:
                if p.contact and parting(p, velocity[i][0] - velocity[j][0],
                                         velocity[i][1] - velocity[j][1]):
                    p.contact = False
        append = rows.append
        # Plain loops: cheaper than a comprehension per predicate over a few pairs.
        for offset, pred in enumerate(predicates, n_types):
            test = pred.test
            for i, j, p in pairs:
                if test(p):
                    append((offset, i, j))
    elif a:
        box = np.array(bounds)
        ia, ib = np.array(a), np.array(b)
        grid = Pairs(box[ia].T, box[ib].T, np.array(dist), placed.eps)
        if velocity is not None:
            v = np.asarray(velocity)
            drop_parting(grid, v[ia, 0] - v[ib, 0], v[ia, 1] - v[ib, 1])
        pid, row = np.nonzero(_table(grid, predicates, len(a)))
        rows.extend(zip((pid + n_types).tolist(), ia[row].tolist(), ib[row].tolist(),
                        strict=True))
    return FactSet(vocab, consts, rows, tuple(names[i] for i in kept),
                   None if focus is None else names[focus])


def facts(
    scene: Scene,
    focus: str | None = None,
    k: int = 1,
    *,
    predicates: Sequence[Predicate] = PREDICATES,
) -> FactSet:
    """The spatial facts of `scene`, about `focus` and its neighbourhood.

    With a focus: the objects intersecting it, or where none does its `k`
    nearest (ties in scene order); relational facts for every ordered pair
    among the focus and them, type facts for each. Without: all objects, all
    pairs. Object names become the constants.
    """
    if not isinstance(scene, Scene):
        raise SceneError(f"facts() takes a spatial.Scene, not {type(scene).__name__}")
    index = None if focus is None else focus_index(scene, focus)
    velocity = velocities(scene.to_state()[None], scene.layout)
    return scene_facts(scene.placed, scene.names, scene.types, index, check_k(k),
                        check_predicates(predicates), None if velocity is None else
                        velocity[0].tolist())


def block_facts(
    states: np.ndarray,
    layout: Layout,
    focus: str | None = None,
    k: int = 1,
    *,
    contact_eps: float | None = None,
    predicates: Sequence[Predicate] = PREDICATES,
) -> list[FactSet]:
    """`facts` for every row of a (steps, layout.size) state array, in one pass.

    The same as `[facts(Scene.from_state(s, layout), focus, k) for s in states]`,
    vectorised over the steps; objects that do not move are placed once. One
    or two steps go through that single-scene path, which is cheaper there.
    """
    if not isinstance(layout, Layout):
        raise SceneError(f"block_facts() needs a spatial.Layout, not {type(layout).__name__}")
    arr = np.asarray(states, dtype=np.float64)
    if arr.ndim != 2:
        raise SceneError(f"block_facts() takes a (steps, {layout.size}) array, not {arr.shape}")
    index = None if focus is None else focus_index(layout, focus)
    k = check_k(k)
    preds = check_predicates(predicates)
    contact_eps = check_contact_eps(contact_eps)
    if len(arr) <= FEW_STEPS:
        # The block machinery's fixed cost is that of about three single scenes.
        arr = layout.check_states(arr)
        names, types = layout.names, layout.types
        return [scene_facts(PlacedScene.from_state(row, layout, contact_eps), names, types,
                             index, k, preds, v)
                for row, v in zip(arr, velocity_rows(arr, layout), strict=True)]
    return emit(Placement(arr, layout, contact_eps), index, k, preds, velocities(arr, layout))


def velocity_rows(states: np.ndarray, layout: Layout) -> list:
    """Each state's velocities as `scene_facts` takes them: [vx, vy] per object, or None."""
    velocity = velocities(states, layout)
    return [None] * len(states) if velocity is None else velocity.tolist()


def neighbours(scene: Scene, focus: str, k: int = 1) -> tuple[str, ...]:
    """The objects `facts(scene, focus, k)` keeps besides the focus, in scene order.

    Those whose `contact` edge to the focus in `scene.graph` is true, or where
    none is, the `k` with the smallest `distance`.
    """
    return tuple(o for o in facts(scene, focus, k, predicates=()).objects if o != focus)


def focus_index(objects: Layout | Scene, focus: object) -> int:
    """The position of the object named `focus`, else a SceneError."""
    if not isinstance(focus, str) or focus not in objects:
        raise SceneError(
            f"unknown focus object {focus!r} (objects: {', '.join(objects.names)})"
        )
    return objects.position(focus)
