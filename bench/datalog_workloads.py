"""The workloads of bench/datalog.py: seeded fact generators and each program in
three forms (foilkit's Prolog syntax, Soufflé, and SQL for DuckDB).

Every fact is a tuple of non-negative integers, so that all engines read the
same tab-separated or CSV files. A workload's answer count is the number of
rows of its `output` predicate.

    >>> facts = WORKLOADS["chain1k"].facts()
    >>> facts["edge"].shape, facts["edge"][:2].tolist()
    ((999, 2), [[0, 1], [1, 2]])
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

Facts = dict[str, np.ndarray]

CLOSURE = "path(X,Y) :- edge(X,Y).\npath(X,Y) :- edge(X,Z), path(Z,Y).\n"
NONLINEAR = "tc(X,Y) :- edge(X,Y).\ntc(X,Z) :- tc(X,Y), tc(Y,Z).\n"
SAME_GENERATION = (
    "sg(X,Y) :- parent(P,X), parent(P,Y), X \\= Y.\nsg(X,Y) :- parent(A,X), sg(A,B), parent(B,Y).\n"
)
ANDERSEN = (
    "pt(V,O) :- new(V,O).\n"
    "pt(V,O) :- assign(V,W), pt(W,O).\n"
    "hpt(P,O) :- store(V,W), pt(V,P), pt(W,O).\n"
    "pt(V,O) :- load(V,W), pt(W,P), hpt(P,O).\n"
)
UNREACHABLE = (
    "reach(X) :- root(X).\nreach(Y) :- reach(X), edge(X,Y).\nunreach(X) :- node(X), \\+ reach(X).\n"
)
JOIN3 = "q(X,Y,Z) :- r(X,Y), s(Y,Z), t(Z,7).\n"
TRIANGLES = "tri(X,Y,Z) :- e(X,Y), e(Y,Z), e(X,Z), X < Y, Y < Z.\n"
POINT = "q(Y) :- edge(777,Y).\n"

SQL_CLOSURE = """
WITH RECURSIVE path(x, y) AS (
    SELECT c0, c1 FROM edge
    UNION
    SELECT e.c0, p.y FROM edge e JOIN path p ON e.c1 = p.x
) SELECT count(*) FROM path"""
SQL_SG = """
WITH RECURSIVE sg(x, y) AS (
    SELECT p.c1, q.c1 FROM parent p JOIN parent q ON p.c0 = q.c0 WHERE p.c1 <> q.c1
    UNION
    SELECT p.c1, q.c1 FROM parent p JOIN sg s ON p.c0 = s.x JOIN parent q ON q.c0 = s.y
) SELECT count(*) FROM sg"""
SQL_UNREACHABLE = """
WITH RECURSIVE reach(x) AS (
    SELECT c0 FROM root
    UNION
    SELECT e.c1 FROM reach r JOIN edge e ON e.c0 = r.x
) SELECT count(*) FROM node WHERE c0 NOT IN (SELECT x FROM reach)"""
SQL_JOIN3 = """SELECT count(*) FROM (SELECT DISTINCT r.c0, r.c1, s.c1 FROM r
    JOIN s ON s.c0 = r.c1 JOIN t ON t.c0 = s.c1 WHERE t.c1 = 7)"""
SQL_TRIANGLES = """SELECT count(*) FROM (SELECT DISTINCT a.c0, a.c1, b.c1 FROM e a
    JOIN e b ON b.c0 = a.c1 JOIN e c ON c.c0 = a.c0 AND c.c1 = b.c1
    WHERE a.c0 < a.c1 AND a.c1 < b.c1)"""
SQL_POINT = "SELECT count(*) FROM (SELECT DISTINCT c1 FROM edge WHERE c0 = 777)"

#: Semi-naive rounds for DuckDB where one recursive CTE cannot say it (two recursive
#: references, or two mutually recursive relations): (setup, round, stop) statements,
#: run by bench/datalog.py's DuckDB child until a round adds nothing.
SQL_LOOPS = {
    "nonlinear": (
        [
            "CREATE TABLE tc AS SELECT DISTINCT c0 AS x, c1 AS y FROM edge",
            "CREATE TABLE d AS SELECT * FROM tc",
        ],
        [
            "CREATE OR REPLACE TABLE n AS SELECT DISTINCT * FROM ("
            " SELECT d.x, t.y FROM d JOIN tc t ON t.x = d.y"
            " UNION ALL SELECT t.x, d.y FROM tc t JOIN d ON d.x = t.y)"
            " EXCEPT SELECT * FROM tc",
            "INSERT INTO tc SELECT * FROM n",
            "CREATE OR REPLACE TABLE d AS SELECT * FROM n",
        ],
        "SELECT count(*) FROM n",
        "SELECT count(*) FROM tc",
    ),
    "andersen": (
        [
            "CREATE TABLE pt AS SELECT DISTINCT c0 AS v, c1 AS o FROM new",
            "CREATE TABLE hpt (p INTEGER, o INTEGER)",
            "CREATE TABLE dpt AS SELECT * FROM pt",
            "CREATE TABLE dhpt AS SELECT * FROM hpt",
        ],
        [
            # New hpt from a delta of pt in either position, then new pt from the
            # deltas of pt and hpt; both against everything known so far.
            "CREATE OR REPLACE TABLE nh AS SELECT DISTINCT * FROM ("
            " SELECT a.o AS p, b.o FROM store s JOIN dpt a ON a.v = s.c0 JOIN pt b ON b.v = s.c1"
            " UNION ALL"
            " SELECT a.o, b.o FROM store s JOIN pt a ON a.v = s.c0 JOIN dpt b ON b.v = s.c1)"
            " EXCEPT SELECT * FROM hpt",
            "INSERT INTO hpt SELECT * FROM nh",
            "CREATE OR REPLACE TABLE np AS SELECT DISTINCT * FROM ("
            " SELECT a.c0 AS v, p.o FROM assign a JOIN dpt p ON p.v = a.c1"
            " UNION ALL"
            " SELECT l.c0, h.o FROM load l JOIN dpt p ON p.v = l.c1 JOIN hpt h ON h.p = p.o"
            " UNION ALL"
            " SELECT l.c0, h.o FROM load l JOIN pt p ON p.v = l.c1 JOIN nh h ON h.p = p.o)"
            " EXCEPT SELECT * FROM pt",
            "INSERT INTO pt SELECT * FROM np",
            "CREATE OR REPLACE TABLE dpt AS SELECT * FROM np",
        ],
        "SELECT (SELECT count(*) FROM np) + (SELECT count(*) FROM nh)",
        "SELECT count(*) FROM pt",
    ),
}


@dataclass(frozen=True)
class Workload:
    """One benchmark program over generated facts."""

    facts: Callable[[], Facts]
    rules: str  # foilkit (Prolog syntax)
    output: str  # the predicate whose rows are counted
    arity: int
    sql: str  # a query returning the count, or a key of SQL_LOOPS
    recursive: bool
    note: str = ""
    #: Input relations and their arities, for Soufflé's declarations.
    inputs: dict[str, int] = field(default_factory=dict)

    def souffle(self) -> str:
        """The program in Soufflé's syntax: every column a number, inputs from
        `NAME.facts` (tab-separated), the output's size printed."""
        decls = [f".decl {n}({_params(k)})\n.input {n}\n" for n, k in self.inputs.items()]
        heads = {
            line.split("(")[0]: line.split(":-")[0].count(",") + 1
            for line in self.rules.splitlines()
            if ":-" in line
        }
        decls += [f".decl {n}({_params(k)})\n" for n, k in heads.items() if n not in self.inputs]
        body = self.rules.replace("\\+ ", "!").replace("\\=", "!=")
        return "".join(decls) + body + f".printsize {self.output}\n"


