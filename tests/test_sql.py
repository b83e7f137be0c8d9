"""Theory.to_sql: every shipped example's learned theory, run as SQL in DuckDB and
in SQLite over the example's tables, proves exactly what Theory.covers proves."""

from __future__ import annotations

import sqlite3
from pathlib import Path

import pytest

from foilkit import FOIL, FactBase, Theory
from foilkit.commands.examples import shipped_examples
from foilkit.formats.tables import write_database
from foilkit.language.parser import parse_program
from foilkit.learning.sql import SQLError
from foilkit.learning.task import Task, read_tasks

duckdb = pytest.importorskip("duckdb")
pytest.importorskip("pyarrow")

TASKS = [e for e in shipped_examples() if e.kind != "datalog"]


def _stored(bk: Path) -> tuple[FactBase, list]:
    """The facts a task's bk.pl stores (its tables) and its rules."""
    facts = FactBase()
    program = parse_program(bk.read_text(), facts=facts)
    return facts, list(program.rules)


def _splits(path: Path, task: Task):
    """(stored facts, rules, full background, examples) per split of a task."""
    if path.suffix == ".d":
        examples = task.pos + (task.neg or []) + (task.test_pos or []) + (task.test_neg or [])
        yield task.background, [], task.background, examples
        return
    for split in (task, task.test):
        if split is None:
            continue
        root = path / ("train" if split is task else "test")
        if not root.is_dir():
            root = path
        stored, rules = _stored(root / "bk.pl")
        yield stored, rules, split.background, split.pos + (split.neg or [])


def _run(dialect: str, stored: FactBase, sql: str) -> set[tuple]:
    con = duckdb.connect() if dialect == "duckdb" else sqlite3.connect(":memory:")
    write_database(con, stored)
    return {tuple(row) for row in con.execute(sql).fetchall()}


@pytest.mark.parametrize("example", TASKS, ids=[e.name for e in TASKS])
@pytest.mark.parametrize("dialect", ["duckdb", "sqlite"])
def test_sql_proves_what_covers_proves(example, dialect):
    with example.path() as path:
        tasks = read_tasks(path)
        for task in tasks:
            theory = FOIL().fit(task).theory_
            assert len(theory), f"{example.name}: nothing learned for {task.target}"
            for stored, rules, background, examples in _splits(Path(path), task):
                sql = theory.to_sql(dialect, background=stored, rules=rules)
                answers = _run(dialect, stored, sql)
                candidates = list(dict.fromkeys([*examples, *answers]))
                covered = theory.covers(candidates, background)
                proved = {c for c, ok in zip(candidates, covered, strict=True) if ok}
                assert answers == proved, f"{example.name}, {task.target}:\n{theory}\n{sql}"
                assert any(ok for ok in covered)


def test_sql_shapes():
    bk = FactBase()
    bk.add_tuples("edge", [("a", "b"), ("b", "c")])
    bk.add_tuples("blocked", [("c",)])
    bk.add_tuples("w", [("a", 3), ("b", 7), ("c", 9)])
    theory = Theory.from_text(
        "reach(A,B) :- edge(A,B), \\+ blocked(A).\n"
        "reach(A,B) :- edge(A,C), reach(C,B).\n"
    )
    sql = theory.to_sql("sqlite", background=bk)
    assert "WITH RECURSIVE" in sql and "NOT EXISTS" in sql
    assert _run("sqlite", bk, sql) == {("a", "b"), ("b", "c"), ("a", "c")}
    heavy = Theory.from_text("heavy(A) :- w(A,B), B > 5, \\+ (B >= 9).")
    assert _run("duckdb", bk, heavy.to_sql(background=bk)) == {("b",)}
    # A head variable no positive literal binds ranges over its type's constants.
    free = Theory.from_text("free(A) :- \\+ blocked(A).")
    assert _run("duckdb", bk, free.to_sql(background=bk)) == {("a",), ("b",)}
    view = heavy.to_sql("duckdb", background=bk, view="heavy_view")
    con = duckdb.connect()
    write_database(con, bk)
    con.execute(view)
    assert con.execute("SELECT * FROM heavy_view").fetchall() == [("b",)]


def test_sql_background_rules_become_ctes():
    bk = FactBase()
    bk.add_tuples("parent", [("ann", "bob"), ("ann", "cat"), ("cat", "dan")])
    bk.add_tuples("female", [("cat",)])
    rules = "sibling(X,Y) :- parent(Z,X), parent(Z,Y), X \\= Y."
    theory = Theory.from_text("aunt(A,B) :- female(A), sibling(A,C), parent(C,B).")
    for dialect in ("duckdb", "sqlite"):
        sql = theory.to_sql(dialect, background=bk, rules=rules)
        assert "sibling(arg0, arg1) AS" in sql
        assert _run(dialect, bk, sql) == set()
    rules_rec = "anc(X,Y) :- parent(X,Y).\nanc(X,Y) :- parent(X,Z), anc(Z,Y)."
    theory = Theory.from_text("top(A) :- anc(A,B), female(B).")
    assert _run("sqlite", bk, theory.to_sql("sqlite", bk, rules_rec)) == {("ann",)}


@pytest.mark.parametrize(
    "text, rules, message",
    [
        ("p(A,B) :- e(A,C), p(C,D), p(D,B).", "", "calls p/2 2 times"),
        ("p(A) :- q(A).", "q(X) :- r(X).\nr(X) :- q(X).", "mutually recursive"),
        ("p(A) :- A > 3.", "", "occurs in no stored relation"),
        ("p(A) :- e(A,B), missing(B).", "", "missing/1 is neither a table"),
    ],
)
def test_sql_refuses_what_it_cannot_write(text, rules, message):
    bk = FactBase()
    bk.add_tuples("e", [(1, 2)])
    with pytest.raises(SQLError, match=message):
        Theory.from_text(text).to_sql(background=bk, rules=rules)


def test_sql_refuses_bad_dialect_and_interpretations():
    theory = Theory.from_text("p(A) :- q(A).")
    with pytest.raises(SQLError, match="unknown SQL dialect 'oracle'"):
        theory.to_sql("oracle")
    with pytest.raises(SQLError, match="interpretations"):
        Theory(theory.clauses, "p", 1, interpretations=True).to_sql()


def test_identifiers_are_quoted_where_sql_needs_it():
    bk = FactBase()
    bk.add_tuples("order", [("a", "b")])
    bk.add_tuples("Edge", [("a", "b")])
    bk.columns[("Edge", 2)] = ("from", "to x")
    theory = Theory.from_text("p(A) :- 'order'(A,B), 'Edge'(B,C).")
    sql = theory.to_sql(background=bk)
    assert '"order" AS t0' in sql and '"Edge" AS t1' in sql and 't1."from" = t0.arg1' in sql
    assert _run("duckdb", bk, sql) == set()
    assert _run("sqlite", bk, sql) == set()
