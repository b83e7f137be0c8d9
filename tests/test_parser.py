"""The reader: grammar, dialects, fast path, errors."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from foilkit import FactBase, ParseError
from foilkit.errors import FileError
from foilkit.facts.factfiles import read_facts
from foilkit.language.parser import parse_atom, parse_clause, parse_program, parse_term
from foilkit.language.terms import (
    Atom,
    Clause,
    Compound,
    Const,
    Directive,
    ListTerm,
    Literal,
    Program,
    Var,
)

X, Y, Z = Var("X"), Var("Y"), Var("Z")
a, b = Const("a"), Const("b")


def lark_only(text: str, **kw) -> Program:
    """Parse with the fast paths switched off: every block and rule goes to the grammar."""
    from foilkit.language import parser

    saved = parser.plain_clause
    parser.plain_clause = lambda text: None
    try:
        reader = parser._Reader(text, None, kw.get("dialect", "prolog"))
        return Program(tuple(obj for _, obj in reader.items(lambda block, uniform: False)))
    finally:
        parser.plain_clause = saved


# ----------------------------------------------------------------- syntax ----


def test_fact_rule_and_negation():
    prog = parse_program("p(a,b).\nq(X) :- p(X,Y), \\+ r(Y), not s(X).\n")
    assert prog.items == (
        Clause(Atom("p", (a, b))),
        Clause(
            Atom("q", (X,)),
            (
                Literal(Atom("p", (X, Y))),
                Literal(Atom("r", (Y,)), negated=True),
                Literal(Atom("s", (X,)), negated=True),
            ),
        ),
    )


@pytest.mark.parametrize("op", ["=", "\\=", "<", "=<", ">", ">="])
def test_comparisons(op):
    clause = parse_clause(f"p(X,Y) :- q(X,Y), X {op} Y.")
    assert clause.body[1] == Literal(Atom(op, (X, Y)))


def test_negated_comparison_in_parentheses():
    clause = parse_clause("p(X,Y) :- q(X,Y), \\+ (X = Y), not(r(X)), \\+ (s(Y)).")
    assert clause.body[1:] == (
        Literal(Atom("=", (X, Y)), negated=True),
        Literal(Atom("r", (X,)), negated=True),
        Literal(Atom("s", (Y,)), negated=True),
    )


def test_parenthesised_comparison_as_positive_goal():
    assert parse_clause("p(X) :- q(X), (X > 1).").body[1] == Literal(Atom(">", (X, Const(1))))


@pytest.mark.parametrize(
    ("text", "value"),
    [
        ("0", 0),
        ("42", 42),
        ("-7", -7),
        ("123456789012345678901234567890", 123456789012345678901234567890),
        ("1.5", 1.5),
        ("-1.5e-20", -1.5e-20),
        ("2.0E5", 2.0e5),
        ("1e10", 1e10),
        ("3.0e+2", 300.0),
    ],
)
def test_numbers(text, value):
    term = parse_term(text)
    assert term == Const(value) and type(term.value) is type(value)


@pytest.mark.parametrize(
    ("text", "value"),
    [
        ("'hello world'", "hello world"),
        ("'it\\'s'", "it's"),
        ("'it''s'", "it's"),
        ("'back\\\\slash'", "back\\slash"),
        ("'a\\nb\\tc\\rd'", "a\nb\tc\rd"),
        (r"'\x41\\\x42'", "A\\x42"),
        ("'\\101\\'", "A"),
        ("''", ""),
        ("'Upper'", "Upper"),
        ('"a string"', "a string"),
        ("lower_Case9", "lower_Case9"),
    ],
)
def test_atoms_and_strings(text, value):
    assert parse_term(text) == Const(value)


def test_variables_and_anonymous():
    assert parse_atom("p(X, _, _Y, Abc1)") == Atom("p", (X, Var("_"), Var("_Y"), Var("Abc1")))


def test_compounds_tuples_lists():
    assert parse_term("f(a,B)") == Compound("f", (a, Var("B")))
    assert parse_term("(train,car)") == Compound("", (Const("train"), Const("car")))
    assert parse_term("(train,)") == Compound("", (Const("train"),))
    assert parse_term("(a)") == a
    assert parse_term("[a,b]") == ListTerm((a, b))
    assert parse_term("[H|T]") == ListTerm((Var("H"),), Var("T"))
    assert parse_term("[]") == ListTerm(())
    assert parse_term("'g h'(f(x),[1|[]])") == Compound(
        "g h", (Compound("f", (Const("x"),)), ListTerm((Const(1),), ListTerm(())))
    )


def test_bias_file_tuples():
    prog = parse_program("type(f,(train,)).\ndirection(has_car,(in,out)).\n")
    assert prog.facts[0].head.args[1] == Compound("", (Const("train"),))
    assert prog.facts[1].head.args[1] == Compound("", (Const("in"), Const("out")))


def test_arithmetic_is_left_associative_with_precedence():
    plus = parse_term("1-2-3*X")
    assert plus == Compound(
        "-", (Compound("-", (Const(1), Const(2))), Compound("*", (Const(3), X)))
    )
    assert parse_term("X-1") == Compound("-", (X, Const(1)))
    assert parse_term("f(-1)") == Compound("f", (Const(-1),))


def test_zero_arity_atoms_and_comments():
    prog = parse_program(
        "% a comment\nrains. /* block\ncomment */ wet :- rains, % trailing\n  cold.\n"
    )
    assert prog.items == (
        Clause(Atom("rains")),
        Clause(Atom("wet"), (Literal(Atom("rains")), Literal(Atom("cold")))),
    )


def test_not_is_an_atom_in_arguments():
    assert parse_atom("p(not)") == Atom("p", (Const("not"),))


def test_directives_kept():
    prog = parse_program(":- use_module(library(lists)).\n:- dynamic foo/1, bar/2.\np(a).\n")
    assert prog.directives[0] == Directive(
        (Literal(Atom("use_module", (Compound("library", (Const("lists"),)),))),)
    )
    assert prog.directives[1] == Directive((), text="dynamic foo/1, bar/2")
    assert str(prog.directives[1]) == ":- dynamic foo/1, bar/2."
    assert len(prog.facts) == 1


def test_multiline_clause_and_fact_lookalike_inside_comment():
    text = "p(a) :-\n  q(b).\n/*\nr(c).\n*/\ns(d).\nt('x. y').\n"
    assert parse_program(text) == lark_only(text)
    assert [c.head.pred for c in parse_program(text)] == ["p", "s", "t"]


def test_program_items_in_file_order():
    text = "a(1).\nb(X) :- a(X).\nc(2).\n:- d.\ne(3).\n"
    assert [str(i) for i in parse_program(text)] == [
        "a(1).",
        "b(X) :- a(X).",
        "c(2).",
        ":- d.",
        "e(3).",
    ]


# ---------------------------------------------------------------- souffle ----


def test_souffle_identifiers_are_variables():
    clause = parse_clause("path(x, y) :- edge(x, z), path(z, y)", dialect="souffle")
    assert str(clause) == "path(X,Y) :- edge(X,Z), path(Z,Y)."


def test_souffle_renames_when_capital_name_is_taken():
    clause = parse_clause('p(x, X) :- q(x, X, "s", 3).', dialect="souffle")
    assert clause.head.args == (Var("X_"), Var("X"))
    assert clause.body[0].atom.args[2:] == (Const("s"), Const(3))


def test_souffle_negation_comparisons_arithmetic():
    prog = parse_program(
        "Fib(n, x + y) :- Fib(n - 1, x), Fib(n - 2, y), (n <= 25)\n", dialect="souffle"
    )
    assert str(prog) == ("'Fib'(N,'+'(X,Y)) :- 'Fib'('-'(N,1),X), 'Fib'('-'(N,2),Y), N =< 25.\n")
    clause = parse_clause("Ok() :- !A(_), not B(x), x != 1, T(x).", dialect="souffle")
    assert str(clause) == "'Ok' :- \\+ 'A'(_), \\+ 'B'(X), X \\= 1, 'T'(X)."


def test_souffle_facts_and_optional_final_dot():
    prog = parse_program('edge("a", "b").\nedge("b", 2).\nr(1-2-3) :- seed(x)', dialect="souffle")
    assert prog.facts == (
        Clause(Atom("edge", (a, b))),
        Clause(Atom("edge", (b, Const(2)))),
    )
    assert prog.rules[0].head.args[0] == Compound(
        "-", (Compound("-", (Const(1), Const(2))), Const(3))
    )


def test_souffle_errors():
    with pytest.raises(ParseError, match="1:10: expected an atom after '!', found '.'"):
        parse_program("a(x) :- !.", dialect="souffle")
    with pytest.raises(ParseError, match="1:20: expected a term, found '.'"):
        parse_program("a(x) :- b(x), x <= .", dialect="souffle")


def test_souffle_requires_dots_between_clauses():
    with pytest.raises(ParseError, match="1:13: missing '.'"):
        parse_program("a(x) :- b(x)\nc(x) :- d(x)", dialect="souffle")


def test_unknown_dialect():
    with pytest.raises(ValueError, match="dialect"):
        parse_program("p.", dialect="asp")


# -------------------------------------------------------------- fast path ----

FACTS = """\
edge(a, b).
edge(b,'C d').   % trailing comment
edge(c, "str").

