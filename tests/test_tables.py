"""foilkit.formats.tables: data frames, Arrow tables and databases in; frames and Arrow out."""

from __future__ import annotations

import sqlite3

import numpy as np
import pytest

import foilkit
import foilkit.commands.examples
from foilkit import FOIL, FactBase, Task, Theory
from foilkit.formats.tables import TableError, open_database, write_database

pa = pytest.importorskip("pyarrow")
pd = pytest.importorskip("pandas")
pl = pytest.importorskip("polars")
duckdb = pytest.importorskip("duckdb")

# The shipped kinship task, as tables.
KIN = Task.from_directory(foilkit.commands.examples.find_example("grandparent").resource / "train")
PARENT = sorted(tuple(a.value for a in atom.args) for atom in KIN.background.atoms("parent", 2))
GRAND = sorted(KIN.pos)
NOT_GRAND = sorted(KIN.neg)


def _parent_frame():
    return pd.DataFrame(PARENT, columns=["parent", "child"])


def test_from_dataframe_pandas_and_polars_agree():
    a = FactBase.from_dataframe("parent", _parent_frame())
    b = FactBase.from_dataframe("parent", pl.DataFrame(PARENT, schema=["parent", "child"],
                                                       orient="row"))
    assert sorted(map(str, a)) == sorted(map(str, b))
    assert a.columns[("parent", 2)] == ("parent", "child")
    assert a.contains_tuple("parent", PARENT[0])


def test_numbers_stay_numbers_and_strings_become_constants():
    frame = pd.DataFrame(
        {"id": [1, 2], "name": ["1", "b c"], "w": [1.5, 2.0], "ok": [True, False]}
    )
    fb = FactBase.from_dataframe("t", frame)
    assert sorted(str(a) for a in fb) == ["t(1,'1',1.5,true)", "t(2,'b c',2.0,false)"]
    assert fb.types()[("t", 4)] == ("number", "atom", "number", "atom")


def test_dictionary_dates_and_chunked_columns():
    table = pa.table(
        {
            "k": pa.chunked_array([["x", "y"], ["x"]]).dictionary_encode(),
            "d": pa.chunked_array([pa.array([0, 1], pa.date32()), pa.array([2], pa.date32())]),
        }
    )
    fb = FactBase.from_arrow("k", table)
    assert sorted(str(a) for a in fb) == [
        "k(x,'1970-01-01')", "k(x,'1970-01-03')", "k(y,'1970-01-02')"
    ]


def test_nulls_are_refused_naming_the_column_or_dropped_with_a_warning():
    frame = pd.DataFrame({"a": [1.0, None, 3.0], "b": ["x", "y", None]})
    with pytest.raises(TableError, match=r"table t: NULL values in column a, b;"):
        FactBase.from_dataframe("t", frame)
    with pytest.warns(UserWarning, match="dropped rows with NULL"):
        fb = FactBase.from_dataframe("t", frame, nulls="drop")
    assert [str(a) for a in fb] == ["t(1.0,x)"]
    with pytest.raises(TableError, match="nulls must be 'error' or 'drop'"):
        FactBase.from_dataframe("t", frame, nulls="skip")


@pytest.mark.parametrize(
    "data, message",
    [
        ([1, 2], "expected a data frame or Arrow table"),
        (pa.table({"a": pa.array([[1], [2]])}), "columns of type list<item: int64>"),
        (pa.table({"a": [1.0, float("inf")]}), "infinite values"),
        (pa.table({}), "no columns"),
    ],
)
def test_bad_tables_are_refused(data, message):
    with pytest.raises(TableError, match=message):
        FactBase.from_arrow("t", data)


def test_types_must_fit_the_columns():
    frame = _parent_frame()
    fb = FactBase.from_dataframe("parent", frame, types=["person", "person"])
    assert fb.argument_types[("parent", 2)] == ("person", "person")
    with pytest.raises(TableError, match="missing child"):
        FactBase.from_dataframe("parent", frame, types={"parent": "person"})
    with pytest.raises(TableError, match="1 names for 2 columns"):
        FactBase.from_dataframe("parent", frame, types=["person"])
    with pytest.raises(TableError, match="does not have: kid"):
        FactBase.from_dataframe("parent", frame, types={"parent": "p", "child": "p", "kid": "p"})


