"""A Task as the learner sees it: interned examples, argument types, signatures.

Everything here works on stored arities: for interpretations every relation
and the target carry the hidden example id as their first column, whose
type is `EXAMPLE`. Types not declared by the task are inferred: argument
positions whose constants overlap are one type (union-find over positions).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import TaskError
from ..facts.bindings import Store
from ..facts.codec import RowCodec, rows_in
from ..facts.factbase import FactBase
from ..facts.rows import unique_values

Key = tuple[str, int]
EXAMPLE = "$example"


@dataclass(frozen=True)
class Signature:
    """One predicate usable in clause bodies, in stored arity."""

    name: str
    arity: int
    types: tuple[str, ...]
    modes: tuple[tuple[str, ...], ...]  # allowed in/out patterns, one entry per stored position
    hidden: bool

    @property
    def key(self) -> Key:
        return (self.name, self.arity)


@dataclass
class Problem:
    """Interned examples and the literal language for one target."""

    store: Store
    target: Key  # stored key
    hidden: bool
    head_types: tuple[str, ...]
    signatures: list[Signature]
    examples: np.ndarray  # (n, stored arity) ids, positives first
    is_pos: np.ndarray  # bool per example
    numeric_types: frozenset[str]
    continuous: frozenset[str]
    constants: dict[str, np.ndarray] = field(default_factory=dict)
    head_domains: list[np.ndarray] = field(default_factory=list)

    @property
    def recursive(self) -> bool:
        """May clause bodies use the target?"""
        return any(sig.key == self.target for sig in self.signatures)

    def universe(self, limit: int) -> np.ndarray | None:
        """Every tuple over the head's type domains, or None when there are over `limit`."""
        sizes = [len(d) for d in self.head_domains]
        if float(np.prod(sizes, dtype=np.float64)) > limit:
            return None
        grids = np.meshgrid(*self.head_domains, indexing="ij")
        return np.stack([g.ravel() for g in grids], axis=1).astype(np.int64)

    @property
    def n_pos(self) -> int:
        return int(self.is_pos.sum())


class _UnionFind:
    def __init__(self, n: int) -> None:
        self.parent = list(range(n))

    def find(self, i: int) -> int:
        while self.parent[i] != i:
            self.parent[i] = self.parent[self.parent[i]]
            i = self.parent[i]
        return i

    def union(self, i: int, j: int) -> None:
        a, b = self.find(i), self.find(j)
        if a != b:
            self.parent[max(a, b)] = min(a, b)


def _shift(key: Key, hidden: bool) -> Key:
    return (key[0], key[1] + 1) if hidden else key


def infer_types(
    columns: dict[Key, list[np.ndarray]], declared: dict[Key, tuple[str, ...]]
) -> dict[Key, tuple[str, ...]]:
    """A type name per argument position; positions sharing constants share a type.

    `columns` maps each (stored) key to its columns of ids; `declared` gives
    type names for some keys. Undeclared positions join the type of any
    position they share a constant with.
    """
    nodes = [(key, i) for key, cols in columns.items() for i in range(len(cols))]
    index = {node: n for n, node in enumerate(nodes)}
    uf = _UnionFind(len(nodes))
    names: dict[str, int] = {}
    for key, types in declared.items():
        for i, name in enumerate(types):
            if (key, i) in index:
                first = names.setdefault(name, index[(key, i)])
                uf.union(first, index[(key, i)])
    ids, owners = [], []
    for node, n in index.items():
        if node[0] in declared:
            continue
        col = unique_values(columns[node[0]][node[1]])
        ids.append(col)
        owners.append(np.full(len(col), n))
    if ids:
        all_ids, all_owners = np.concatenate(ids), np.concatenate(owners)
        declared_ids = [
            (unique_values(columns[k][i]), index[(k, i)]) for k, i in nodes if k in declared
        ]
        for col, n in declared_ids:
            all_ids = np.append(all_ids, col)
            all_owners = np.append(all_owners, np.full(len(col), n))
        order = np.lexsort((all_owners, all_ids))
        all_ids, all_owners = all_ids[order], all_owners[order]
        same = all_ids[1:] == all_ids[:-1]
        pairs = set(zip(all_owners[:-1][same].tolist(), all_owners[1:][same].tolist(), strict=True))
        for a, b in pairs:
            uf.union(a, b)
    root_name = {uf.find(n): name for name, n in names.items()}
    out: dict[Key, tuple[str, ...]] = {}
    for key, cols in columns.items():
        out[key] = tuple(
            root_name.get(uf.find(index[(key, i)]), f"t{uf.find(index[(key, i)])}")
            for i in range(len(cols))
        )
    return out


def _signature_modes(task, key: Key, hidden: bool, arity: int) -> tuple[tuple[str, ...], ...]:
    visible = (key[0], arity - 1 if hidden else arity)
    prefix = ("in",) if hidden else ()
    patterns = []
    if task.modes and visible in task.modes:
        patterns = [tuple(p) for p in task.modes[visible]]
    elif task.directions and visible in task.directions:
        patterns = [tuple(task.directions[visible])]
    if not patterns and key in task.background.externals:
        # A Prolog predicate without a direction is called with every argument bound.
        patterns = [("in",) * visible[1]]
    if not patterns:
        patterns = [("out",) * visible[1]]
    return tuple(prefix + p for p in patterns)


