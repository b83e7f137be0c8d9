"""`foilkit learn --db` and `foilkit datalog --db`: tables of a DuckDB or SQLite file."""

from __future__ import annotations

import sqlite3

import pytest

from foilkit.cli import main
from foilkit.commands.examples import find_example
from foilkit.formats.tables import write_database
from foilkit.learning.task import Task

duckdb = pytest.importorskip("duckdb")
pytest.importorskip("pyarrow")


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def _kinship(path, kind, target="grandparent"):
    task = Task.from_directory(find_example("grandparent").resource / "train")
    con = duckdb.connect(str(path)) if kind == "duckdb" else sqlite3.connect(path)
    write_database(con, task.background)
    if target == "grandparent":
        con.execute("CREATE TABLE grandparent (elder VARCHAR, younger VARCHAR, label BOOLEAN)")
        rows = [(*e, True) for e in task.pos] + [(*e, False) for e in task.neg]
        con.executemany("INSERT INTO grandparent VALUES (?, ?, ?)", rows)
    else:
        con.execute(f"CREATE TABLE {target} (elder VARCHAR, younger VARCHAR)")
        con.executemany(f"INSERT INTO {target} VALUES (?, ?)", task.pos)
    con.commit()
    con.close()
    return str(path)


@pytest.mark.parametrize("kind", ["duckdb", "sqlite"])
def test_learn_from_a_database(tmp_path, capsys, kind):
    db = _kinship(tmp_path / f"kin.{kind}", kind)
    code, out, err = run(capsys, "learn", "--db", db, "--target", "grandparent", "--label", "label")
    assert code == 0, err
    assert out.strip() == "grandparent(A,B) :- parent(A,C), parent(C,B)."
    assert "34 positive and 102 negative examples" in err
    db = _kinship(tmp_path / f"known.{kind}", kind, target="known")
    code, out, err = run(capsys, "learn", "--db", db, "--target", "known")
    assert code == 0, err
    assert out.strip() == "known(A,B) :- parent(A,C), parent(C,B)."
    assert "34 positive and" in err and "(closed world)" in err


def test_learn_db_errors(tmp_path, capsys):
    db = _kinship(tmp_path / "kin.duckdb", "duckdb")
    code, _, err = run(capsys, "learn", "--db", db)
    assert code == 1 and "--db needs --target TABLE" in err
    code, _, err = run(capsys, "learn", "--db", db, "--target", "uncle")
    assert code == 1 and "no target table 'uncle' in the database" in err
    code, _, err = run(capsys, "learn", "--db", db, "--target", "grandparent", "--label", "x")
    assert code == 1 and "no label column 'x'" in err
    code, _, err = run(capsys, "learn", "--example", "grandparent", "--label", "label")
    assert code == 1 and "--label names a column of the --db target table" in err
    code, _, err = run(capsys, "learn", "--db", str(tmp_path / "none.db"), "--target", "t")
    assert code == 1 and "none.db: no such database file" in err


def test_datalog_over_a_database(tmp_path, capsys):
    db = _kinship(tmp_path / "kin.duckdb", "duckdb")
    rules = tmp_path / "rules.pl"
    rules.write_text("gp(X,Y) :- parent(X,Z), parent(Z,Y).\n")
    code, out, err = run(capsys, "datalog", "--db", db, str(rules))
    assert code == 0, err
    task = Task.from_directory(find_example("grandparent").resource / "train")
    facts = {line for line in out.splitlines()}
    assert {f"gp({a},{b})." for a, b in task.pos} <= facts
    assert not {f"gp({a},{b})." for a, b in task.neg} & facts