def test_read_database_duckdb_sqlite_and_relations(tmp_path):
    con = duckdb.connect(str(tmp_path / "kin.duckdb"))
    frame = _parent_frame()
    con.register("frame", frame)
    con.execute("CREATE TABLE parent AS SELECT * FROM frame")
    con.unregister("frame")
    con.execute("CREATE TABLE age (who VARCHAR, years INTEGER)")
    con.execute("INSERT INTO age VALUES ('ann', 71), ('bob', 45)")
    con.close()
    fb = foilkit.read_database(open_database(str(tmp_path / "kin.duckdb")))
    assert fb.predicates() == [("age", 2), ("parent", 2)]
    assert fb.contains_tuple("age", ("ann", 71))
    only = foilkit.read_database(open_database(str(tmp_path / "kin.duckdb")), tables=["age"])
    assert only.predicates() == [("age", 2)]
    with pytest.raises(TableError, match="no table kids in the database; it has age, parent"):
        foilkit.read_database(open_database(str(tmp_path / "kin.duckdb")), tables=["kids"])

    lite = sqlite3.connect(tmp_path / "kin.sqlite")
    write_database(lite, fb)
    lite.close()
    back = foilkit.read_database(open_database(str(tmp_path / "kin.sqlite")))
    assert sorted(map(str, back)) == sorted(map(str, fb))
    assert back.columns[("age", 2)] == ("who", "years")

    parquet = tmp_path / "age.parquet"
    duckdb.connect().execute(f"COPY (SELECT 'cid' AS who, 3 AS years) TO '{parquet}'")
    rel = duckdb.connect().sql(f"SELECT * FROM '{parquet}'")
    assert [str(a) for a in FactBase.from_arrow("age", rel)] == ["age(cid,3)"]


def test_read_database_refuses_other_things(tmp_path):
    with pytest.raises(TableError, match="expected a DuckDB or SQLite connection, not dict"):
        foilkit.read_database({})
    lite = sqlite3.connect(":memory:")
    lite.execute("CREATE TABLE e (a, b)")
    lite.execute("INSERT INTO e VALUES (1, NULL), (2, 'x')")
    with pytest.raises(TableError, match="table e: NULL values in column b"):
        foilkit.read_database(lite)
    with pytest.warns(UserWarning, match=r"dropped rows with NULL in column b \(1\)"):
        assert [str(a) for a in foilkit.read_database(lite, nulls="drop")] == ["e(2,x)"]
    lite.execute("CREATE TABLE blob (a)")
    lite.execute("INSERT INTO blob VALUES (x'00')")
    with pytest.raises(TableError, match="table blob: bytes values are not constants"):
        foilkit.read_database(lite, tables=["blob"])
    junk = tmp_path / "junk.db"
    junk.write_text("not a database")
    with pytest.raises(TableError, match="junk.db: not a DuckDB or SQLite database"):
        open_database(str(junk))
    with pytest.raises(TableError, match="no such database file"):
        open_database(str(tmp_path / "none.duckdb"))


def test_answers_out_as_pandas_and_arrow():
    fb = FactBase()
    fb.add_tuples("w", [("a", 1), ("b", 2)])
    fb.add_tuples("mixed", [("a",), (1,)])
    frame = fb.to_pandas("w", 2)
    assert list(frame.columns) == ["arg0", "arg1"]
    assert frame["arg1"].dtype == np.int64 and list(frame["arg0"]) == ["a", "b"]
    table = fb.to_arrow("w", 2, columns=["who", "n"])
    assert table.column_names == ["who", "n"] and table.column("n").type == pa.int64()
    assert sorted(fb.to_pandas("mixed", 1)["arg0"], key=str) == [1, "a"]
    with pytest.raises(TableError, match="mixes numbers and atoms"):
        fb.to_arrow("mixed", 1)
    derived = foilkit.evaluate("big(X) :- w(X,N), N > 1.", fb)
    assert derived.to_pandas("big", 1)["arg0"].tolist() == ["b"]
    assert fb.to_arrow("none", 2).num_rows == 0


