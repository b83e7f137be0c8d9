"""Order the derived predicates of a program into strata for bottom-up evaluation.

Each stratum is one strongly connected component of the predicate dependency
graph (head depends on every body predicate). A negated dependency inside a
component is negation through recursion: no stratified model exists, and the
error names the cycle.

    >>> deps = {("p", 1): [(("q", 1), False)], ("q", 1): [(("p", 1), False)]}
    >>> [sorted(c) for c in components(deps)]
    [[('p', 1), ('q', 1)]]
"""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping, Sequence

Key = tuple[str, int]
#: For each derived predicate: (body predicate, negated?) pairs.
Dependencies = Mapping[Key, Sequence[tuple[Key, bool]]]


def components(deps: Dependencies) -> list[list[Key]]:
    """Strongly connected components, dependencies before their dependents.

    Tarjan's algorithm, iterative so that long rule chains cannot overflow
    the Python stack.
    """
    index: dict[Key, int] = {}
    low: dict[Key, int] = {}
    on_stack: set[Key] = set()
    stack: list[Key] = []
    out: list[list[Key]] = []
    counter = 0

    def successors(node: Key) -> list[Key]:
        return [dep for dep, _ in deps.get(node, ()) if dep in deps]

    for root in deps:
        if root in index:
            continue
        work = [(root, iter(successors(root)))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = counter
                    counter += 1
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(successors(child))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                parent = work[-1][0]
                low[parent] = min(low[parent], low[node])
            if low[node] == index[node]:
                component = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == node:
                        break
                out.append(component)
    return out


Edge = tuple[Key, Key, bool]


def negative_cycle(deps: Dependencies, component: Sequence[Key]) -> list[Edge] | None:
    """A dependency cycle inside `component` that uses a negated edge, or None.

    Edges are (head, body predicate, negated); the last edge leads back to the first head.
    """
    members = set(component)
    for head in component:
        for body, negated in deps.get(head, ()):
            if negated and body in members:
                return [(head, body, True), *_path(deps, members, body, head)]
    return None


def _path(deps: Dependencies, members: set[Key], start: Key, goal: Key) -> list[Edge]:
    """Edges of a shortest dependency path from `start` to `goal` within `members`."""
    if start == goal:
        return []
    previous: dict[Key, Edge] = {}
    queue = deque([start])
    while queue and goal not in previous:
        node = queue.popleft()
        for body, negated in deps.get(node, ()):
            if body in members and body not in previous and body != start:
                previous[body] = (node, body, negated)
                queue.append(body)
    edges: list[Edge] = []
    node = goal
    while node != start:
        edge = previous[node]
        edges.append(edge)
        node = edge[0]
    return edges[::-1]


def describe_cycle(cycle: Sequence[Edge]) -> str:
    """`p/1 -> not q/1 -> p/1`: each arrow is "depends on", `not` when negated."""
    parts = [f"{cycle[0][0][0]}/{cycle[0][0][1]}"]
    for _, (name, arity), negated in cycle:
        parts.append(("not " if negated else "") + f"{name}/{arity}")
    return " -> ".join(parts)