w(1, -2.5e-3, 7).
'odd pred'(x).
flag.
"""


def test_fast_path_agrees_with_grammar():
    assert parse_program(FACTS) == lark_only(FACTS)
    assert [str(c) for c in parse_program(FACTS)] == [
        "edge(a,b).",
        "edge(b,'C d').",
        "edge(c,str).",
        "w(1,-0.0025,7).",
        "'odd pred'(x).",
        "flag.",
    ]


def test_facts_go_into_fact_base():
    fb = FactBase()
    prog = parse_program(FACTS + "p(X) :- edge(X, _).\nq(f(a)).\n", facts=fb)
    assert [str(c) for c in prog] == ["p(X) :- edge(X,_).", "q(f(a))."]
    assert fb.contains_tuple("edge", ("b", "C d"))
    assert fb.contains_tuple("w", (1, -2.5e-3, 7))
    assert fb.contains_tuple("odd pred", ("x",))
    assert fb.contains_tuple("flag", ())
    assert len(fb) == 6


def test_read_facts_from_text_path_and_file(tmp_path):
    path = tmp_path / "bk.pl"
    path.write_text(":- discontiguous edge/2.\n" + FACTS)
    for source in (FACTS, path, str(path)):
        fb = read_facts(source)
        assert len(fb) == 6 and fb.contains_tuple("edge", ("a", "b"))
    with open(path) as f:
        assert len(read_facts(f)) == 6
    fb = FactBase()
    assert read_facts("edge(z, y).\n", fb) is fb


def test_read_facts_refuses_rules_with_position():
    with pytest.raises(ParseError) as info:
        read_facts("e(a).\ne(b).\np(X) :- e(X).\n", filename="bk.pl")
    assert str(info.value).startswith("bk.pl:3:1: p/1 is a rule")


def test_read_facts_refuses_non_ground():
    with pytest.raises(ParseError, match="2:1: q/1 is not a ground fact"):
        read_facts("e(a).\nq(X).\n")


def test_read_facts_missing_file(tmp_path):
    with pytest.raises(FileError, match="nope.pl: cannot read facts: No such file"):
        read_facts(str(tmp_path / "nope.pl"))


@pytest.mark.parametrize("data", [b"e(a).\n\xff\n", b"e(a).\n\0\n"])
def test_read_facts_binary_file_is_a_file_error(tmp_path, data):
    path = tmp_path / "bin.pl"
    path.write_bytes(data)
    with pytest.raises(FileError, match="bin.pl: not a text file"):
        read_facts(path)


def test_read_facts_streams_blocks_with_true_line_numbers(tmp_path, monkeypatch):
    import foilkit.language.parser as parser_module

    monkeypatch.setattr(parser_module, "BLOCK", 64)
    path = tmp_path / "big.pl"
    path.write_text("\ufeff" + "e(a,b).\n" * 40 + "e(a b).\n", encoding="utf-8")
    with pytest.raises(ParseError, match=r"big.pl:41:"):
        read_facts(path)
    good = tmp_path / "good.pl"
    good.write_text("".join(f"e(a,{i}).\n" for i in range(40)) + "e(c,d).", encoding="utf-8")
    assert read_facts(good).relation("e", 2).shape == (41, 2)


def test_fast_path_misses_fall_back_to_grammar_with_position():
    with pytest.raises(ParseError, match="^<text>:3:3: number 1e999 is out of range"):
        read_facts("e(1).\ne(2).\ne(1e999).\n")


def test_error_line_numbers_after_many_clean_lines():
    text = "e(a,b).\n" * 5000 + "e(a b).\n"
    with pytest.raises(ParseError, match="^x.pl:5001:5: expected"):
        parse_program(text, filename="x.pl")


# ----------------------------------------------------------------- errors ----


def error(text: str, **kw) -> ParseError:
    with pytest.raises(ParseError) as info:
        parse_program(text, filename="bk.pl", **kw)
    return info.value


def test_error_format_has_caret():
    err = error("p(a).\np(a b).\n")
    assert (err.filename, err.line, err.column) == ("bk.pl", 2, 5)
    assert str(err) == (
        "bk.pl:2:5: expected ')' or ',' after argument, found 'b'\n    p(a b).\n        ^"
    )
    assert err.expected == ("')'", "','")


@pytest.mark.parametrize(
    ("text", "where", "message"),
    [
        ("p(a)", "1:5", "missing '.' at the end of the clause"),
        ("p(a) :- q(b)\nr(c).", "1:13", "missing '.' at the end of the clause"),
        ("p('abc).", "1:3", "unterminated quoted atom"),
        ('p("abc).', "1:3", "unterminated string"),
        ("p(a).\n/* open\nq(b).", "2:1", "unterminated block comment"),
        ("p(1.2.3).", "1:3", "'1.2.3' is not a number"),
        ("p('\\q').", "1:4", "unknown escape sequence"),
        ("p(a) :- X.", "1:9", "a variable (X) is not a goal"),
        ("p(a) :- q, 3.", "1:12", "a number (3) is not a goal"),
        ("p(a) :- [a].", "1:9", "a list ([a]) is not a goal"),
        ("p(a) :- .", "1:9", "expected a goal, found '.'"),
        ("p(a,).", "1:5", "expected a term, found ')'"),
        ("p([a|b c]).", "1:8", "expected ']' after list tail"),
        ("X :- p.", "1:1", "expected a predicate name or ':-', found 'X'"),
        ("p(a) q(b).", "1:6", "expected '.' or ':-' after clause head"),
        ("p(a) :- q(a) r.", "1:14", "expected ',' or '.' after goal"),
        ("p(a) :- q(a) # r.", "1:14", "unexpected character '#'"),
        ("p :- \\+ .", "1:9", "expected a goal after '\\+', found '.'"),
        ("p :- not .", "1:10", "expected a goal after 'not', found '.'"),
        ("p(a :- q.", "1:5", "expected ')' or ',' after argument, found ':-'"),
        ("p :- X \\= .", "1:11", "expected a term, found '.'"),
        (":- .", "1:4", "expected a goal, found '.'"),
        ("p :- 1 < 2 < 3.", "1:12", "expected ',' or '.' after goal, found '<'"),
    ],
)
def test_error_messages(text, where, message):
    err = error(text)
    assert str(err).startswith(f"bk.pl:{where}: {message}")
    line, column = map(int, where.split(":"))
    assert (err.line, err.column) == (line, column)
    assert err.source_line == text.split("\n")[line - 1]


def test_errors_in_single_object_parsers():
    with pytest.raises(ParseError, match="expected the end of the text"):
        parse_clause("p. q.")
    with pytest.raises(ParseError, match="<text>:1:3"):
        parse_atom("p(")
    with pytest.raises(ParseError, match="unterminated block comment"):
        parse_term("f(a /* b")


def test_no_raw_lark_exception_escapes():
    from lark.exceptions import LarkError

    for text in ["p(", ")", "p :- :- q.", "'", "p(a) :- \\+", "[", "p(X) :- (X = ).", "\x00"]:
        try:
            parse_program(text)
        except ParseError:
            pass
        except LarkError as exc:  # pragma: no cover - the failure being tested
            pytest.fail(f"raw lark error for {text!r}: {exc!r}")


def test_clean_lines_never_reach_the_grammar(monkeypatch):
    from foilkit.language import parser

    def no_grammar():
        raise AssertionError("the grammar was used for clean fact lines")

    monkeypatch.setattr(parser, "build_parser", no_grammar)
    text = FACTS + "edge(x,y).\n" * 3
    assert len(parse_program(text)) == 9
    assert len(read_facts(text)) == 7
    assert len(read_facts('e("a", 1).\ne("b", -2.5).\n', dialect="souffle")) == 2


TRICKY = """\
% header
e(a,b).
e(b, c).
p(X) :-
    e(X, _),
    \\+ q(X).
