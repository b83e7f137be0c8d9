"""Task: validation, interpretations, task directories."""

from pathlib import Path

import numpy as np
import pytest

import foilkit
from foilkit import FOIL, FactBase, TaskError
from foilkit.language.terms import Atom, Const
from foilkit.learning.task import Task


def family() -> FactBase:
    fb = FactBase()
    fb.add_tuples("parent", [("ann", "bob"), ("bob", "cid"), ("bob", "dan")])
    return fb


def test_task_keeps_examples_as_value_tuples():
    task = Task(family(), "grandparent", 2, pos=[["ann", "cid"]], neg=[(Const("ann"), "bob")])
    assert task.pos == [("ann", "cid")]
    assert task.neg == [("ann", "bob")]
    assert task.key == ("grandparent", 2)
    assert task.n_examples == 2
    assert task.recursion is True and task.interpretations is False


def test_closed_world_task_has_no_negatives():
    task = Task(family(), "grandparent", 2, pos=[("ann", "cid")])
    assert task.neg is None
    assert task.n_examples == 1


def test_no_positive_examples_is_an_error():
    with pytest.raises(TaskError, match="no positive examples of grandparent/2"):
        Task(family(), "grandparent", 2, pos=[], neg=[("ann", "bob")])


def test_example_both_positive_and_negative_is_listed():
    with pytest.raises(TaskError) as err:
        Task(
            family(),
            "grandparent",
            2,
            pos=[("ann", "cid"), ("ann", "dan"), ("bob", "ann")],
            neg=[("ann", "dan"), ("bob", "ann"), ("cid", "ann")],
        )
    message = str(err.value)
    assert "2 examples both positive and negative" in message
    assert "grandparent(ann,dan)" in message and "grandparent(bob,ann)" in message
    assert "cid" not in message


def test_wrong_arity_example_is_an_error():
    with pytest.raises(TaskError, match=r"1 negative example of g without 2 arguments: g\(ann\)"):
        Task(family(), "g", 2, pos=[("ann", "cid")], neg=[("ann",)])


def test_bad_example_value_is_an_error():
    with pytest.raises(TaskError, match="str, int or float"):
        Task(family(), "g", 1, pos=[(None,)])


def test_background_must_be_a_fact_base():
    with pytest.raises(TaskError, match="background must be a FactBase"):
        Task([], "g", 1, pos=[("a",)])


def test_long_listings_are_cut():
    pos = [(f"p{i}",) for i in range(20)]
    with pytest.raises(TaskError, match="and 15 more"):
        Task(family(), "g", 1, pos=pos, neg=pos)


def test_interpretations_thread_the_example_id():
    def scene(colour):
        return [Atom(colour, (Const("b1"),)), Atom("on", (Const("b1"), Const("t")))]

    examples = [(scene("red"), ("b1",), True), (scene("blue"), ("b1",), False)]
    task = Task.from_interpretations("falls", 1, examples, name="scenes", max_body=3)
    assert task.interpretations and task.arity == 1 and task.max_body == 3
    assert task.pos == [(0, "b1")] and task.neg == [(1, "b1")]
    bg = task.background
    assert bg.predicates() == [("blue", 2), ("on", 3), ("red", 2)]
    assert bg.contains_tuple("on", (1, "b1", "t"))
    assert not bg.contains_tuple("red", (1, "b1"))


def test_interpretations_from_fact_bases_remap_symbols():
    first = FactBase()
    first.add_tuples("size", [("b1", 0.5)])
    second = FactBase()
    second.add_tuples("size", [("b2", 2), ("b1", 0.25)])
    second.declare("red", 1)
    task = Task.from_interpretations("big", 1, [(first, ["b1"], False), (second, ["b2"], True)])
    bg = task.background
    rows = bg.relation("size", 3)
    values = sorted(tuple(bg.symbols.values(r)) for r in rows.tolist())
    assert values == [(0, "b1", 0.5), (1, "b1", 0.25), (1, "b2", 2)]
    assert ("red", 2) in bg.predicates()
    assert np.isnan(bg.symbols.numeric[bg.symbols.lookup("b1")])


