"""Generated versions of the shared ILP tasks, at any scale, for the FOIL benchmark.

Each generator draws individuals at random (seeded) and labels examples by the
task's intended definition, in the same proportions as the shared task
(families, a DAG, Michalski-style trains, Zendo scenes). `scale=1` gives
about the size of the shared task; `scale=10` ten times its individuals and
examples.

    >>> train = eastbound(scale=10, seed=0)
    >>> len(train.pos) + len(train.neg)
    400
"""

from __future__ import annotations

import numpy as np

from foilkit import Task
from foilkit.facts.factbase import FactBase


def _sample(rng, items, k):
    items = sorted(items)
    k = min(k, len(items))
    return [items[i] for i in sorted(rng.choice(len(items), k, replace=False))]


def _family(scale: int, seed: int):
    """Family trees four generations deep, about 80 people per unit of scale."""
    rng = np.random.default_rng(seed)
    parent, male, female = [], set(), set()
    count = 0

    def person(sex=None):
        nonlocal count
        name = f"p{count}"
        count += 1
        sex = sex or ("m" if rng.random() < 0.5 else "f")
        (male if sex == "m" else female).add(name)
        return name

    for _ in range(4 * scale):
        generation = [(person("m"), person("f"))]
        for _depth in range(3):
            children_gen = []
            for dad, mum in generation:
                for _ in range(rng.integers(1, 4)):
                    child = person()
                    parent += [(dad, child), (mum, child)]
                    if rng.random() < 0.6:
                        spouse = person("f" if child in male else "m")
                        couple = (child, spouse) if child in male else (spouse, child)
                        children_gen.append(couple)
            generation = children_gen or generation[:0]
            if not generation:
                break
    people = sorted(male | female)
    bk = FactBase()
    bk.add_tuples("parent", parent)
    bk.add_tuples("male", [(p,) for p in sorted(male)])
    bk.add_tuples("female", [(p,) for p in sorted(female)])
    return rng, bk, parent, male, female, people


def _children(parent):
    out: dict[str, list[str]] = {}
    for p, c in parent:
        out.setdefault(p, []).append(c)
    return out


def _task(bk, target, arity, rng, true, universe, n_pos, n_neg, body, recursion=False):
    pos = _sample(rng, true, n_pos)
    neg = _sample(rng, set(universe) - set(true), n_neg)
    for key in body:
        bk.declare(*key)
    return Task(bk, target, arity, pos, neg, body_preds=body, recursion=recursion, name=target)


def _pairs(people, rng, n):
    idx = rng.integers(0, len(people), size=(n, 2))
    return {(people[a], people[b]) for a, b in idx.tolist()}


def grandparent(scale: int = 1, seed: int = 0) -> Task:
    rng, bk, parent, _, _, people = _family(scale, seed)
    kids = _children(parent)
    true = {(g, c) for g in kids for p in kids[g] for c in kids.get(p, ())}
    universe = true | _pairs(people, rng, 200 * scale)
    body = [("parent", 2), ("male", 1), ("female", 1)]
    return _task(bk, "grandparent", 2, rng, true, universe, 40 * scale, 80 * scale, body)


def aunt(scale: int = 1, seed: int = 0) -> Task:
    rng, bk, parent, _, female, people = _family(scale, seed)
    kids = _children(parent)
    sibling = {(a, b) for cs in kids.values() for a in cs for b in cs if a != b}
    bk.add_tuples("sibling", sorted(sibling))
    true = {(a, c) for a, s in sibling if a in female for c in kids.get(s, ())}
    # Uncles are the hard negatives: siblings of a parent, but male.
    uncles = {(a, c) for a, s in sibling if a not in female for c in kids.get(s, ())}
    universe = true | uncles | _pairs(people, rng, 60 * scale)
    body = [("parent", 2), ("male", 1), ("female", 1), ("sibling", 2)]
    return _task(bk, "aunt", 2, rng, true, universe, 13 * scale, 26 * scale, body)


def ancestor(scale: int = 1, seed: int = 0) -> Task:
    rng, bk, parent, _, _, people = _family(scale, seed)
    kids = _children(parent)
    true = set()
    for p in people:
        stack, seen = list(kids.get(p, ())), set()
        while stack:
            c = stack.pop()
            if c not in seen:
                seen.add(c)
                stack += kids.get(c, ())
        true |= {(p, c) for c in seen}
    universe = true | _pairs(people, rng, 200 * scale)
    body = [("parent", 2), ("male", 1), ("female", 1)]
    return _task(bk, "ancestor", 2, rng, true, universe, 40 * scale, 80 * scale, body, True)