/* a comment that
e(z,z).
looks like facts */
e(c,d).  e(d,e).
q(a). :- dynamic q/1.
w('x. y', "s", -1.5e-3, 2.0E5).
e(e,f).
"""


@pytest.mark.parametrize("block", [8, 20, 33, 64, 1 << 18])
def test_block_boundaries_anywhere(monkeypatch, block):
    from foilkit.language import parser

    monkeypatch.setattr(parser, "BLOCK", block)
    expected = lark_only(TRICKY)
    assert parse_program(TRICKY) == expected
    fb = FactBase()
    rest = parse_program(TRICKY, facts=fb)
    assert [str(i) for i in rest] == ["p(X) :- e(X,_), \\+ q(X).", ":- dynamic q/1."]
    assert len(fb) == len(expected.facts) == 7


@pytest.mark.parametrize(
    "text",
    [
        "e(a,b)).\n",
        "e(a,b).\ne,a(b).\n",
        "e(a(b).\ne,a,b).\n",
        "e(a).\ne(a,b,c).\n",
        "e(a-b,c).\n",
        "e(A,b).\n",
        "e(_,b).\n",
        "e(1_0,b).\n",
        "e(1.2.3,b).\n",
        "e(a,,b).\n",
        "e(a,b) .\n",
        "e(a,b).\r\ne(c,d).\r\n",
        "e(a,  b).\n",
        "e(+1,b).\n",
        "e(é,b).\n",
        "e(1,2).\ne(3,x).\n",
        "E(a,b).\n",
        "e('a',b).\ne('it''s',c).\n",
    ],
)
def test_fast_path_never_accepts_what_the_grammar_reads_differently(text):
    try:
        expected = lark_only(text)
    except ParseError as err:
        with pytest.raises(ParseError) as info:
            parse_program(text)
        assert str(info.value) == str(err)
    else:
        assert repr(parse_program(text)) == repr(expected)


def test_read_facts_stream_positions_after_many_blocks(tmp_path):
    path = tmp_path / "big.pl"
    with open(path, "w") as f:
        f.write("".join(f"e(n{i},n{i + 1}).\n" for i in range(40_000)))
        f.write("e(z,\n  y).\np(X) :- e(X,_).\n")
    with pytest.raises(ParseError) as info:
        read_facts(path)
    assert (info.value.filename, info.value.line, info.value.column) == (str(path), 40_003, 1)


def test_read_facts_stream_loads_everything(tmp_path):
    path = tmp_path / "big.pl"
    lines = [f"e(n{i},{i})." for i in range(30_000)]
    lines.insert(20_000, "% a comment in the middle")
    path.write_text("\n".join(lines))  # no final newline
    fb = read_facts(path)
    assert len(fb) == 30_000
    assert fb.contains_tuple("e", ("n29999", 29999))
    assert fb.contains_tuple("e", ("n19999", 19999))


@settings(max_examples=300, deadline=None)
@given(
    st.text(alphabet="pqXY_(),.:-\\+ '\"%/*[]|=<>!019eE\n\t", max_size=30),
    st.sampled_from(["prolog", "souffle"]),
)
def test_any_text_reads_or_raises_parse_error(text, dialect):
    try:
        parse_program(text, dialect=dialect)
    except ParseError as err:
        assert err.line is not None and err.column is not None
        assert err.source_line is not None
    try:
        read_facts(text + "\n", dialect=dialect)
    except ParseError:
        pass


def test_fast_path_keeps_int_and_float_apart():
    fb = read_facts("w(1,2).\nw(3,-4).\nw(1.0,2).\n")
    assert len(fb) == 3
    prog = parse_program("w(1).\nw(1.0).\n")
    assert [repr(c.head.args[0].value) for c in prog] == ["1", "1.0"]


def test_plain_fact_files_are_read_without_importing_lark():
    import subprocess
    import sys

    code = (
        "import sys, foilkit\n"
        "fb = foilkit.read_facts('e(a,b).\\ne(b,1).\\n')\n"
        "assert len(fb) == 2 and 'lark' not in sys.modules, sorted(sys.modules)\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_a_task_directory_with_declarations_is_read_without_importing_lark(tmp_path):
    # Popper's bk.pl files open with `:- style_check(-discontiguous).` and its bias.pl
    # files hold `type(p,(a,b)).` and `#count` constraints; reading those through the
    # grammar cost more CPU than learning the task.
    import subprocess
    import sys

    (tmp_path / "bk.pl").write_text(
        ":-style_check(-discontiguous).\n:- dynamic p/1, 'q r'/2.\ne(a,b).\ne(b,c).\n")
    (tmp_path / "exs.pl").write_text("pos(f(a)).\nneg(f(c)).\n")
    (tmp_path / "bias.pl").write_text(
        "head_pred(f,1).\nbody_pred(e,2).\ntype(f,(node,)).\ntype(e,(node,node,)).\n"
        "direction(e, ( in , out )).\n:- clause(C), #count{V : var(C,V)} != 1.\n")
    code = (
        "import sys\n"
        "from foilkit import Task\n"
        f"task = Task.from_directory({str(tmp_path)!r})\n"
        "assert task.types == {('f', 1): ('node',), ('e', 2): ('node', 'node')}, task.types\n"
        "assert 'lark' not in sys.modules\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_declaration_directives_read_without_the_grammar_as_with_it():
    program = parse_program(":-style_check(-discontiguous).\n:- dynamic p/1.\nq(b).\n")
    assert [str(item) for item in program.items] == [
        ":- style_check(-discontiguous).", ":- dynamic p/1.", "q(b)."]
    with pytest.raises(ParseError, match="1:4"):
        parse_program(":- ))) garbage (((.\nq(b).\n")


@pytest.mark.parametrize(
    ("text", "column", "message"),
    [
        ("p :- q ; r.", 8, "disjunction ';' is not supported"),
        ("p :- !, q.", 6, "the cut '!' is not supported"),
        ("p(X) :- X is 1 + 2.", 11, "'is' (arithmetic evaluation) is not supported"),
        ("p(X) :- X == a.", 11, "this comparison is not supported"),
        ("p(X) :- X \\== a.", 11, "this comparison is not supported"),
        ("p(X) :- X =:= 1.", 11, "this comparison is not supported"),
        ("p :- q -> r.", 8, "if-then-else '->' is not supported"),
        ("modeh(1, f(+train)).", 12, "prefix operators (+type, -type, #type) are not supported"),
        ("p(0'a).", 3, "character codes (0'c) are not supported"),
        ("p(0x1F).", 3, "numbers in base 16, 8 or 2 are not supported"),
    ],
)
def test_unsupported_prolog_is_named(text, column, message):
    err = error(text)
    assert (err.line, err.column) == (1, column)
    assert err.message.startswith(message)


def test_read_facts_skips_a_byte_order_mark(tmp_path):
    path = tmp_path / "bom.pl"
    path.write_text("\ufeffe(a,b).\ne(b,c).\n", encoding="utf-8")
    assert len(read_facts(path)) == 2


# ------------------------------------------------------- plain rules path ----

_LAYOUT = st.sampled_from(["", " ", "  ", "\n", "\t", " \n  "])
_VARS = st.sampled_from(["X", "Y", "Z", "_", "_G1", "Abc", "X2"])
_NAMES = st.sampled_from(["p", "edge", "q_1", "aB", "notq", "nota", "is"])
_NUMS = st.sampled_from(["0", "7", "-3", "007", "1.5", "-2.5e-3", "1E5", "12345678901234567890"])
_ARG = st.one_of(_VARS, _NAMES, _NUMS)
_OPS = st.sampled_from(["=", "\\=", "<", "=<", ">", ">="])


@st.composite
def _plain_text(draw) -> str:
    def lay() -> str:
        return draw(_LAYOUT)

    def atom() -> str:
        args = draw(st.lists(_ARG, max_size=3))
        if not args:
            return draw(_NAMES) + draw(st.sampled_from(["", "()"]))
        return draw(_NAMES) + "(" + ",".join(lay() + x + lay() for x in args) + ")"

    def literal() -> str:
        kind = draw(st.integers(0, 3))
        if kind == 0:
            return atom()
        if kind == 1:
            return "\\+" + lay() + atom()
        if kind == 2:
            return "not" + draw(st.sampled_from([" ", "\n", "  "])) + atom()
        return draw(_ARG) + lay() + draw(_OPS) + lay() + draw(_ARG)

    body = draw(st.lists(st.builds(lambda: lay() + literal() + lay()), max_size=4))
    head = lay() + atom() + lay()
    return head + (":-" + ",".join(body) if body else "") + "."


def _grammar_item(text: str):
    from foilkit.language import parser

    return parser._Reader(text, None, "prolog").parse("item")


@settings(max_examples=300, deadline=None)
@given(_plain_text())
def test_plain_rules_path_reads_what_the_grammar_reads(text):
    from foilkit.language.fastrules import plain_clause

    expected = _grammar_item(text)
    assert repr(plain_clause(text)) == repr(expected)


@settings(max_examples=300, deadline=None)
@given(_plain_text(), st.integers(0, 200), st.sampled_from(list("()[],.+-*/%'\"|;!:= aZ_0")))
def test_plain_rules_path_never_disagrees_with_the_grammar(text, at, char):
    from foilkit.language.fastrules import plain_clause

    mutated = text[:at] + char + text[at:]
    fast = plain_clause(mutated)
    if fast is None:
        return
    assert repr(fast) == repr(_grammar_item(mutated))


@pytest.mark.parametrize(
    "text",
    [
        "p(X) :- X is 1 + 2.",
        "p(X) :- q(X) % comment\n.",
        "p(X) :- q(f(X)).",
        "p(X) :- q('a').",
        "p(X) :- (X = a).",
        "p(X) :- \\+ X = a.",
        "p(X) :- not(q(X)).",
        "not(X) :- q(X).",
        "p(X) :- q(X-1).",
        ":- q(X).",
        "p(X) :- q(X)",
        "p(X) :- .",
        "P(X) :- q(X).",
    ],
)
def test_plain_rules_path_leaves_the_rest_to_the_grammar(text):
    from foilkit.language.fastrules import plain_clause

    assert plain_clause(text) is None


def test_plain_rules_are_read_without_importing_lark():
    import subprocess
    import sys

    code = (
        "import sys, foilkit\n"
        "p = foilkit.parse_program('path(X,Y) :- edge(X,Y).\\n"
        "path(X,Y) :- edge(X,Z), path(Z,Y), \\\\+ bad(Z), X \\\\= Y.\\n')\n"
        "fb = foilkit.evaluate(p)\n"
        "assert len(p) == 2 and 'lark' not in sys.modules, sorted(sys.modules)\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


@st.composite
def _plain_goal(draw) -> str:
    """A plain atom or comparison, as `foilkit datalog --query` takes one."""
    lay = st.sampled_from(["", " ", "\n"])
    if draw(st.booleans()):
        args = draw(st.lists(_ARG, max_size=3))
        name = draw(_NAMES)
        goal = name + ("(" + ",".join(draw(lay) + x + draw(lay) for x in args) + ")" if args
                       else draw(st.sampled_from(["", "()"])))
    else:
        goal = draw(_ARG) + draw(lay) + draw(_OPS) + draw(lay) + draw(_ARG)
    return draw(lay) + goal + draw(lay)


def _grammar_atom(text: str):
    from foilkit.language import parser

    return parser._Reader(text, None, "prolog").parse("atom")


@settings(max_examples=300, deadline=None)
@given(_plain_goal())
def test_plain_atom_path_reads_what_the_grammar_reads(text):
    from foilkit.language.fastrules import plain_atom

    assert repr(plain_atom(text)) == repr(_grammar_atom(text))


@settings(max_examples=300, deadline=None)
@given(_plain_goal(), st.integers(0, 40), st.sampled_from(list("()[],.+-*/%'\"|;!:= aZ_0\\")))
def test_plain_atom_path_never_disagrees_with_the_grammar(text, at, char):
    from foilkit.language.fastrules import plain_atom

    mutated = text[:at] + char + text[at:]
    fast = plain_atom(mutated)
    if fast is None:
        return
    assert repr(fast) == repr(_grammar_atom(mutated))


@pytest.mark.parametrize("text", ["\\+ p(X)", "not q(X)", "p(X).", "p(X), q(X)", "p(f(X))",
                                  "X is Y + 1", "p('a b')", "", "p(X"])
def test_plain_atom_path_leaves_the_rest_to_the_grammar(text):
    from foilkit.language.fastrules import plain_atom

    assert plain_atom(text) is None


def test_a_datalog_query_is_answered_without_importing_lark(tmp_path):
    import subprocess
    import sys

    program = tmp_path / "p.pl"
    program.write_text("edge(a,b).\nedge(b,c).\npath(X,Y) :- edge(X,Y).\n"
                       "path(X,Y) :- edge(X,Z), path(Z,Y).\n")
    code = (
        "import sys\n"
        "from foilkit.cli import main\n"
        f"sys.argv = ['foilkit', 'datalog', {str(program)!r}, '--query', 'path(a, X)']\n"
        "code = main()\n"
        "assert code == 0 and 'lark' not in sys.modules, sorted(sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)
    assert out.stdout.split() == ["path(a,b).", "path(a,c)."]


@pytest.mark.parametrize("text", [":-0", ":- 0", "p :- 1"])
def test_a_number_as_a_goal_without_a_final_dot_is_a_parse_error(text):
    with pytest.raises(ParseError, match="is not a goal"):
        parse_program(text)