def test_interpretation_examples_need_visible_arity():
    with pytest.raises(TaskError, match="without 2 arguments"):
        Task.from_interpretations("p", 1, [([], ("a", "b"), True)])


def test_interpretation_facts_must_be_ground_atoms():
    with pytest.raises(TaskError, match="example 0: facts must be Atoms"):
        Task.from_interpretations("p", 1, [(["red(b1)"], ("b1",), True)])


# -- task directories -----------------------------------------------------------

BK = "% family\nparent(ann,bob).\nparent(bob,cid).\nparent(bob,dan).\nmale(bob).\n"
EXS = "pos(grandparent(ann,cid)).\npos(grandparent(ann,dan)).\nneg(grandparent(bob,cid)).\n"


def make_task(root, bk=BK, exs=EXS, bias=None):
    root.mkdir(parents=True, exist_ok=True)
    if bk is not None:
        (root / "bk.pl").write_text(bk)
    if exs is not None:
        (root / "exs.pl").write_text(exs)
    if bias is not None:
        (root / "bias.pl").write_text(bias)
    return root


def test_directory_without_bias(tmp_path):
    task = Task.from_directory(make_task(tmp_path / "kin"))
    assert (task.name, task.target, task.arity) == ("kin", "grandparent", 2)
    assert task.pos == [("ann", "cid"), ("ann", "dan")]
    assert task.neg == [("bob", "cid")]
    assert task.body_preds is None and task.types is None and task.recursion
    assert task.background.predicates() == [("male", 1), ("parent", 2)]
    assert task.warnings == [] and task.test is None


def test_directory_with_only_positives_uses_the_closed_world(tmp_path):
    task = Task.from_directory(make_task(tmp_path, exs="pos(grandparent(ann,cid)).\n"))
    assert task.neg is None


def test_directory_with_bias(tmp_path):
    bias = (
        "head_pred(grandparent,2).\nbody_pred(parent,2).\nbody_pred(grandparent,2).\n"
        "type(grandparent,(person,person)).\ntype(parent,(person,person)).\n"
        "direction(parent,(in,out)).\nmax_vars(4).\nmax_body(3).\nmax_clauses(1).\n"
        ":- not body_literal(0,parent,_,_).\n"
    )
    task = Task.from_directory(make_task(tmp_path / "t", bias=bias))
    assert task.body_preds == [("parent", 2)]
    assert task.types == {
        ("grandparent", 2): ("person", "person"),
        ("parent", 2): ("person", "person"),
    }
    assert task.directions == {("parent", 2): ("in", "out")}
    assert (task.max_vars, task.max_body, task.max_clauses) == (4, 3, 1)
    assert task.recursion is False
    (warning,) = task.warnings
    assert "bias.pl: ignored what foilkit does not use: line 10" in warning


def test_bias_enables_recursion(tmp_path):
    task = Task.from_directory(make_task(tmp_path, bias="enable_recursion.\n"))
    assert task.recursion and task.body_preds is None


def test_body_pred_without_facts_warns_and_is_declared(tmp_path):
    task = Task.from_directory(
        make_task(tmp_path, bias="body_pred(parent,2).\nbody_pred(rich,1).\n")
    )
    assert task.body_preds == [("parent", 2), ("rich", 1)]
    assert ("rich", 1) in task.background.predicates()
    assert any("body_pred(rich,1) has no facts" in w for w in task.warnings)


def test_bk_directives_are_ignored_with_a_warning(tmp_path):
    bk = ":- dynamic male/1.\n" + BK + ":- discontiguous parent/2.\n"
    task = Task.from_directory(make_task(tmp_path, bk=bk))
    (warning,) = task.warnings
    assert "bk.pl: ignored 2 directives: line 1 ':- dynamic male/1.'" in warning
    assert "line 7" in warning