def test_predict_returns_a_boolean_column_of_the_frame_kind():
    bk = FactBase.from_dataframe("parent", _parent_frame())
    theory = Theory.from_text("grandparent(A,B) :- parent(A,C), parent(C,B).")
    (a, b), (c, d) = GRAND[0], NOT_GRAND[0]
    frame = pd.DataFrame({"x": [a, c, "zed"], "y": [b, d, a]}, index=[7, 8, 9])
    out = theory.predict(frame, bk)
    assert out.tolist() == [True, False, False] and list(out.index) == [7, 8, 9]
    assert theory.predict(pl.from_pandas(frame), bk).to_list() == [True, False, False]
    arrow = pa.Table.from_pandas(frame, preserve_index=False)
    assert theory.predict(arrow, bk).to_pylist() == [True, False, False]
    with pytest.raises(TableError, match="1 columns \\(x\\) for 2 arguments"):
        theory.predict(frame[["x"]], bk)


def _kinship_db(path):
    con = duckdb.connect(str(path))
    con.register("p", _parent_frame())
    con.execute("CREATE TABLE parent AS SELECT * FROM p")
    con.execute("CREATE TABLE grandparent (elder VARCHAR, younger VARCHAR, label BOOLEAN)")
    rows = [(*g, True) for g in GRAND] + [(*g, False) for g in NOT_GRAND]
    con.executemany("INSERT INTO grandparent VALUES (?, ?, ?)", rows)
    con.close()
    return path


def test_task_from_tables_database_with_labels(tmp_path):
    con = open_database(str(_kinship_db(tmp_path / "kin.duckdb")))
    task = Task.from_tables(con, "grandparent", label="label")
    assert task.key == ("grandparent", 2)
    assert sorted(task.pos) == GRAND and sorted(task.neg) == NOT_GRAND
    assert task.background.predicates() == [("parent", 2)]
    theory = FOIL().fit(task).theory_
    assert theory.score(task)["accuracy"] == 1.0
    sql = theory.to_sql(background=task.background)
    assert "AS elder" in sql
    assert sorted(con.execute(sql).fetchall()) == sorted(GRAND)


def test_task_from_tables_frames_closed_world_and_types():
    target = pd.DataFrame(GRAND, columns=["a", "b"])
    task = Task.from_tables(
        {"parent": _parent_frame()}, target, predicate="grandparent",
        types={"parent": ["person", "person"], "grandparent": ["person", "person"]},
    )
    assert task.neg is None
    assert task.types == {("parent", 2): ("person", "person"),
                          ("grandparent", 2): ("person", "person")}
    theory = FOIL().fit(task).theory_
    assert len(theory) == 1 and theory.score(task)["accuracy"] == 1.0


def test_thresholds_on_numeric_columns():
    people = pd.DataFrame({"who": [f"p{i}" for i in range(10)], "h": [150.5 + 5 * i for i in
                                                                      range(10)]})
    tall = pd.DataFrame({"who": people.who, "label": [i >= 6 for i in range(10)]})
    task = Task.from_tables({"height": people}, tall, label="label", predicate="tall")
    theory = FOIL().fit(task).theory_
    assert ">" in str(theory) and theory.score(task)["accuracy"] == 1.0


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"target": "uncle"}, "no target table 'uncle' in the database; it has grandparent"),
        ({"target": "grandparent", "label": "ok"}, "no label column 'ok'"),
        ({"target": "grandparent", "label": "elder"}, "labels are booleans"),
    ],
)
def test_task_from_tables_errors(tmp_path, kwargs, message):
    con = open_database(str(_kinship_db(tmp_path / "kin.duckdb")))
    with pytest.raises(TableError, match=message):
        Task.from_tables(con, **kwargs)


def test_task_from_tables_frame_target_needs_a_predicate():
    with pytest.raises(TableError, match="needs predicate=NAME"):
        Task.from_tables({"parent": _parent_frame()}, pd.DataFrame(GRAND))
    with pytest.raises(TableError, match="no target table 'gp'; the tables are parent"):
        Task.from_tables({"parent": _parent_frame()}, "gp")


def test_sliced_arrow_columns_are_read_from_their_offset():
    table = pa.table({"n": [1, 2, 3, 4], "b": [True, False, True, False], "f": [0.5, 1.5, 2.5,
                                                                              3.5]})
    fb = FactBase.from_arrow("t", table.slice(1, 2))
    assert sorted(str(a) for a in fb) == ["t(2,false,1.5)", "t(3,true,2.5)"]
