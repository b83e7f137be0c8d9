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

from collections.abc import Iterator, Sequence
from functools import lru_cache

import numpy as np

from foilkit import Atom, Const, FactBase, SymbolTable

from .errors import SceneError
from .layout import Layout, check_contact_eps
from .motion import drop_parting, parting, velocities
from .placed_scene import PlacedScene
from .placement import Placement
from .predicates import PREDICATES, Pairs, Predicate
from .scene import Scene

Key = tuple[str, int]


class FactSet:
    """The spatial facts of one scene (one step): an immutable set of ground atoms.

    Iterating yields `foilkit.Atom`s, so a FactSet is an interpretation that
    `foilkit.Task.from_interpretations` takes as it is; `to_factbase()` gives
    a `foilkit.FactBase` without building atoms. Stored compactly as rows of
    (predicate, object, object) numbers; atoms are built on first use.

    `objects` are the names of the objects the facts are about (the focus and
    its neighbours), `focus` the focus object's name or None. Membership
    takes an `Atom` or its text: `"intersect(b,f)" in fs`. Two fact sets are
    equal when they hold the same facts, in whatever order.
    """

    __slots__ = ("_vocab", "_consts", "_rows", "_atoms", "_keys", "focus", "objects")

    def __init__(
        self,
        vocab: Sequence[Key],
        consts: Sequence[Const],
        rows: np.ndarray | list[tuple[int, int, int]],
        objects: Sequence[str],
        focus: str | None = None,
    ) -> None:
        self._vocab = tuple(vocab)
        self._consts = tuple(consts)
        # (predicate, A, B) numbers, B repeating A for a type fact: an int
        # array (block path) or a list of tuples (scene path), kept as given.
        self._rows = rows
        self._atoms: tuple[Atom, ...] | None = None
        self._keys: frozenset | None = None
        self.objects = tuple(objects)
        self.focus = focus

    @property
    def atoms(self) -> tuple[Atom, ...]:
        """The facts as atoms, grouped by predicate in table order (types first)."""
        if self._atoms is None:
            vocab, consts = self._vocab, self._consts
            self._atoms = tuple(
                Atom(vocab[p][0], (consts[a], consts[b]) if vocab[p][1] == 2 else (consts[a],))
                for p, a, b in self._row_list()
            )
        return self._atoms

    @property
    def rows(self) -> np.ndarray:
        """The facts as a read-only (facts, 3) int array of (predicate, A, B) numbers:
        the predicate indexes `predicates()`, A and B index the objects of the
        scene or layout the facts came from (B repeats A for a type fact), in
        stored order. Fact sets of one layout and predicate table hold equal
        facts in the same order when these rows are equal."""
        rows = self._rows
        if not isinstance(rows, np.ndarray) or rows.flags.writeable:
            rows = np.array(rows, dtype=np.int64).reshape(-1, 3)
            rows.setflags(write=False)
            self._rows = rows
        return rows

    def _row_list(self) -> list:
        rows = self._rows
        return rows.tolist() if isinstance(rows, np.ndarray) else rows

    def __iter__(self) -> Iterator[Atom]:
        return iter(self.atoms)

    def __len__(self) -> int:
        return len(self._rows)

    def _keyset(self) -> frozenset:
        if self._keys is None:
            names = [c.value for c in self._consts]
            vocab = self._vocab
            self._keys = frozenset(
                (*vocab[p], names[a], names[b] if vocab[p][1] == 2 else None)
                for p, a, b in self._row_list()
            )
        return self._keys

    def __contains__(self, item: object) -> bool:
        if isinstance(item, str):
            return any(str(a) == item for a in self.atoms)
        if not isinstance(item, Atom) or item.arity not in (1, 2):
            return False
        if not all(isinstance(arg, Const) for arg in item.args):
            return False
        values = [arg.value for arg in item.args]
        return (item.pred, item.arity, values[0], values[1] if item.arity == 2 else None) in (
            self._keyset()
        )

    def __eq__(self, other: object) -> bool:
        if isinstance(other, FactSet):
            return self._keyset() == other._keyset()
        return NotImplemented

    def __hash__(self) -> int:
        return hash(self._keyset())

    def tuples(self, pred: str) -> list[tuple[str, ...]]:
        """Argument tuples of the facts of `pred` (object names), in stored order."""
        names = [c.value for c in self._consts]
        return [
            (names[a], names[b])[: self._vocab[p][1]]
            for p, a, b in self._row_list()
            if self._vocab[p][0] == pred
        ]

    def predicates(self) -> list[Key]:
        """Every `(name, arity)` this fact set could hold: its types and relations."""
        return list(self._vocab)

    def to_factbase(self, symbols: SymbolTable | None = None) -> FactBase:
        """The facts in a new `foilkit.FactBase`; relations that hold nowhere are declared."""
        base = FactBase(symbols=symbols)
        ids = base.symbols.intern_many(c.value for c in self._consts)
        table = np.asarray(self._rows, dtype=np.int64).reshape(-1, 3)
        pids = table[:, 0]
        for p, (name, arity) in enumerate(self._vocab):
            rows = table[pids == p, 1:1 + arity]
            if len(rows):
                base.add_rows((name, arity), ids[rows])
            elif arity == 2:
                base.declare(name, arity)
        return base

    def __str__(self) -> str:
        """Prolog facts, one a line, sorted (readable by `foilkit.read_facts`)."""
        return "\n".join(f"{line}." for line in sorted(map(str, self.atoms)))

    def __repr__(self) -> str:
        focus = f", focus={self.focus!r}" if self.focus is not None else ""
        return f"<FactSet {len(self)} facts about {', '.join(self.objects)}{focus}>"