def test_repeated_examples_are_counted_once(tmp_path):
    task = Task.from_directory(make_task(tmp_path, exs=EXS + EXS.splitlines()[0] + "\n"))
    assert len(task.pos) == 2
    assert any("ignored 1 repeated example" in w for w in task.warnings)


def test_target_picks_among_several_predicates(tmp_path):
    exs = EXS + "pos(father(ann,bob)).\n"
    with pytest.raises(TaskError, match=r"several predicates \(father/2, grandparent/2\)"):
        Task.from_directory(make_task(tmp_path, exs=exs))
    assert Task.from_directory(tmp_path, target="father/2").pos == [("ann", "bob")]
    assert Task.from_directory(tmp_path, target="father").key == ("father", 2)


def test_split_directory_reads_train_and_test(tmp_path):
    make_task(tmp_path / "kin" / "train", bias="head_pred(grandparent,2).\n")
    make_task(tmp_path / "kin" / "test", exs="pos(grandparent(ann,dan)).\n")
    task = Task.from_directory(tmp_path / "kin")
    assert task.name == "kin" and len(task.pos) == 2
    assert task.test.name == "kin/test" and task.test.pos == [("ann", "dan")]
    # The test split has no bias.pl of its own: it takes the target from train.
    assert task.test.key == task.key


def test_read_tasks_handles_directories_and_foil6(tmp_path):
    from foilkit.learning.task import read_tasks

    assert [t.key for t in read_tasks(make_task(tmp_path / "d"))] == [("grandparent", 2)]
    path = tmp_path / "two.d"
    path.write_text("T: a, b.\n\np(T)\na\n.\nq(T)\nb\n.\n")
    assert [t.target for t in read_tasks(path)] == ["p", "q"]
    assert [t.target for t in read_tasks(path, target="q/1")] == ["q"]
    with pytest.raises(TaskError, match=r"r/1 is not a target relation; the targets are p/1, q/1"):
        read_tasks(path, target="r/1")
    with pytest.raises(TaskError, match="expected a task directory or a FOIL 6 .d file"):
        read_tasks(tmp_path / "d" / "bk.pl")
    with pytest.raises(TaskError, match="no such file or directory"):
        read_tasks(tmp_path / "nowhere")


# -- bad task directories -------------------------------------------------------


def test_no_positive_examples_in_exs(tmp_path):
    with pytest.raises(TaskError, match=r"exs.pl: no positive examples of grandparent/2"):
        Task.from_directory(make_task(tmp_path, exs="neg(grandparent(ann,bob)).\n"))


def test_empty_exs(tmp_path):
    with pytest.raises(TaskError, match=r"exs.pl: no examples"):
        Task.from_directory(make_task(tmp_path, exs="% nothing yet\n"))


def test_examples_both_positive_and_negative_are_listed_with_lines(tmp_path):
    exs = EXS + "neg(grandparent(ann,dan)).\nneg(grandparent(ann,cid)).\n"
    with pytest.raises(TaskError) as err:
        Task.from_directory(make_task(tmp_path, exs=exs))
    message = str(err.value)
    assert "exs.pl: 2 examples both positive and negative:" in message
    assert "grandparent(ann,cid) (lines 1 and 5)" in message
    assert "grandparent(ann,dan) (lines 2 and 4)" in message


def test_target_absent_from_examples_and_bias(tmp_path):
    with pytest.raises(TaskError, match=r"target uncle/2 is neither in .*exs.pl nor declared in"):
        Task.from_directory(make_task(tmp_path, bias="body_pred(parent,2).\n"), target="uncle/2")
    with pytest.raises(TaskError, match=r"target uncle is neither in .*exs.pl; exs.pl has"):
        (tmp_path / "bias.pl").unlink()
        Task.from_directory(tmp_path, target="uncle")


def test_head_pred_without_examples(tmp_path):
    with pytest.raises(TaskError, match=r"bias.pl:1: head_pred\(uncle,2\) has no examples"):
        Task.from_directory(make_task(tmp_path, bias="head_pred(uncle,2).\n"))


