"""`foilkit datalog`, run in-process through the CLI dispatcher."""

import json

import pytest

from foilkit.cli import main

FAMILY = "foilkit/examples/datalog/family.pl"


def run(capsys, *argv):
    code = main(["datalog", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_readme_example_prints_derived_facts_sorted(capsys):
    code, out, err = run(capsys, FAMILY)
    lines = out.splitlines()
    assert code == 0 and err == ""
    assert lines[0] == "ancestor(ann,beth)."
    assert "childless(dora)." in lines and "sibling(bob,beth)." in lines
    assert not any(line.startswith("parent(") for line in lines)
    names = [line.split("(")[0] for line in lines]
    assert names == sorted(names)
    ancestors = [line for line in lines if line.startswith("ancestor(")]
    assert ancestors == sorted(ancestors)


def test_all_includes_stored_facts(capsys):
    _, out, _ = run(capsys, FAMILY, "--all")
    assert "parent(ann,bob)." in out.splitlines()


def test_query_filters_by_constants_and_repeated_variables(capsys, tmp_path):
    code, out, _ = run(capsys, FAMILY, "--query", "ancestor(bob,X)")
    assert code == 0 and out.splitlines() == ["ancestor(bob,cid).", "ancestor(bob,eve)."]
    prog = tmp_path / "loops.pl"
    prog.write_text("e(1,1). e(1,2). e(10,10). e(2,a).\nf(X,Y) :- e(X,Y).\n")
    _, out, _ = run(capsys, str(prog), "-q", "f(X,X)")
    assert out.splitlines() == ["f(1,1).", "f(10,10)."]


def test_numbers_sort_by_value_before_atoms(capsys, tmp_path):
    prog = tmp_path / "n.pl"
    prog.write_text("v(10). v(9). v(b). v(a). v(-1.5).\nw(X) :- v(X).\n")
    _, out, _ = run(capsys, str(prog))
    assert out.splitlines() == ["w(-1.5).", "w(9).", "w(10).", "w(a).", "w(b)."]


def test_json_output(capsys):
    code, out, _ = run(capsys, FAMILY, "--json", "-q", "childless(X)")
    assert code == 0 and json.loads(out) == {"childless/1": [["dora"], ["eve"]]}
    _, out, _ = run(capsys, FAMILY, "--json")
    data = json.loads(out)
    assert set(data) == {"ancestor/2", "sibling/2", "person/1", "has_child/1", "childless/1"}


def test_query_of_an_unknown_predicate_says_so(capsys):
    code, out, err = run(capsys, FAMILY, "-q", "cousin(X,Y)")
    assert code == 0 and out == "" and "no predicate cousin/2" in err


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("p(X :- q(X).\n", r"bad.pl:1:5: expected ')' or ','"),
        ("q(a).\n\np(X) :-\n    q(Y).\n", "bad.pl:3: head variable X"),
        ("q(a).\nr(X) :- q(X), \\+ s(X).\ns(X) :- r(X).\n", "bad.pl:2: negation through recursion"),
        ("q(a).\np(X) :- q(X), X < Y.\n", "bad.pl:2: comparison on unbound variable Y"),
        (
            "% a 'quoted' comment. with dots.\nq('a.b').\n/* p(X) :- q(Y). */\n\n  p(X) :- q(Y).\n",
            "bad.pl:5: head variable X",
        ),
    ],
)
def test_bad_files_give_short_messages_and_exit_1(capsys, tmp_path, text, expected):
    bad = tmp_path / "bad.pl"
    bad.write_text(text)
    code, out, err = run(capsys, str(bad))
    assert code == 1 and out == ""
    assert expected.replace(r"\(", "(") in err.replace(str(tmp_path) + "/", "")
    assert len(err.strip().splitlines()) <= 2 and "Traceback" not in err


