"""`foilkit learn`, `foilkit test` and `foilkit examples`, and the shipped examples."""

import json
import re
from importlib.resources import files

import pytest
from examples_generator import example_files

from foilkit import parse_program
from foilkit.cli import main
from foilkit.commands.examples import find_example, shipped_examples
from tests.shared_data import DATA, require


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_shipped_examples_are_what_the_generator_writes():
    root = files("foilkit") / "examples"
    for rel, text in example_files().items():
        assert (root / rel).read_text(encoding="utf-8") == text, rel


def test_examples_lists_one_line_each(capsys):
    code, out, _ = run(capsys, "examples")
    assert code == 0
    lines = out.splitlines()
    names = [line.split()[0] for line in lines]
    assert names == sorted(names)
    assert {
        "grandparent",
        "ancestor",
        "aunt",
        "trains",
        "path",
        "numbers",
        "weather",
        "family",
    } <= set(names)
    kinds = {line.split()[0]: line.split()[1] for line in lines}
    assert kinds["grandparent"] == "task" and kinds["numbers"] == "foil6"
    assert kinds["family"] == "datalog"
    assert all(len(line.split()) > 2 for line in lines), "every example has a description"


def test_examples_name_prints_its_path(capsys):
    code, out, _ = run(capsys, "examples", "numbers")
    assert code == 0 and out.strip().endswith("numbers.d")
    assert find_example("grandparent").kind == "task"
    assert len({e.name for e in shipped_examples()}) == len(shipped_examples())


def test_learn_shipped_example_prints_prolog_then_a_summary(capsys):
    code, out, err = run(capsys, "learn", "--example", "grandparent")
    assert code == 0
    program = parse_program(out)
    assert [str(c) for c in program.clauses] == ["grandparent(A,B) :- parent(A,C), parent(C,B)."]
    (summary,) = err.splitlines()
    assert summary.startswith("grandparent: grandparent/2, 34 positive and 102 negative examples")
    assert "training accuracy 1.000, test accuracy 1.000" in summary
    assert summary.endswith(" s")


@pytest.mark.parametrize("name", ["ancestor", "path"])
def test_recursive_examples_learn_recursive_clauses(capsys, name):
    code, out, err = run(capsys, "learn", "--example", name, "--quiet")
    assert code == 0 and err == ""
    clauses = parse_program(out).clauses
    assert any(lit.atom.pred == name for c in clauses for lit in c.body)


def test_learn_json(capsys):
    code, out, err = run(capsys, "learn", "--example", "trains", "--json", "--seed", "3")
    assert code == 0
    result = json.loads(out)
    assert set(result) == {"task", "target", "theory", "train", "test", "seconds",
                           "timed_out"}
    assert result["target"] == "eastbound/1"
    assert parse_program(result["theory"]).clauses
    assert result["train"]["accuracy"] == 1.0 and result["test"]["accuracy"] == 1.0
    assert set(result["train"]) == {"accuracy", "precision", "recall", "tp", "fp", "tn", "fn"}
    # The bias's solver constraint is skipped with one warning.
    warnings = [line for line in err.splitlines() if line.startswith("warning:")]
    assert len(warnings) == 1 and "body_literal" in warnings[0]


def test_learn_search_option(capsys):
    # zendo2: the greedy clause search stops at 0.870 under the encoding's stopping, and
    # the default mdl="auto" then takes its fit without it, 30 clauses; the default search
    # also searches a beam where the greedy clause still covers negatives, and fits every
    # example with 2.
    zendo2 = str(require(DATA / "popper" / "zendo2"))
    clauses = {}
    for search in ("greedy", "auto"):
        code, out, _ = run(capsys, "learn", zendo2, "--json", "--quiet", "--search", search)
        assert code == 0
        result = json.loads(out)
        assert result["train"]["accuracy"] == 1.0
        clauses[search] = len(parse_program(result["theory"]).clauses)
    assert clauses["auto"] == 2 < 8 < clauses["greedy"]
    with pytest.raises(SystemExit):
        run(capsys, "learn", zendo2, "--search", "complete")
    assert "invalid choice: 'complete'" in capsys.readouterr().err


