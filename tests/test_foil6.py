"""FOIL 6 `.d` reader: types, keys, negatives, test cases and malformed input."""

import pytest

from foilkit import TaskError
from foilkit.facts.factbase import FactBase
from foilkit.formats.foil6_syntax import split_unescaped
from foilkit.language.terms import Atom, Const
from foilkit.learning.foil6_writer import format_foil6, write_foil6
from foilkit.learning.task import Task, parse_foil6

LISTS = """\
X: 1, 2.
#L: [1], [2], [12], [21], *[].

member(X,L)
1,[1]
2,[12]
1,[12]
;
2,[1]
1,[]
.
*components(L,X,L) #--/-##
[1],1,[]
[2],2,[]
[12],1,[2]
[21],2,[1]
.

member
2,[2]: +
1,[21]: +
1,[2]: -
.
"""


def test_types_relations_keys_and_tests():
    (task,) = parse_foil6(LISTS, filename="lists.d")
    assert (task.target, task.arity, task.name) == ("member", 2, "lists/member")
    assert task.pos == [(1, "[1]"), (2, "[12]"), (1, "[12]")]
    assert task.neg == [(2, "[1]"), (1, "[]")]
    assert task.types == {("member", 2): ("X", "L"), ("components", 3): ("L", "X", "L")}
    # The two keys share no bound argument, so no argument is always an input.
    assert task.directions == {("components", 3): ("out", "out", "out")}
    assert task.modes == {("components", 3): [("in", "out", "out"), ("out", "in", "in")]}
    assert task.constants == {"L": ["[]"]}
    assert task.domains == {"X": [1, 2], "L": ["[1]", "[2]", "[12]", "[21]", "[]"]}
    assert task.ordered == frozenset()
    assert task.test_pos == [(2, "[2]"), (1, "[21]")]
    assert task.test_neg == [(1, "[2]")]
    bg = task.background
    assert bg.predicates() == [("components", 3)]
    assert bg.contains_tuple("components", ("[12]", 1, "[2]"))


def test_every_non_background_relation_is_a_target_seeing_the_others():
    text = """\
*P: ann, bob, cid.

father(P,P)
ann,bob
.
mother(P,P)
cid,bob
.
parent(P,P)
ann,bob
cid,bob
.
"""
    tasks = parse_foil6(text)
    assert [t.target for t in tasks] == ["father", "mother", "parent"]
    parent = tasks[2]
    assert parent.neg is None
    assert parent.background.predicates() == [("father", 2), ("mother", 2)]
    assert tasks[0].background.predicates() == [("mother", 2), ("parent", 2)]
    assert parent.ordered == frozenset({"P"})
    assert parent.test_pos is None and parent.test_neg is None


def test_continuous_types_and_numbers():
    text = """\
Obj: a, b, c.
Size: continuous.
N: *0, 1, 2.

big(Obj)
a
.
*size(Obj,Size)
a,2.5
b,1e-1
c,3
.
*count(Obj,N)
a,0
b,2
.
"""
    (task,) = parse_foil6(text)
    assert task.continuous == frozenset({"Size"})
    assert task.constants == {"N": [0]}
    bg = task.background
    values = sorted(tuple(bg.symbols.values(r)) for r in bg.relation("size", 2).tolist())
    assert values == [("a", 2.5), ("b", 0.1), ("c", 3.0)]
    assert bg.contains_tuple("count", ("b", 2))


def test_escaped_delimiters_and_missing_values():
    text = """\
T: a\\,b, c\\.d, e.

p(T,T)
a\\,b,c\\.d
e,?
.
"""
    (task,) = parse_foil6(text, filename="esc.d")
    assert task.pos == [("a,b", "c.d")]
    assert task.warnings == ["esc.d: ignored 1 tuple with a missing value '?' (line 5)"]


def test_split_unescaped_keeps_escapes():
    assert split_unescaped("a\\,b,c", ",") == ["a\\,b", "c"]


def test_relations_may_follow_types_without_blank_line():
    (task,) = parse_foil6("T: a.\np(T)\na\n.\n")
    assert task.pos == [("a",)]


def test_from_foil6_reads_a_file(tmp_path):
    path = tmp_path / "lists.d"
    path.write_text(LISTS)
    (task,) = Task.from_foil6(path)
    assert task.name == "lists/member" and len(task.pos) == 3