def build_problem(
    task,
    *,
    negatives: str = "auto",
    max_negatives: int = 20000,
    recursion: bool = True,
    seed: int = 0,
) -> Problem:
    """The learner's view of `task`: examples interned, types and signatures fixed."""
    fb: FactBase = task.background
    hidden = bool(task.interpretations)
    if fb.externals:
        # The learner reads its recursive literals FOIL's way, through the examples; only
        # a finished theory is run by Prolog (Theory.covers on the task's own facts).
        fb = fb.copy()
        fb.prolog_recursion = False
    store = Store(fb)
    target = _shift(task.key, hidden)
    pos = store.intern(task.pos, target[1])
    if negatives not in ("auto", "given", "closed_world"):
        raise TaskError(f"negatives must be 'auto', 'given' or 'closed_world', not {negatives!r}")
    use_given = negatives == "given" or (negatives == "auto" and task.neg is not None)
    if use_given and task.neg is None:
        raise TaskError(f"{task.name or task.target}: negatives='given' but the task has none")
    given_neg = store.intern(task.neg, target[1]) if use_given else None

    if task.body_preds is not None:
        body = [_shift(k, hidden) for k in task.body_preds]
        missing = [k for k in body if k not in fb.predicates()]
        for k in missing:
            fb.declare(*k)
    else:
        body = [k for k in fb.predicates() if k != target]
    body = [k for k in body if k != target]
    columns: dict[Key, list[np.ndarray]] = {}
    for key in body:
        rows = fb.relation(*key)
        columns[key] = [rows[:, i] for i in range(key[1])]
    examples = pos if given_neg is None else np.concatenate([pos, given_neg])
    columns[target] = [examples[:, i] for i in range(target[1])]
    declared = {}
    for vkey, types in (task.types or {}).items():
        skey = _shift(vkey, hidden)
        if skey in columns:
            declared[skey] = ((EXAMPLE,) if hidden else ()) + tuple(types)
    if not hidden and any(k in fb.externals and k not in declared for k in body):
        # A Prolog predicate's rows are not known before it is called, so nothing says
        # which values it takes: untyped, as Popper reads a bias without types, every
        # argument of the task then has one type.
        declared = {k: ("$untyped",) * k[1] for k in columns}
    types = infer_types(
        {k: (c[1:] if hidden else c) for k, c in columns.items()},
        {k: (t[1:] if hidden else t) for k, t in declared.items()},
    )
    if hidden:
        types = {k: (EXAMPLE, *t) for k, t in types.items()}

    domains = _domains(columns, types, task, store)
    numeric = frozenset(
        t for t, ids in domains.items() if len(ids) and not np.isnan(store.numeric(ids)).any()
    )
    # An inferred numeric type with fractions is continuous, as FOIL 6 would declare it.
    declared_names = {t for ts in (task.types or {}).values() for t in ts}
    continuous = set(task.continuous) | {
        t
        for t in numeric - declared_names
        if np.any(store.numeric(domains[t]) % 1 != 0)
    }

    signatures = [
        Signature(k[0], k[1], types[k], _signature_modes(task, k, hidden, k[1]), hidden)
        for k in body
    ]
    if recursion and task.recursion:
        signatures.append(
            Signature(
                target[0],
                target[1],
                types[target],
                _signature_modes(task, target, hidden, target[1]),
                hidden,
            )
        )
    head_types = types[target]
    if given_neg is None:
        neg = closed_world_negatives(pos, [domains[t] for t in head_types], max_negatives, seed)
    else:
        neg = given_neg
    constants = {}
    for tname, values in (task.constants or {}).items():
        ids = [store.symbols.lookup(v) for v in values]
        constants[tname] = np.array([i for i in ids if i is not None], dtype=np.int64)
    return Problem(
        store=store,
        target=target,
        hidden=hidden,
        head_types=head_types,
        signatures=signatures,
        examples=np.concatenate([pos, neg]),
        is_pos=np.concatenate([np.ones(len(pos), bool), np.zeros(len(neg), bool)]),
        numeric_types=numeric,
        continuous=frozenset(continuous),
        constants=constants,
        head_domains=[domains[t] for t in head_types],
    )


def _domains(columns, types, task, store: Store) -> dict[str, np.ndarray]:
    parts: dict[str, list[np.ndarray]] = {}
    for key, cols in columns.items():
        for col, tname in zip(cols, types[key], strict=True):
            parts.setdefault(tname, []).append(col)
    for tname, values in (getattr(task, "domains", None) or {}).items():
        if tname in parts:
            parts[tname].append(store.symbols.intern_many(values))
    return {t: unique_values(np.concatenate(cols)) for t, cols in parts.items()}


def closed_world_negatives(
    pos: np.ndarray, domains: list[np.ndarray], limit: int, seed: int
) -> np.ndarray:
    """Every tuple over the head's type domains that is not positive, sampled to `limit`."""
    sizes = [len(d) for d in domains]
    total = int(np.prod(sizes, dtype=np.float64)) if sizes else 1
    if total <= max(limit, 1) * 2:
        grids = np.meshgrid(*domains, indexing="ij")
        every = np.stack([g.ravel() for g in grids], axis=1).astype(np.int64)
        keep = ~rows_in(every, pos)
        out = every[keep]
        if len(out) > limit:
            rng = np.random.default_rng(seed)
            out = out[np.sort(rng.choice(len(out), size=limit, replace=False))]
        return out
    rng = np.random.default_rng(seed)
    found = np.empty((0, len(domains)), dtype=np.int64)
    while len(found) < limit:
        draw = np.stack([d[rng.integers(0, len(d), size=2 * limit)] for d in domains], axis=1)
        found = np.concatenate([found, draw[~rows_in(draw, pos)]])
        _, first = np.unique(RowCodec.for_rows(found).encode_rows(found), return_index=True)
        found = found[np.sort(first)]
    return found[:limit]