def test_learn_foil6_learns_every_target_in_turn(capsys):
    with find_example("numbers").path() as path:
        code, out, err = run(capsys, "learn", str(path), "--json", "--time-limit", "30")
    assert code == 0
    result = json.loads(out)
    assert [t["target"] for t in result["targets"]] == ["even/1", "less/2"]
    assert all("test" in t for t in result["targets"])
    assert result["seconds"] >= 0
    parse_program(result["theory"])


def test_learn_says_when_the_time_limit_cut_it_short(capsys):
    with find_example("ancestor").path() as path:
        code, out, err = run(capsys, "learn", str(path), "--time-limit", "0")
        assert code == 0
        assert err.strip().endswith("(stopped at the time limit)")
        code, out, err = run(capsys, "learn", str(path), "--json", "--time-limit", "0")
        assert json.loads(out)["timed_out"] is True
        code, out, err = run(capsys, "learn", str(path), "--json")
        assert json.loads(out)["timed_out"] is False


def test_learn_verbose_reports_each_step_on_stderr(capsys):
    code, out, err = run(capsys, "learn", "--example", "grandparent", "-vv")
    assert code == 0
    assert out == "grandparent(A,B) :- parent(A,C), parent(C,B).\n"
    steps = [line for line in err.splitlines() if line.startswith("foil: ")]
    assert steps[0].startswith("foil: grandparent/2: ")
    assert "foil: clause 1 from " in steps[1]
    assert any("(gain " in line for line in steps)
    assert any(line.startswith("foil: clause 1 accepted: grandparent(A,B) :- ") for line in steps)
    code, out, quieter = run(capsys, "learn", "--example", "grandparent", "-v")
    assert not any("(gain " in line for line in quieter.splitlines())
    assert any("accepted" in line for line in quieter.splitlines())


def test_learn_target_picks_one_relation(capsys):
    with find_example("numbers").path() as path:
        code, out, err = run(capsys, "learn", str(path), "--target", "less/2")
    assert code == 0
    assert {c.head.pred for c in parse_program(out).clauses} == {"less"}
    assert len(err.splitlines()) == 1 and "test accuracy" in err


def test_saved_theory_scores_with_foilkit_test(capsys, tmp_path):
    theory = tmp_path / "theory.pl"
    code, _, _ = run(capsys, "learn", "--example", "grandparent", "--save", str(theory), "--quiet")
    assert code == 0 and theory.exists()
    with find_example("grandparent").path() as path:
        code, out, _ = run(capsys, "test", str(theory), str(path))
        assert code == 0
        assert out.startswith("grandparent/2: accuracy 1.000, precision 1.000, recall 1.000")
        code, out, _ = run(capsys, "test", str(theory), str(path / "train"), "--json")
    assert json.loads(out)["tp"] == 34


def test_foilkit_test_on_a_foil6_file_uses_its_test_cases(capsys, tmp_path):
    theory = tmp_path / "less.pl"
    theory.write_text("less(A,B) :- succ(A,B).\nless(A,B) :- succ(A,C), less(C,B).\n")
    with find_example("numbers").path() as path:
        code, out, _ = run(capsys, "test", str(theory), str(path), "--json")
    assert code == 0
    assert json.loads(out) == {
        "accuracy": 1.0,
        "precision": 1.0,
        "recall": 1.0,
        "tp": 2,
        "fp": 0,
        "tn": 2,
        "fn": 0,
    }


def write(root, **contents):
    root.mkdir(parents=True, exist_ok=True)
    for name, text in contents.items():
        (root / name.replace("_", ".")).write_text(text)
    return str(root)


BK = "parent(ann,bob).\nparent(bob,cid).\n"