@pytest.mark.parametrize(
    ("text", "line", "message"),
    [
        ("T: a, b.\n\np(T,T)\na\n.\n", 4, r"p\(T,T\) needs 2 values, got 1"),
        ("T: a.\n\np(U)\na\n.\n", 3, "unknown type 'U'"),
        ("T: a.\n\np(T) #-\na\n.\n", 3, "key '#-' must have one"),
        ("T: a.\n\np(T) x\na\n.\n", 3, "key 'x'"),
        ("T: a.\n\np(T)\nb\n.\n", 4, "'b' is not a constant of type T"),
        ("T: a.\nS: continuous.\n\np(T)\na\n.\n*s(T,S)\na,big\n.\n", 8, "'big' is not a number"),
        ("T: a.\n\np(T)\na\n\n.\n", 3, "does not end with a '.' line"),
        ("T: a,\n  b\n", 1, "type declaration does not end with '.'"),
        ("T: a.\nT: b.\n", 2, r"type T declared twice \(first on line 1\)"),
        ("T a b.\n", 1, "expected a type"),
        ("T: a.\n\np(T)\na\n;\n;\n.\n", 6, "second ';'"),
        ("T: a.\n\np(T)\na\n.\np(T)\na\n.\n", 6, "relation p defined twice"),
        ("T: a.\n\np(T)\na\n.\n\nq\na: +\n.\n", 7, "'q', which is not a relation"),
        ("T: a.\n\np(T)\na\n.\n\np\na\n.\n", 8, r"a test case is `a,b: \+`"),
        ("T: a.\n\np(T)\na\n.\n\np\na: +\n\n.\n", 7, "test cases of p do not end"),
        ("T: a.\n\np(T)\na\n.\n\np\na: x\n.\n", 8, "a test case is"),
        ("T: a.\n\np(T)\n;\na\n.\n", 3, "relation p has no positive tuples"),
        (
            "T: a, b.\n\np(T)\na\nb\n;\nb\na\n.\n",
            3,
            r"2 tuples both positive and negative: p\(a\) "
            r"\(lines 4 and 8\), p\(b\) \(lines 5 and 7\)",
        ),
    ],
)
def test_malformed_input_names_file_and_line(text, line, message):
    with pytest.raises(TaskError, match=rf"^bad\.d:{line}: .*{message}"):
        parse_foil6(text, filename="bad.d")


def test_file_without_targets_is_an_error():
    with pytest.raises(TaskError, match="every relation is marked background"):
        parse_foil6("T: a.\n\n*p(T)\na\n.\n", filename="bg.d")


def test_file_without_relations_is_an_error():
    with pytest.raises(TaskError, match="no relations"):
        parse_foil6("T: a.\n", filename="types.d")


def test_missing_file_is_a_task_error(tmp_path):
    with pytest.raises(TaskError, match="absent.d: cannot read: No such file"):
        Task.from_foil6(tmp_path / "absent.d")


def test_binary_file_is_a_task_error(tmp_path):
    path = tmp_path / "bin.d"
    path.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(TaskError, match="bin.d: not a text file"):
        Task.from_foil6(path)


# -- writing ----------------------------------------------------------------------


def _facts(fb):
    return {
        (key, tuple(fb.symbols.values(row)))
        for key in fb.predicates()
        for row in fb.relation(*key).tolist()
    }


def _same_task(back, task, left_out=frozenset()):
    assert (back.target, back.arity) == (task.target, task.arity)
    assert back.pos == task.pos and back.neg == task.neg
    assert back.test_pos == task.test_pos and back.test_neg == task.test_neg
    assert _facts(back.background) == {f for f in _facts(task.background) if f[0] not in left_out}


def test_a_d_file_written_back_reads_the_same():
    (task,) = parse_foil6(LISTS, filename="lists.d")
    text = format_foil6(task)
    (back,) = parse_foil6(text, filename="again.d")
    _same_task(back, task)
    assert back.types == task.types and back.modes == task.modes
    assert back.constants == task.constants
    assert {t: set(v) for t, v in back.domains.items()} == {
        t: set(v) for t, v in task.domains.items()
    }


def test_continuous_and_ordered_types_are_written_as_declared():
    text = "*N: 2, 0, 1.\nS: continuous.\n\nbig(N,S)\n0,2.5\n;\n1,0.5\n.\n*succ(N,N)\n0,1\n.\n"
    (task,) = parse_foil6(text)
    written = format_foil6(task)
    assert "*N: 2, 0, 1." in written and "S: continuous." in written
    (back,) = parse_foil6(written)
    _same_task(back, task)
    assert back.continuous == {"S"} and back.ordered == {"N"}