def test_target_declared_in_bias_but_without_examples(tmp_path):
    with pytest.raises(TaskError, match=r"no examples of the target uncle/2 \(head_pred on .*:1\)"):
        Task.from_directory(make_task(tmp_path, bias="head_pred(uncle,2).\n"), target="uncle/2")


def test_head_pred_arity_differs_from_examples(tmp_path):
    with pytest.raises(
        TaskError,
        match=r"bias.pl:1: head_pred\(grandparent,3\) but .*exs.pl has examples of grandparent/2",
    ):
        Task.from_directory(make_task(tmp_path, bias="head_pred(grandparent,3).\n"))


def test_body_pred_arity_differs_from_data(tmp_path):
    with pytest.raises(
        TaskError, match=r"bias.pl:2: body_pred\(parent,3\) but .*bk.pl has parent/2"
    ):
        Task.from_directory(
            make_task(tmp_path, bias="head_pred(grandparent,2).\nbody_pred(parent,3).\n")
        )


def test_type_arity_differs_from_declaration_data_or_examples(tmp_path):
    make_task(tmp_path)
    cases = {
        "body_pred(parent,2).\ntype(parent,(person,)).\n": (
            r"bias.pl:2: type\(parent,\(person,\)\) has 1 argument but .*bias.pl has parent/2"
        ),
        "type(male,(person,person)).\n": (
            r"bias.pl:1: type\(male,\(person,person\)\) has 2 arguments but .*bk.pl has male/1"
        ),
        "direction(grandparent,(in,)).\n": (
            r"bias.pl:1: direction\(grandparent,\(in,\)\) has 1 argument but the examples have "
            r"grandparent/2"
        ),
    }
    for bias, message in cases.items():
        (tmp_path / "bias.pl").write_text(bias)
        with pytest.raises(TaskError, match=message):
            Task.from_directory(tmp_path)


def test_type_holding_numbers_and_atoms_is_warned_and_learned(tmp_path):
    # As in Popper's iggp tasks: a type whose values are numbers in one predicate and
    # atoms in another. Prolog takes it; the type only loses threshold literals.
    example = Path(foilkit.__file__).parent / "examples" / "grandparent" / "train"
    bk = (example / "bk.pl").read_text() + "age(adam,42).\nage(ada,70).\n"
    bias = (example / "bias.pl").read_text() + "body_pred(age,2).\ntype(age,(person,person)).\n"
    task = Task.from_directory(
        make_task(tmp_path, bk=bk, exs=(example / "exs.pl").read_text(), bias=bias)
    )
    line = bias.count("\n")
    assert [w for w in task.warnings if "type person" in w] == [
        f"{tmp_path / 'bias.pl'}:{line}: type person holds numbers in argument 2 of age/2 but "
        "atoms in argument 1 of parent/2: its values are compared by equality only (no "
        "threshold literals)"
    ]
    theory = FOIL().fit(task).theory_
    assert str(theory) == "grandparent(A,B) :- parent(A,C), parent(C,B)."


def test_example_that_is_not_pos_or_neg(tmp_path):
    with pytest.raises(
        TaskError,
        match=r"exs.pl:3: expected pos\(atom\). or neg\(atom\). with constant arguments, not "
        r"grandparent\(ann,cid\).",
    ):
        Task.from_directory(
            make_task(
                tmp_path, exs="% examples\n" + EXS.splitlines()[0] + "\ngrandparent(ann,cid).\n"
            )
        )


def test_non_ground_example(tmp_path):
    with pytest.raises(
        TaskError, match=r"exs.pl:1: expected pos\(atom\). .* not pos\(grandparent\(ann,X\)\)."
    ):
        Task.from_directory(make_task(tmp_path, exs="pos(grandparent(ann,X)).\n"))