# Predicates (the types, then the table); each object's type id, as an array and
# as a tuple; each object's constant.
Vocabulary = tuple[tuple[Key, ...], np.ndarray, tuple[int, ...], tuple[Const, ...]]


def _vocabulary(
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


def _check_k(k: object) -> int:
    if isinstance(k, bool) or not isinstance(k, int | np.integer) or k < 0:
        raise SceneError(f"k (the number of nearest objects) must be an int >= 0, not {k!r}")
    return int(k)


def _check_predicates(predicates: Sequence[Predicate]) -> tuple[Predicate, ...]:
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


def _block_rows(
    placed: Placement, focus: int | None, k: int, predicates: tuple[Predicate, ...],
    velocity: np.ndarray | None,
) -> tuple[Vocabulary, np.ndarray, np.ndarray, np.ndarray]:
    """(vocabulary, keep, step, rows): which objects each step keeps, and every
    fact of the block as its step and a (pred, A, B) row, B repeating A for a
    type fact. Type facts come first (step by step, in layout order), then the
    relations in table order. `velocity` is the objects' (steps, objects, 2)
    velocities (`spatial.motion`): pairs that part are not in contact."""
    n = len(placed.layout)
    vocabulary = _vocabulary(placed.layout.names, placed.layout.types, predicates)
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


def _emit(
    placed: Placement, focus: int | None, k: int, predicates: tuple[Predicate, ...],
    velocity: np.ndarray | None,
) -> list[FactSet]:
    (vocab, _, _, consts), keep, step, rows = _block_rows(placed, focus, k, predicates,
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


def _scene_facts(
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
    vocab, _, type_of, consts = _vocabulary(names, types, predicates)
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
    index = None if focus is None else _focus_index(scene, focus)
    velocity = velocities(scene.to_state()[None], scene.layout)
    return _scene_facts(scene.placed, scene.names, scene.types, index, _check_k(k),
                        _check_predicates(predicates), None if velocity is None else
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
    index = None if focus is None else _focus_index(layout, focus)
    k = _check_k(k)
    preds = _check_predicates(predicates)
    contact_eps = check_contact_eps(contact_eps)
    if len(arr) <= _FEW_STEPS:
        # The block machinery's fixed cost is that of about three single scenes.
        arr = layout.check_states(arr)
        names, types = layout.names, layout.types
        return [_scene_facts(PlacedScene.from_state(row, layout, contact_eps), names, types,
                             index, k, preds, v)
                for row, v in zip(arr, _rows(arr, layout), strict=True)]
    return _emit(Placement(arr, layout, contact_eps), index, k, preds, velocities(arr, layout))


def _rows(states: np.ndarray, layout: Layout) -> list:
    """Each state's velocities as `_scene_facts` takes them: [vx, vy] per object, or None."""
    velocity = velocities(states, layout)
    return [None] * len(states) if velocity is None else velocity.tolist()


_FEW_STEPS = 2


class FactStream:
    """`block_facts` of the same scenes step after step, when only some objects move.

    A rollout or a planner advances a stack of scenes (one per row) in which
    most objects stay put. Called with each new (scenes, layout.size) state
    array, the stream places the objects outside `moving` once, with the
    distances between them, and from then on only the moving ones; the fact
    sets are those `block_facts(states, layout, focus, k)` gives, fact for
    fact and in the same order. When the pose of a non-moving object changes
    (or the number of scenes does), it starts again from those states.

        >>> from spatial import Scene, SceneObject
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
        self._index = None if focus is None else _focus_index(layout, focus)
        self.k = _check_k(k)
        if isinstance(moving, str):
            raise SceneError(f"moving must be a list of object names, not the string {moving!r}")
        mask = np.zeros(len(layout), dtype=bool)
        for name in moving:
            mask[_focus_index(layout, name)] = True
        self.moving = tuple(n for n, m in zip(layout.names, mask.tolist(), strict=True) if m)
        self._mask = mask
        # Only poses place an object: the other objects' extra properties may change.
        self._fixed = layout.pose_columns()[~mask].reshape(-1)
        self.contact_eps = check_contact_eps(contact_eps)
        self.predicates = _check_predicates(predicates)
        self._base: Placement | None = None
        self._values: np.ndarray | None = None

    def __call__(self, states: np.ndarray) -> list[FactSet]:
        """The fact sets of every row of `states`, as `block_facts` gives them."""
        arr = np.asarray(states, dtype=np.float64)
        if arr.ndim != 2:
            raise SceneError(f"a FactStream takes a (scenes, {self.layout.size}) array, not "
                             f"{arr.shape}")
        arr = self.layout.check_states(arr)
        if len(arr) <= _FEW_STEPS:
            # As in block_facts: a scene or two cost less one by one than as a block.
            return [_scene_facts(PlacedScene.from_state(row, self.layout, self.contact_eps),
                                 self.layout.names, self.layout.types, self._index, self.k,
                                 self.predicates, v)
                    for row, v in zip(arr, _rows(arr, self.layout), strict=True)]
        fixed = arr[:, self._fixed]
        if self._base is None or len(arr) != self._base.steps or not np.array_equal(
                fixed, self._values):
            self._base = placed = Placement(arr, self.layout, self.contact_eps)
            self._values = fixed.copy()
        else:
            placed = self._base.moved(arr, self._mask)
        return _emit(placed, self._index, self.k, self.predicates, velocities(arr, self.layout))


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
    index = None if focus is None else _focus_index(layout, focus)
    k = _check_k(k)
    preds = _check_predicates(predicates)
    contact_eps = check_contact_eps(contact_eps)
    if symbols is not None and not isinstance(symbols, SymbolTable):
        raise SceneError(f"symbols must be a foilkit.SymbolTable, not {type(symbols).__name__}")
    if isinstance(first_id, bool) or not isinstance(first_id, int | np.integer) or first_id < 0:
        raise SceneError(f"first_id (the first example id) must be an int >= 0, not {first_id!r}")
    if len(arr) <= _FEW_STEPS:
        arr = layout.check_states(arr)
        vocab, type_of, keep, step, rows = _few_rows(arr, layout, index, k, preds, contact_eps)
    else:
        vocabulary, keep, step, rows = _block_rows(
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
    """`_block_rows` for a few steps, through the single-scene path."""
    vocab, _, type_of, _ = _vocabulary(layout.names, layout.types, predicates)
    keep = np.zeros((len(arr), len(layout)), dtype=bool)
    steps, rows = [], []
    for s, (state, velocity) in enumerate(zip(arr, _rows(arr, layout), strict=True)):
        placed = PlacedScene.from_state(state, layout, contact_eps)
        fs = _scene_facts(placed, layout.names, layout.types, focus, k, predicates, velocity)
        keep[s, [layout.position(o) for o in fs.objects]] = True
        steps.append(np.full(len(fs), s))
        rows.append(np.asarray(fs._rows, dtype=np.int64).reshape(-1, 3))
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


def neighbours(scene: Scene, focus: str, k: int = 1) -> tuple[str, ...]:
    """The objects `facts(scene, focus, k)` keeps besides the focus, in scene order.

    Those whose `contact` edge to the focus in `scene.graph` is true, or where
    none is, the `k` with the smallest `distance`.
    """
    return tuple(o for o in facts(scene, focus, k, predicates=()).objects if o != focus)


def _focus_index(objects: Layout | Scene, focus: object) -> int:
    if not isinstance(focus, str) or focus not in objects:
        raise SceneError(
            f"unknown focus object {focus!r} (objects: {', '.join(objects.names)})"
        )
    return objects.position(focus)
