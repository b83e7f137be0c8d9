"""Facts from CSV, TSV and Soufflé .facts files (`foilkit.facts.delimited`), and
`foilkit datalog --facts`."""

import numpy as np
import pytest

import foilkit
from foilkit.cli import main
from foilkit.errors import FileError, ParseError
from foilkit.facts.delimited import _integer_rows, _Rows, read_delimited, read_facts_files


def facts_of(fb, name, arity):
    return sorted(tuple(row) for row in zip(*fb.rows(name, arity), strict=True))


def test_numbers_and_constants_read_as_the_prolog_reader_reads_them(tmp_path):
    path = tmp_path / "p.csv"
    path.write_text('a,b\n1,ann\n-2,"b,c"\n3,0.5\n')
    fb = foilkit.read_delimited(path)
    assert facts_of(fb, "p", 2) == [(-2, "b,c"), (1, "ann"), (3, 0.5)]
    text = foilkit.read_facts("p(1,ann).\np(-2,'b,c').\np(3,0.5).\n")
    assert facts_of(text, "p", 2) == facts_of(fb, "p", 2)


def test_the_integer_byte_path_and_the_csv_path_agree(tmp_path):
    rng = np.random.default_rng(3)
    rows = rng.integers(0, 10**12, size=(500, 3))
    path = tmp_path / "e.facts"
    path.write_text("".join("\t".join(map(str, r)) + "\n" for r in rows))
    fast = read_delimited(path)
    assert _integer_rows(path.read_text(), "\t", None) is not None
    general = list(_Rows("e.facts", "\t").rows(path.read_text(), None))
    assert facts_of(fast, "e", 3) == sorted(general) == sorted(map(tuple, rows.tolist()))


def test_a_file_mixing_numbers_and_names_takes_the_general_path(tmp_path):
    path = tmp_path / "e.facts"
    path.write_text("1\t2\n3\tx\n")
    assert _integer_rows(path.read_text(), "\t", None) is None
    assert facts_of(read_delimited(path), "e", 2) == [(1, 2), (3, "x")]


def test_name_delimiter_and_header_can_be_given(tmp_path):
    path = tmp_path / "data.txt"
    path.write_text("from;to\n1;2\n")
    fb = read_delimited(path, "edge", delimiter=";", header=True)
    assert facts_of(fb, "edge", 2) == [(1, 2)]
    with pytest.raises(ValueError, match="delimiter"):
        read_delimited(path, delimiter='"')


def test_a_header_alone_is_an_empty_relation_of_its_arity(tmp_path):
    path = tmp_path / "edge.csv"
    path.write_text("src,dst\n")
    fb = read_delimited(path)
    assert ("edge", 2) in fb.predicates() and fb.count("edge", 2) == 0


def test_an_empty_file_needs_its_arity(tmp_path):
    path = tmp_path / "edge.facts"
    path.write_text("")
    with pytest.raises(ParseError, match=r"no rows of edge.*arity="):
        read_delimited(path)
    assert read_delimited(path, arity=2).count("edge", 2) == 0


@pytest.mark.parametrize(
    ("text", "line", "message"),
    [
        ("1\t2\n3\n", 2, "1 field where the relation has 2 fields"),
        ("1\t2\n" * 4 + "a\tb\tc\n", 5, "3 fields where the relation has 2 fields"),
        ("1\t\t2\n", 1, "an empty field"),
        ('1\t"x\n', 1, "unexpected end of data"),
    ],
)
def test_bad_rows_name_the_file_and_line(tmp_path, text, line, message):
    path = tmp_path / "edge.facts"
    path.write_text(text)
    with pytest.raises(ParseError, match=message) as err:
        read_delimited(path)
    assert err.value.line == line and err.value.filename == str(path)


def test_a_row_of_another_arity_than_declared_is_refused(tmp_path):
    path = tmp_path / "edge.facts"
    path.write_text("1\t2\n")
    with pytest.raises(ParseError, match="2 fields where the relation has 3"):
        read_delimited(path, arity=3)


def test_a_quoted_field_may_span_two_blocks():
    rows = _Rows("q.csv", ",")
    first = list(rows.rows('1,"a\n', None))
    assert first == [] and rows.pending
    assert list(rows.rows('b"\n2,c\n', None)) == [(1, "a\nb"), (2, "c")]


def test_a_file_that_is_not_text_is_a_file_error(tmp_path):
    path = tmp_path / "edge.facts"
    path.write_bytes(b"\xff\xfe1\t2\n")
    with pytest.raises(FileError, match="not a text file"):
        read_delimited(path)


def test_a_folder_reads_every_facts_file_and_refuses_two_of_one_predicate(tmp_path):
    (tmp_path / "edge.facts").write_text("1\t2\n")
    (tmp_path / "node.csv").write_text("id\n1\n2\n")
    (tmp_path / "notes.txt").write_text("not facts")
    fb = foilkit.read_facts_files([tmp_path])
    assert fb.predicates() == [("edge", 2), ("node", 1)]
    (tmp_path / "edge.csv").write_text("a,b\n3,4\n")
    with pytest.raises(FileError, match="both hold facts of edge"):
        read_facts_files([tmp_path])
    with pytest.raises(FileError, match="no such facts file"):
        read_facts_files([tmp_path / "missing"])


def test_the_cli_reads_facts_files_beside_the_rules(tmp_path, capsys):
    (tmp_path / "edge.facts").write_text("1\t2\n2\t3\n")
    rules = tmp_path / "rules.pl"
    rules.write_text("path(X,Y) :- edge(X,Y).\npath(X,Z) :- edge(X,Y), path(Y,Z).\n")
    assert main(["datalog", str(rules), "--facts", str(tmp_path / "edge.facts")]) == 0
    assert capsys.readouterr().out.splitlines() == ["path(1,2).", "path(1,3).", "path(2,3)."]
    assert main(["datalog", str(rules), "-F", str(tmp_path), "--count"]) == 0
    assert capsys.readouterr().out.splitlines() == ["path/2 3"]


def test_the_cli_reports_a_bad_facts_file_in_one_line(tmp_path, capsys):
    (tmp_path / "edge.facts").write_text("1\t2\n3\n")
    rules = tmp_path / "rules.pl"
    rules.write_text("path(X,Y) :- edge(X,Y).\n")
    assert main(["datalog", str(rules), "--facts", str(tmp_path / "edge.facts")]) == 1
    err = capsys.readouterr().err
    assert err.strip() == (f"foilkit datalog: {tmp_path / 'edge.facts'}:2: 1 field where the "
                           "relation has 2 fields")