def test_compound_background_fact_is_a_value(tmp_path):
    task = Task.from_directory(make_task(tmp_path, bk=BK + "likes(ann,f(x)).\nlen([a,b],2).\n"))
    assert [str(a) for a in task.background.atoms("likes", 2)] == ["likes(ann,f(x))"]
    assert [str(a) for a in task.background.atoms("len", 2)] == ["len([a,b],2)"]


def test_missing_files_and_directories(tmp_path):
    with pytest.raises(TaskError, match="no such directory"):
        Task.from_directory(tmp_path / "absent")
    with pytest.raises(TaskError, match="bk.pl: cannot read: No such file"):
        Task.from_directory(make_task(tmp_path / "nobk", bk=None))
    with pytest.raises(TaskError, match="no exs.pl, and no train/ directory"):
        Task.from_directory(make_task(tmp_path / "noexs", exs=None))
    with pytest.raises(TaskError, match="not a directory"):
        Task.from_directory(tmp_path / "nobk" / "exs.pl")


def test_unreadable_bk(tmp_path):
    make_task(tmp_path)
    (tmp_path / "bk.pl").write_bytes(b"\xff\xfe parent")
    with pytest.raises(TaskError, match="bk.pl: not a text file"):
        Task.from_directory(tmp_path)


def test_syntax_error_in_bk_names_file_and_line(tmp_path):
    from foilkit import ParseError

    with pytest.raises(ParseError) as err:
        Task.from_directory(make_task(tmp_path, bk=BK + "parent(ann,.\n"))
    assert err.value.filename.endswith("bk.pl") and err.value.line == 6


def test_examples_in_any_layout_are_read_alike(tmp_path):
    exs = (
        "pos(g(ann,cid)). pos(g(ann,dan)).\n"
        "pos( g( 'Ann Lee' , 3 ) ) .  % quoted, spaced, commented\n"
        "neg(g(bob,\n  cid)).\n"
        "neg(g(bob,0.5)).\n"
        "pos(g(ann,cid)).\n"
        "pos(z).\n"
    )
    task = Task.from_directory(make_task(tmp_path, exs=exs), target="g/2")
    assert sorted(task.pos, key=str) == [("Ann Lee", 3), ("ann", "cid"), ("ann", "dan")]
    assert sorted(task.neg, key=str) == [("bob", "cid"), ("bob", 0.5)]
    assert any("ignored 1 repeated example" in w for w in task.warnings)
    assert Task.from_directory(tmp_path, target="z").key == ("z", 0)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"types": {("parent", 2): ("person",)}}, r"types of parent/2 give 1 argument"),
        ({"directions": {("parent", 2): ("in", "up")}}, r"'in' or 'out', not \('in', 'up'\)"),
        ({"modes": {("parent", 2): [("in", "out"), ("in",)]}}, r"modes of parent/2 give 1"),
        ({"body_preds": ["parent"]}, r"body_preds holds \(name, arity\) pairs, not 'parent'"),
    ],
)
def test_declarations_must_fit_their_predicates(kwargs, message):
    with pytest.raises(TaskError, match=message):
        Task(family(), "g", 1, pos=[("ann",)], **kwargs)


def test_bk_rules_are_evaluated_into_the_background(tmp_path):
    bk = BK + "sibling(X,Y) :- parent(P,X), parent(P,Y), X \\= Y.\n"
    task = Task.from_directory(make_task(tmp_path, bk=bk))
    bg = task.background
    assert sorted(tuple(bg.symbols.values(r)) for r in bg.relation("sibling", 2).tolist()) == [
        ("cid", "dan"),
        ("dan", "cid"),
    ]
    assert bg.contains_tuple("parent", ("ann", "bob"))


def test_unsafe_bk_rule_is_a_datalog_error_naming_the_file(tmp_path, monkeypatch):
    from foilkit import DatalogError

    # With SWI-Prolog it would be a Prolog predicate (tests/test_background.py).
    monkeypatch.setenv("FOILKIT_SWIPL", "")
    with pytest.raises(DatalogError, match="bk.pl"):
        Task.from_directory(make_task(tmp_path, bk=BK + "odd(X) :- \\+ parent(X,Y).\n"))