@pytest.mark.parametrize(
    ("contents", "argv", "message"),
    [
        ({"bk_pl": BK, "exs_pl": "neg(g(ann,bob)).\n"}, (), "no positive examples of g/2"),
        (
            {"bk_pl": BK, "exs_pl": "pos(g(ann,cid)).\nneg(g(ann,cid)).\n"},
            (),
            r"1 example both positive and negative: g\(ann,cid\) \(lines 1 and 2\)",
        ),
        (
            {"bk_pl": BK, "exs_pl": "pos(g(ann,cid)).\n"},
            ("--target", "h/2"),
            "target h/2 is neither",
        ),
        (
            {"bk_pl": BK, "exs_pl": "pos(g(ann,cid)).\n", "bias_pl": "body_pred(parent,1).\n"},
            (),
            r"bias.pl:1: body_pred\(parent,1\) but .*bk.pl has parent/2",
        ),
        ({"exs_pl": "pos(g(ann,cid)).\n"}, (), "bk.pl: cannot read"),
        ({"bk_pl": BK, "exs_pl": "g(ann,cid).\n"}, (), r"exs.pl:1: expected pos\(atom\)"),
    ],
)
def test_bad_task_directories_give_one_line_errors(capsys, tmp_path, contents, argv, message):
    code, out, err = run(capsys, "learn", write(tmp_path / "t", **contents), *argv)
    assert code == 1 and out == ""
    (line,) = err.splitlines()
    assert line.startswith("foilkit learn: ")
    assert re.search(message, line), line


def test_malformed_foil6_file_gives_file_and_line(capsys, tmp_path):
    path = tmp_path / "bad.d"
    path.write_text("T: a, b.\n\np(T,T)\na\n.\n")
    code, _, err = run(capsys, "learn", str(path))
    assert code == 1
    assert err == f"foilkit learn: {path}:4: p(T,T) needs 2 values, got 1: 'a'\n"


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        ((), "give a task PATH or --example NAME"),
        (("somewhere", "--example", "grandparent"), "give a task PATH or --example NAME"),
        (("--example", "nope"), "no shipped example 'nope'; there are: ancestor, aunt"),
        (("--example", "family"), "family is a Datalog program, not a task"),
        (("/no/such/task",), "/no/such/task: no such file or directory"),
    ],
)
def test_bad_learn_arguments(capsys, argv, message):
    code, _, err = run(capsys, "learn", *argv)
    assert code == 1
    (line,) = err.splitlines()
    assert message in line


def test_save_needs_a_single_target(capsys, tmp_path):
    with find_example("numbers").path() as path:
        code, _, err = run(capsys, "learn", str(path), "--save", str(tmp_path / "t.pl"))
    assert code == 1 and "has 2 targets; --save needs one" in err


def test_foilkit_test_without_test_cases(capsys, tmp_path):
    path = tmp_path / "p.d"
    path.write_text("T: a, b.\n\np(T)\na\n.\n")
    theory = tmp_path / "p.pl"
    theory.write_text("p(A) :- A = a.\n")
    code, _, err = run(capsys, "test", str(theory), str(path))
    assert code == 1 and err == f"foilkit test: {path}: no test cases for p/1\n"


def test_aunt_example_uses_a_datalog_rule_of_its_background(capsys):
    code, out, err = run(capsys, "learn", "--example", "aunt", "--quiet")
    assert code == 0
    (clause,) = parse_program(out).clauses
    assert {lit.atom.pred for lit in clause.body} == {"female", "sibling", "parent"}


def test_learning_a_recursive_example_does_not_import_numpy_ma():
    # np.unique and np.isin import numpy.ma on first use (8-20 ms of a ~0.25 s run).
    import subprocess
    import sys

    code = (
        "import sys\n"
        "from foilkit.cli import main\n"
        "sys.argv = ['foilkit', 'learn', '--quiet', '--example', 'ancestor']\n"
        "assert main() == 0\n"
        "assert 'numpy.ma' not in sys.modules\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert "ancestor(A,B) :-" in out.stdout