def test_bad_query_and_missing_file(capsys, tmp_path):
    code, _, err = run(capsys, FAMILY, "-q", "X < 3")
    assert code == 1 and "needs an atom" in err
    code, _, err = run(capsys, FAMILY, "-q", "p(")
    assert code == 1 and err.startswith("foilkit datalog: --query:1:")
    code, _, err = run(capsys, str(tmp_path / "missing.pl"))
    assert code == 1 and "No such file" in err


def test_souffle_dialect_option(capsys, tmp_path):
    prog = tmp_path / "s.dl"
    prog.write_text('e("a","b").\ne("b","c").\np(x, y) :- e(x, y).\np(x, z) :- e(x, y), p(y, z).\n')
    code, out, _ = run(capsys, str(prog), "--dialect", "souffle")
    assert code == 0 and out.splitlines() == ["p(a,b).", "p(a,c).", "p(b,c)."]


def test_zero_arity_and_quoted_constants_print_as_prolog(capsys, tmp_path):
    prog = tmp_path / "q.pl"
    prog.write_text("p('Hello world'). p(1.5).\nok :- p(1.5).\nq(X) :- p(X).\n")
    _, out, _ = run(capsys, str(prog))
    assert out.splitlines() == ["ok.", "q(1.5).", "q('Hello world')."]


def test_count_prints_only_the_numbers(capsys):
    code, out, _ = run(capsys, FAMILY, "--count")
    lines = dict(line.split(" ") for line in out.splitlines())
    assert code == 0 and lines["ancestor/2"] == "9" and lines["childless/1"] == "2"
    _, out, _ = run(capsys, FAMILY, "--count", "-q", "ancestor(bob,X)")
    assert out == "2\n"


def test_tsv_and_csv_print_the_arguments(capsys, tmp_path):
    prog = tmp_path / "q.pl"
    prog.write_text("e(1,'a b'). e(2,'x,\"y\"'). e(3,'t\\tu'). e(4, 2.5).\nf(X,Y) :- e(X,Y).\n")
    _, out, _ = run(capsys, str(prog), "--format", "tsv")
    assert out.splitlines() == ["1\ta b", '2\tx,"y"', "3\tt\\tu", "4\t2.5"]
    _, out, _ = run(capsys, str(prog), "--format", "csv")
    assert out.splitlines() == ["1,a b", '2,"x,""y"""', "3,t\tu", "4,2.5"]
    _, out, _ = run(capsys, str(prog))
    assert out.splitlines() == ["f(1,'a b').", "f(2,'x,\"y\"').", "f(3,'t\\tu').", "f(4,2.5)."]


def test_unsorted_prints_the_same_facts(capsys, tmp_path):
    prog = tmp_path / "c.pl"
    edges = "".join(f"e({i},{(i * 7) % 50}).\n" for i in range(50))
    prog.write_text(edges + "p(X,Y) :- e(X,Y).\np(X,Y) :- e(X,Z), p(Z,Y).\nz.\nw :- z.\n")
    _, sorted_out, _ = run(capsys, str(prog))
    _, unsorted, _ = run(capsys, str(prog), "--unsorted")
    assert sorted(unsorted.splitlines()) == sorted(sorted_out.splitlines())
    assert "w." in sorted_out.splitlines()
    lines = sorted_out.splitlines()
    ranked = [tuple(map(int, line[2:-2].split(","))) for line in lines if line.startswith("p(")]
    assert ranked == sorted(ranked) and len(ranked) == len(set(ranked)) > 50


def test_big_integer_and_mixed_constants_print_back(capsys, tmp_path):
    prog = tmp_path / "b.pl"
    prog.write_text(f"v({2**70}). v(-3). v('A'). v(1.0). v(1).\nw(X) :- v(X).\n")
    _, out, _ = run(capsys, str(prog))
    lines = out.splitlines()
    # 1 and 1.0 are equal in the standard order of terms: either may come first.
    assert lines[0] == "w(-3)." and sorted(lines[1:3]) == ["w(1).", "w(1.0)."]
    assert lines[3:] == [f"w({2**70}).", "w('A')."]
