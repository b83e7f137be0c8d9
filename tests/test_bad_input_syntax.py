"""Bad input, part 2: program and bias text. Each test feeds one bad case and checks the outcome.

Handled here:
- a directive `:- ...` is read as a clause body: a bad one is a ParseError at its line (it
  no longer swallows the clauses after it); SWI-Prolog's operator declarations
  (`:- dynamic p/1.`) are still kept;
- bias.pl: a malformed declaration is a ParseError at its line; well-formed statements
  foilkit does not use (and solver constraints in another system's syntax) are ignored
  with a warning;
- unquoted Unicode atoms (`père`) and a UTF-8 byte-order mark are read as SWI-Prolog reads
  them; a name with a non-ASCII uppercase start is an error suggesting quotes;
- terms nested 5,000 deep or `X+X+...` 5,000 long: a ParseError saying how deep is too deep;
- `X > 2` with X an atom: the standard order of terms (documented in docs/formats.md);
- a body predicate defined nowhere: a warning naming it ("unknown procedure", as SWI-Prolog
  says) from `foilkit datalog`, `learn` (rules of bk.pl) and `test` (the theory's body).
"""

import pytest

from foilkit import Const, ParseError, evaluate, parse_clause, parse_program, parse_term
from foilkit.cli import main
from foilkit.formats.bias import parse_bias
from foilkit.language.parser import MAX_DEPTH
from foilkit.language.terms import Directive


def test_a_bad_directive_is_a_parse_error_at_its_line():
    with pytest.raises(ParseError) as info:
        parse_program("p(a).\n:- ))) garbage (((\nq(b).\n", filename="prog.pl")
    assert info.value.line == 2 and str(info.value).startswith("prog.pl:2:")


def test_the_datalog_command_no_longer_drops_the_clause_after_a_bad_directive(tmp_path, capsys):
    path = tmp_path / "prog.pl"
    path.write_text(":- ))) garbage (((\nq(b).\nr(X) :- q(X).\n")
    assert main(["datalog", str(path)]) == 1
    assert f"{path}:1:" in capsys.readouterr().err


def test_directives_are_read_as_clause_bodies():
    prog = parse_program(":- initialization(main).\n:- dynamic foo/1, 'b r'/2.\np(a).\n")
    assert str(prog.directives[0]) == ":- initialization(main)."
    assert prog.directives[1] == Directive((), text="dynamic foo/1, 'b r'/2")
    with pytest.raises(ParseError, match="<text>:1:"):
        parse_program(":- dynamic foo.\n")


def test_a_bias_declaration_without_its_end_is_a_parse_error():
    text = "head_pred(grandparent,2\nbody_pred(parent,2).\n"
    with pytest.raises(ParseError) as info:
        parse_bias(text, filename="bias.pl")
    assert info.value.filename == "bias.pl" and info.value.line == 2


def test_well_formed_bias_statements_foilkit_does_not_use_are_ignored():
    bias = parse_bias(
        "head_pred(f,1).\nallow_singletons.\n:- body_literal(R,P,_,_), #count{X: q(X)} > 2.\n"
    )
    assert bias.heads == {("f", 1): 1}
    warning = bias.warning()
    assert "line 2 'allow_singletons.'" in warning and "line 3" in warning


def test_unicode_atoms_and_a_byte_order_mark():
    prog = parse_program("\ufeffparent(père, 'José').\nenfant(Y, X) :- parent(X, Y).\n")
    assert prog.clauses[0].head.args == (Const("père"), Const("José"))
    assert str(prog.clauses[0]) == "parent(père,'José')."
    got = evaluate(prog)
    assert sorted(map(str, got.atoms("enfant", 2))) == ["enfant('José',père)"]
    assert parse_clause(str(prog.clauses[1])) == prog.clauses[1]


def test_a_non_ascii_uppercase_name_asks_for_quotes():
    with pytest.raises(ParseError, match="starts with an uppercase letter: quote it"):
        parse_program("ville(Évry).\n")


@pytest.mark.parametrize(
    "text",
    [
        "p(" + "f(" * 5000 + "a" + ")" * 5000 + ").",
        "p(Y) :- q(X), Y = " + "+".join(["X"] * 5000) + ".",
        "p(" + "[" * 5000 + "]" * 5000 + ").",
    ],
    ids=["nested", "operator-chain", "lists"],
)
def test_deep_nesting_is_a_parse_error_saying_how_deep(text):
    with pytest.raises(ParseError, match=f"more than {MAX_DEPTH} levels deep") as info:
        parse_program(text, filename="deep.pl")
    assert info.value.line == 1


def test_nesting_up_to_the_limit_is_read_and_used():
    term = parse_term("f(" * (MAX_DEPTH - 1) + "a" + ")" * (MAX_DEPTH - 1))
    assert parse_term(str(term)) == term
    got = evaluate("q(1).\np(Y) :- q(X), Y = " + "+".join(["X"] * MAX_DEPTH) + ".")
    assert [str(a) for a in got.atoms("p", 1)] == [f"p({MAX_DEPTH})"]


# -- comparisons and unknown predicates -----------------------------------------------


def test_an_atom_compared_with_a_number_goes_by_the_standard_order():
    """The documented choice (docs/formats.md): numbers before atoms, never an error."""
    got = evaluate("v(a). v(3). v(1). big(X) :- v(X), X > 2. small(X) :- v(X), \\+ (X > 2).")
    assert sorted(str(a) for a in got.atoms("big", 1)) == ["big(3)", "big(a)"]
    assert [str(a) for a in got.atoms("small", 1)] == ["small(1)"]


def test_datalog_warns_of_a_body_predicate_defined_nowhere(tmp_path, capsys):
    path = tmp_path / "u.pl"
    path.write_text("e(a,b).\n:- dynamic q/1.\np(X) :- e(X,_), \\+ q(X).\nr(X) :- p(X), s(X,X).\n")
    assert main(["datalog", str(path)]) == 0
    out, err = capsys.readouterr()
    assert out == "p(a).\n"
    assert err.splitlines() == [
        f"foilkit datalog: warning: {path}:4: unknown procedure s/2: no facts or rules define "
        "it, so it is empty (called in r(X) :- p(X), s(X,X).)"
    ]


def test_learn_and_test_warn_of_a_body_predicate_defined_nowhere(tmp_path, capsys):
    task = tmp_path / "t"
    task.mkdir()
    (task / "bk.pl").write_text(
        "parent(a,b).\nparent(b,c).\ngp(X,Y) :- parent(X,Z), parnet(Z,Y).\n"
    )
    (task / "exs.pl").write_text("pos(grandparent(a,c)).\nneg(grandparent(a,b)).\n")
    assert main(["learn", str(task)]) == 0
    assert f"{task / 'bk.pl'}:3: unknown procedure parnet/2" in capsys.readouterr().err
    theory = tmp_path / "th.pl"
    theory.write_text("grandparent(A,B) :- parent(A,C), parnt(C,B).\n")
    assert main(["test", str(theory), str(task)]) == 0
    err = capsys.readouterr().err
    assert f"foilkit test: warning: {theory}: unknown procedure parnt/2" in err
    assert "parent/2" not in err.replace("parent(A,C)", "")