def test_a_task_directory_becomes_a_d_file_with_its_bias(tmp_path):
    (tmp_path / "bk.pl").write_text(
        "parent(ann,bob).\nparent(bob,cid).\nparent(cid,dan).\nmale(bob).\n"
        "grand(X,Y) :- parent(X,Z), parent(Z,Y).\n"
    )
    (tmp_path / "exs.pl").write_text(
        "pos(gp(ann,cid)).\npos(bob_gp(bob,dan)).\nneg(gp(bob,cid)).\n".replace("bob_gp", "gp")
    )
    (tmp_path / "bias.pl").write_text(
        "head_pred(gp,2).\nbody_pred(parent,2).\nbody_pred(grand,2).\n"
        "type(gp,(person,person)).\ntype(parent,(person,person)).\n"
        "type(grand,(person,person)).\ndirection(parent,(in,out)).\n"
    )
    task = Task.from_directory(tmp_path)
    text = format_foil6(task)
    # The bias keeps male/1 out; grand/2 is written as the facts its rule derives.
    assert "male" not in text
    assert "*parent(person,person) #-" in text
    (back,) = parse_foil6(text)
    _same_task(back, task, left_out={("male", 1)})
    assert back.types[("gp", 2)] == ("person", "person")
    assert back.directions == {("parent", 2): ("in", "out")}


def test_closed_world_tasks_are_written_without_negatives():
    (task,) = parse_foil6("T: a, b.\n\np(T)\na\n.\n*q(T)\nb\n.\n")
    text = format_foil6(task)
    assert ";" not in text
    (back,) = parse_foil6(text)
    assert back.neg is None


def test_delimiters_in_constants_are_escaped():
    text = "T: a\\,b, c\\.d, e\\:f, g\\|h.\n\np(T,T)\na\\,b,c\\.d\ne\\:f,g\\|h\n;\ng\\|h,a\\,b\n.\n"
    (task,) = parse_foil6(text)
    _same_task(parse_foil6(format_foil6(task))[0], task)


@pytest.mark.parametrize("bad", ["?", " padded"])
def test_constants_foil6_cannot_hold_are_task_errors(bad):
    bk = FactBase()
    bk.add_tuples("q", [(bad,)])
    task = Task(bk, "p", 1, pos=[("a",)], neg=[(bad,)])
    with pytest.raises(TaskError, match="cannot be written to a FOIL 6 file"):
        format_foil6(task)


def test_interpretations_and_closed_continuous_targets_are_task_errors():
    red = Atom("red", (Const("b1"),))
    scenes = Task.from_interpretations("hit", 1, [([red], ["b1"], True), ([], ["b1"], False)])
    with pytest.raises(TaskError, match="interpretations"):
        format_foil6(scenes)
    (task,) = parse_foil6("S: continuous.\n\nbig(S)\n2.5\n.\n")
    with pytest.raises(TaskError, match="closed world"):
        format_foil6(task)


def test_write_foil6_writes_a_file(tmp_path):
    (task,) = parse_foil6(LISTS)
    write_foil6(task, tmp_path / "out.d")
    (back,) = Task.from_foil6(tmp_path / "out.d")
    _same_task(back, task)


def test_what_foil6_itself_accepts():
    # Comments after '|' (a line of only a comment is no line), the end of the file
    # for the last '.', text after a '.' or ';', and after a test case's label.
    text = (
        "| a comment before the types\nT: a, b, c\\|d. | the constants\n\n"
        "p(T) | a target\na\nc\\|d | with a bar\n; negatives follow\nb\n. end\n"
        "\np\nb: - (wrong)\na: +\n"
    )
    (task,) = parse_foil6(text)
    assert task.pos == [("a",), ("c|d",)] and task.neg == [("b",)]
    assert task.test_pos == [("a",)] and task.test_neg == [("b",)]
    (task,) = parse_foil6("T: a, b.\n\np(T)\na\n;\nb")
    assert task.neg == [("b",)]


def test_line_numbers_count_comment_lines():
    with pytest.raises(TaskError, match=r"^bad\.d:5: 'x' is not a constant"):
        parse_foil6("T: a.\n| note\n\np(T)\nx\n.\n", filename="bad.d")


def test_crx_without_its_last_line_reads(tmp_path):
    from tests.shared_data import DATA, require

    text = require(DATA / "foil6" / "crx.d").read_text()
    assert text.endswith("\n.\n")
    (whole,) = parse_foil6(text)
    (cut,) = parse_foil6(text[: -len(".\n")])
    assert cut.test_pos == whole.test_pos and cut.test_neg == whole.test_neg


def test_relations_defined_in_prolog_have_no_foil6_form(tmp_path):
    from tests.prolog_support import require_prolog

    require_prolog()
    (tmp_path / "bk.pl").write_text("head([H|_],H).\n")
    (tmp_path / "exs.pl").write_text("pos(f([1,2],1)).\nneg(f([1,2],2)).\n")
    (tmp_path / "bias.pl").write_text(
        "head_pred(f,2).\nbody_pred(head,2).\ntype(f,(list,element)).\n"
        "type(head,(list,element)).\ndirection(head,(in,out)).\n"
    )
    task = Task.from_directory(tmp_path)
    with pytest.raises(TaskError, match="head/2 are defined in Prolog"):
        format_foil6(task)
