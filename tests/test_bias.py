"""bias.pl: declarations, ignored lines, malformed declarations, statement splitting."""

import pytest

from foilkit import TaskError
from foilkit.formats.bias import parse_bias, read_bias
from foilkit.language.statements import statements

TRAINS = """\
% bias of a trains task
head_pred(f,1).
body_pred(has_car,2).
body_pred(short,1).
type(f,(train,)).
type(has_car,(train,car)).
type(short,car).
direction(has_car,(in,out)).
max_vars(5).
max_body(4).
max_clauses(2).
enable_recursion.
:- not body_literal(0,has_car,_,_).
allow_singletons.
:- clause(C), #count{V : clause_var(C,V)} > 4.
"""


def test_declarations():
    bias = parse_bias(TRAINS, filename="trains/bias.pl")
    assert bias.heads == {("f", 1): 2}
    assert bias.body == {("has_car", 2): 3, ("short", 1): 4}
    assert bias.types == {
        "f": (("train",), 5),
        "has_car": (("train", "car"), 6),
        "short": (("car",), 7),
    }
    assert bias.directions == {"has_car": (("in", "out"), 8)}
    assert (bias.max_vars, bias.max_body, bias.max_clauses) == (5, 4, 2)
    assert bias.recursion


def test_other_lines_make_one_warning_that_names_them():
    bias = parse_bias(TRAINS, filename="trains/bias.pl")
    assert [line for line, _ in bias.ignored] == [13, 14, 15]
    warning = bias.warning()
    assert warning.startswith("trains/bias.pl: ignored what foilkit does not use: ")
    assert "line 13 ':- not body_literal(0,has_car,_,_).'" in warning
    assert "line 14 'allow_singletons.'" in warning
    # Text that is not clause syntax at all (an ASP aggregate) is skipped too.
    assert "line 15 ':- clause(C), #count{V : clause_var(C,V)} > 4.'" in warning
    assert "\n" not in warning


def test_no_warning_when_everything_is_understood():
    bias = parse_bias("head_pred(p,1).\n")
    assert bias.warning() is None and not bias.recursion


def test_long_ignored_statements_are_shortened():
    bias = parse_bias(":- " + ", ".join(f"q{i}(X)" for i in range(30)) + ".\n")
    assert "..." in bias.warning() and len(bias.warning()) < 120


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("head_pred(p,x).", "bias.pl:1: head_pred takes a predicate name and an arity"),
        ("body_pred(1,2).", "bias.pl:1: body_pred takes a predicate name and an arity"),
        ("\nbody_pred(p,-1).", "bias.pl:2: body_pred takes"),
        ("type(p,[a,b]).", "bias.pl:1: type takes a predicate name and a tuple"),
        ("direction(p,(in,sideways)).", "bias.pl:1: directions are in or out, not sideways"),
        ("max_body(0).", "bias.pl:1: max_body takes a positive integer"),
        ("max_vars(two).", "bias.pl:1: max_vars takes a positive integer"),
        ("type(p,(a,)).\ntype(p,(b,)).", r"bias.pl:2: second type for p, unlike line 1"),
    ],
)
def test_malformed_declarations(text, message):
    with pytest.raises(TaskError, match=message):
        parse_bias(text)


def test_repeated_identical_declarations_are_fine():
    bias = parse_bias("type(p,(a,)).\ntype(p,(a,)).\nhead_pred(p,1).\nhead_pred(p,1).\n")
    assert bias.types == {"p": (("a",), 2)} and bias.heads == {("p", 1): 3}


def test_statements_respect_quotes_numbers_and_comments():
    text = "a('x. y').\n% c. d.\nb(0.5). /* e.\nf. */ c(\"q. r\").\nd"
    assert list(statements(text)) == [
        (1, "a('x. y')."),
        (3, "b(0.5)."),
        (4, 'c("q. r").'),
        (5, "d"),
    ]


def test_read_bias_names_the_file(tmp_path):
    path = tmp_path / "bias.pl"
    path.write_text("head_pred(p,1).\nfoo.\n")
    bias = read_bias(path)
    assert bias.filename == str(path)
    assert bias.warning() == f"{path}: ignored what foilkit does not use: line 2 'foo.'"


def test_unreadable_bias_is_a_task_error(tmp_path):
    with pytest.raises(TaskError, match="cannot read"):
        read_bias(tmp_path / "bias.pl")


def test_popper_solver_rules_and_trailing_commas_are_read():
    # Popper's bias files are clingo programs: rules in its syntax are the solver's,
    # and a tuple may end with a comma.
    bias = parse_bias(
        "type(p,(ex,agent,)).\n"
        "bad_body(in, Vars):-\n    vars(_, Vars),\n    Vars = (V0,_,_),\n    V0 != 0.\n"
        "head_pred(f,1).\n"
    )
    assert bias.types == {"p": (("ex", "agent"), 1)}
    assert bias.heads == {("f", 1): 6}
    assert "line 2 'bad_body(in, Vars):-" in bias.warning()