def _params(arity: int) -> str:
    return ", ".join(f"c{i}:number" for i in range(arity))


def _unique(rows: np.ndarray) -> np.ndarray:
    return np.unique(rows, axis=0)


def chain(n: int) -> Callable[[], Facts]:
    def make() -> Facts:
        nodes = np.arange(n - 1, dtype=np.int64)
        return {"edge": np.stack([nodes, nodes + 1], axis=1)}

    return make


def random_graph(nodes: int, edges: int, seed: int) -> Callable[[], Facts]:
    def make() -> Facts:
        rng = np.random.default_rng(seed)
        return {"edge": _unique(rng.integers(0, nodes, size=(edges, 2)))}

    return make


def tree(n: int, seed: int) -> Callable[[], Facts]:
    """A random recursive tree: node c's parent is drawn among the nodes before it."""

    def make() -> Facts:
        rng = np.random.default_rng(seed)
        child = np.arange(1, n, dtype=np.int64)
        parent = (rng.random(n - 1) * child).astype(np.int64)
        return {"parent": np.stack([parent, child], axis=1)}

    return make


def andersen(seed: int, modules: int = 200, cross: float = 0.005) -> Facts:
    """Points-to facts of a random program of `modules` modules, each of 100 variables
    and 25 heap objects; `cross` of the assignments, loads and stores reach into
    another module (uniformly random programs either stay trivial or make every
    variable point to everything)."""
    rng = np.random.default_rng(seed)
    size, objects = 100, 25

    def pairs(n: int, right: int, far: float) -> np.ndarray:
        home = rng.integers(0, modules, n)
        there = np.where(rng.random(n) < far, rng.integers(0, modules, n), home)
        left = home * size + rng.integers(0, size, n)
        return _unique(np.stack([left, there * right + rng.integers(0, right, n)], 1))

    n = modules * size
    return {
        "new": pairs(n, objects, 0.0),
        "assign": pairs(n, size, cross),
        "load": pairs(n // 4, size, cross),
        "store": pairs(n // 4, size, cross),
    }


def unreachable(seed: int) -> Facts:
    """30,000 nodes, 50,000 random edges, 20 of them from the root (node 0), so that
    the root reaches the graph's giant component and misses the rest."""
    rng = np.random.default_rng(seed)
    nodes = 30_000
    edges = rng.integers(0, nodes, size=(50_000, 2))
    edges[:20, 0] = 0
    return {
        "node": np.arange(nodes, dtype=np.int64)[:, None],
        "root": np.zeros((1, 1), dtype=np.int64),
        "edge": _unique(edges),
    }


def join3(seed: int) -> Facts:
    """1,000,000 facts in three relations; the selection t(_, 7) keeps 1% of t."""
    rng = np.random.default_rng(seed)
    keys = 100_000

    def rel(n: int, left: int, right: int) -> np.ndarray:
        return _unique(np.stack([rng.integers(0, left, n), rng.integers(0, right, n)], 1))

    return {
        "r": rel(400_000, keys, keys),
        "s": rel(400_000, keys, keys),
        "t": rel(200_000, keys, 100),
    }


def triangles(seed: int) -> Facts:
    """200,000 directed edges, most inside clusters of 12 nodes (so triangles abound)."""
    rng = np.random.default_rng(seed)
    clusters, size, n = 3_000, 12, 200_000
    inside = int(n * 0.9)
    base = rng.integers(0, clusters, inside) * size
    local = base[:, None] + rng.integers(0, size, size=(inside, 2))
    far = rng.integers(0, clusters * size, size=(n - inside, 2))
    edges = _unique(np.concatenate([local, far]))
    return {"e": edges[edges[:, 0] != edges[:, 1]]}


def load1m(seed: int) -> Facts:
    rng = np.random.default_rng(seed)
    return {"edge": _unique(rng.integers(0, 70_000, size=(1_000_000, 2)))}


def _closure(facts, note: str = "") -> Workload:
    return Workload(facts, CLOSURE, "path", 2, SQL_CLOSURE, True, note, {"edge": 2})


WORKLOADS: dict[str, Workload] = {
    "chain1k": _closure(chain(1_000)),
    "chain5k": _closure(chain(5_000)),
    "chain10k": _closure(chain(10_000)),
    "rand10k": _closure(random_graph(10_000, 20_000, 1), "10,000 nodes, 20,000 random edges"),
    "dense1k": _closure(random_graph(1_000, 10_000, 2), "1,000 nodes, 10,000 random edges"),
    "sg2k": Workload(tree(2_000, 3), SAME_GENERATION, "sg", 2, SQL_SG, True, "", {"parent": 2}),
    "sg20k": Workload(tree(20_000, 4), SAME_GENERATION, "sg", 2, SQL_SG, True, "", {"parent": 2}),
    "andersen": Workload(
        lambda: andersen(5),
        ANDERSEN,
        "pt",
        2,
        "andersen",
        True,
        "Andersen points-to, 200 modules",
        {"new": 2, "assign": 2, "load": 2, "store": 2},
    ),
    "unreachable": Workload(
        lambda: unreachable(6),
        UNREACHABLE,
        "unreach",
        1,
        SQL_UNREACHABLE,
        True,
        "30,000 nodes, 50,000 edges, negation",
        {"node": 1, "root": 1, "edge": 2},
    ),
    "join3": Workload(
        lambda: join3(7), JOIN3, "q", 3, SQL_JOIN3, False, "", {"r": 2, "s": 2, "t": 2}
    ),
    "triangles": Workload(
        lambda: triangles(8), TRIANGLES, "tri", 3, SQL_TRIANGLES, False, "", {"e": 2}
    ),
    "load1m": Workload(
        lambda: load1m(9), POINT, "q", 1, SQL_POINT, False, "facts read from text", {"edge": 2}
    ),
    "nonlinear500": Workload(chain(500), NONLINEAR, "tc", 2, "nonlinear", True, "", {"edge": 2}),
    "nonlinear1k": Workload(chain(1_000), NONLINEAR, "tc", 2, "nonlinear", True, "", {"edge": 2}),
}