# Popper's robots-linear/exs.pl as it is: SWI-Prolog skips a first line starting with '#'.
ROBOTS_EXS = (
    "#T1\npos(f(w(0,0),w(5,0))).\nneg(f(w(0,0),w(1,0))).\nneg(f(w(1,0),w(0,0))).\n"
)


def test_first_line_starting_with_hash_is_skipped_as_swi_prolog_does(tmp_path):
    task = Task.from_directory(make_task(tmp_path, bk="right(w(0,0),w(1,0)).\n", exs=ROBOTS_EXS))
    assert (task.target, task.arity) == ("f", 2)
    assert [str(v) for v in task.pos[0]] == ["w(0,0)", "w(5,0)"]
    assert len(task.neg) == 2 and task.warnings == []


def test_hash_lines_keep_line_numbers_and_only_the_first_is_skipped(tmp_path):
    for name, text, line in [("exs.pl", ROBOTS_EXS + "pos(f(a b)).\n", 5),
                             ("exs.pl", "\ufeff" + ROBOTS_EXS + "#T2\n", 5),
                             ("bk.pl", "#!/usr/bin/env swipl\nright(a,b).\nright(a b).\n", 3),
                             ("bias.pl", "# bias\nhead_pred(f,2).\nhead_pred(f 2).\n", 3)]:
        root = make_task(tmp_path / f"{name}{line}{len(text)}", bk="right(a,b).\n",
                         exs=ROBOTS_EXS)
        (root / name).write_text(text, encoding="utf-8")
        with pytest.raises(foilkit.FoilkitError, match=rf"{name}:{line}:"):
            Task.from_directory(root)


def test_bk_and_bias_first_line_starting_with_hash_is_skipped(tmp_path):
    root = make_task(tmp_path, bk="#!/usr/bin/env swipl\n" + BK, bias="# bias\n" + (
        "head_pred(grandparent,2).\nbody_pred(parent,2).\n"))
    task = Task.from_directory(root)
    assert task.body_preds == [("parent", 2)] and ("parent", 2) in task.background.predicates()


def _line_by_line(path: Path):
    from foilkit.formats import taskdir

    saved = taskdir._tight_examples
    taskdir._tight_examples = lambda text: None
    try:
        return taskdir._read_examples(path)
    finally:
        taskdir._tight_examples = saved


@pytest.mark.parametrize(
    "text",
    [
        "pos(f(a,b)).\nneg(f(b,a)).\npos(f(c,a)).\nneg(f(b,a)).\n",
        "neg(f(1,2)).\nneg(f(2,3)).\npos(f(10,2)).",
        "pos(edge(a1,b_2)).\npos(edge(x,y)).\n",
        "pos(f(a,b)).\npos(g(a,b)).\nneg(g(c,d)).\n",
        "pos(f(a, b)).\nneg(f(a)).\n",
    ],
)
def test_tight_example_files_read_as_line_by_line(tmp_path, text):
    from foilkit.formats import taskdir

    path = tmp_path / "exs.pl"
    path.write_text(text)
    fast = taskdir._tight_examples(text)
    slow = _line_by_line(path)
    assert fast is not None
    assert fast.found == slow.found and fast.repeated == slow.repeated


@pytest.mark.parametrize(
    "text",
    [
        "pos(f(a,b)).\n\nneg(f(b,a)).\n",  # a blank line
        "pos(f(a,b)). % comment\n",
        "pos(f('a b',c)).\n",
        "pos(f(a,g(b))).\n",
        "pos(a).\n",
        "pos(f(a,b)).\nfoo(f(a,b)).\n",
        "pos(f(a,b)).\nneg(f(a,b)) .\n",
    ],
)
def test_other_example_files_are_left_to_the_line_by_line_reader(tmp_path, text):
    from foilkit.formats import taskdir

    assert taskdir._tight_examples(text) is None