def path(scale: int = 1, seed: int = 0) -> Task:
    """A random DAG of about 27 nodes per unit of scale, in components of 27."""
    rng = np.random.default_rng(seed)
    edges = []
    for comp in range(scale):
        names = [f"n{comp}_{i}" for i in range(27)]
        for i in range(26):
            for j in rng.choice(np.arange(i + 1, 27), size=min(rng.integers(1, 3), 26 - i),
                                replace=False):
                edges.append((names[i], names[int(j)]))
    nodes = sorted({n for e in edges for n in e})
    succ: dict[str, list[str]] = {}
    for a, b in edges:
        succ.setdefault(a, []).append(b)
    reach = set()
    for a in nodes:
        stack, seen = list(succ.get(a, ())), set()
        while stack:
            c = stack.pop()
            if c not in seen:
                seen.add(c)
                stack += succ.get(c, ())
        reach |= {(a, c) for c in seen}
    bk = FactBase()
    bk.add_tuples("edge", sorted(set(edges)))
    universe = {(a, b) for a in nodes for b in nodes if a.split("_")[0] == b.split("_")[0]}
    return _task(bk, "path", 2, rng, reach, universe, 60 * scale, 120 * scale, [("edge", 2)],
                 True)


def eastbound(scale: int = 1, seed: int = 0) -> Task:
    """Trains of 2-4 cars; eastbound when some car is short and closed."""
    rng = np.random.default_rng(seed)
    facts: dict[str, list[tuple]] = {}
    labels = {}
    for t in range(40 * scale):
        train = f"t{t}"
        facts.setdefault("train", []).append((train,))
        east = False
        for c in range(rng.integers(2, 5)):
            car = f"{train}_c{c}"
            facts.setdefault("has_car", []).append((train, car))
            short = rng.random() < 0.45
            closed = rng.random() < 0.35
            east |= short and closed
            facts.setdefault("short" if short else "long", []).append((car,))
            facts.setdefault("roof_closed" if closed else "roof_open", []).append((car,))
            wheels = "two_wheels" if rng.random() < 0.5 else "three_wheels"
            facts.setdefault(wheels, []).append((car,))
            load = f"{car}_l"
            facts.setdefault("has_load", []).append((car, load))
            shape = ("circle", "triangle", "rectangle")[rng.integers(3)]
            facts.setdefault(shape, []).append((load,))
        labels[(train,)] = east
    bk = FactBase()
    for name, rows in facts.items():
        bk.add_tuples(name, rows)
    body = [(k, len(v[0])) for k, v in facts.items() if k != "train"]
    pos = [e for e, lab in labels.items() if lab]
    neg = [e for e, lab in labels.items() if not lab]
    return Task(bk, "eastbound", 1, pos, neg, body_preds=body, recursion=False, name="eastbound")


def zendo(scale: int = 1, seed: int = 0) -> Task:
    """Scenes of 2-4 pieces; positive when a piece under 0.4 touches a red one."""
    rng = np.random.default_rng(seed)
    facts: dict[str, list[tuple]] = {"piece": [], "size": [], "contact": []}
    labels = {}
    for s in range(60 * scale):
        scene = f"s{s}"
        pieces = [f"{scene}_p{i}" for i in range(rng.integers(2, 5))]
        colour = {}
        size = {}
        for p in pieces:
            facts["piece"].append((scene, p))
            size[p] = round(float(rng.uniform(0.1, 1.0)), 3)
            facts["size"].append((p, size[p]))
            colour[p] = ("red", "green", "blue")[rng.integers(3)]
            facts.setdefault(colour[p], []).append((p,))
        touching = set()
        for i, a in enumerate(pieces):
            for b in pieces[i + 1 :]:
                if rng.random() < 0.4:
                    touching |= {(a, b), (b, a)}
        facts["contact"] += sorted(touching)
        labels[(scene,)] = any(size[a] < 0.4 and colour[b] == "red" for a, b in touching)
    bk = FactBase()
    for name, rows in facts.items():
        if rows:
            bk.add_tuples(name, rows)
    body = [("piece", 2), ("size", 2), ("contact", 2), ("red", 1), ("green", 1), ("blue", 1)]
    for key in body:
        bk.declare(*key)
    pos = [e for e, lab in labels.items() if lab]
    neg = [e for e, lab in labels.items() if not lab]
    return Task(bk, "zendo", 1, pos, neg, body_preds=body, recursion=False, name="zendo")


GENERATORS = {
    "ancestor": ancestor,
    "aunt": aunt,
    "eastbound": eastbound,
    "grandparent": grandparent,
    "path": path,
    "zendo": zendo,
}
