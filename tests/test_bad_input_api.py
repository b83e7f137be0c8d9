"""Bad input, part 3: the public API. Each test feeds one bad call and checks the outcome.

Handled here:
- wrong types: evaluate(42), evaluate(p, facts="q(b)."), parse_clause(42), FactBase.add("p(a)"),
  Theory.score("x"), Theory.covers("ada,paul"), FOIL().fit("path"), ModalModel.fit("train.npz"):
  a TypeError (or the package's error) naming the argument and what it takes;
- Task(pos=["ab"]): a TaskError (an example is a tuple of values, not a string);
- interpretation labels other than bool / 0 / 1 ("no", "False", NaN, 2): a TaskError naming
  the example;
- a theory with arithmetic in a comparison (`C = A + 1`) given to `foilkit test`: an error
  naming the clause, not a KeyError or a silently wrong score;
- a model JSON with a NaN (or infinite) number, a pair naming mode 42, or classes cut short:
  a ModalError on load naming the field.
"""

import json
import math

import numpy as np
import pytest

from foilkit import (
    FOIL,
    FactBase,
    FoilkitError,
    Task,
    TaskError,
    evaluate,
    parse_atom,
    parse_clause,
    parse_program,
    parse_term,
)
from foilkit.cli import main
from foilkit.learning.theory import Theory

THEORY = Theory([parse_clause("p(X) :- q(X).")], "p", 1)


@pytest.mark.parametrize(
    "call, words",
    [
        (lambda: evaluate(42), "program must be a foilkit Program or its text, not int"),
        (lambda: evaluate(parse_program("p(X) :- q(X).")), None),
        (lambda: evaluate("p(X) :- q(X).", facts="q(b)."), "facts must be a FactBase"),
        (lambda: parse_clause(42), "parse_clause: text must be a str, not int"),
        (lambda: parse_atom(b"p(a)"), "parse_atom: text must be a str, not bytes"),
        (lambda: parse_term(None), "parse_term: text must be a str"),
        (lambda: parse_program(["p(a)."]), "parse_program: text must be a str, not list"),
        (lambda: FactBase().add("p(a)"), r"a fact is a foilkit Atom \(parse_atom\('p\(a\)'\)"),
        (lambda: FactBase().add_all("p(a)."), "add_all takes foilkit Atoms, not a str"),
        (lambda: THEORY.score("x"), "Theory.score: task must be a foilkit Task, not str"),
        (lambda: THEORY.covers("ada,paul", FactBase()), "examples must be a list of tuples"),
        (lambda: THEORY.covers(["ada"], FactBase()), "an example is a tuple of 1 values"),
        (lambda: THEORY.covers([("a",)], "q(a)."), "background must be a FactBase"),
        (lambda: FOIL().fit("path"), r"FOIL.fit: task must be a foilkit Task \(Task.from_dir"),
    ],
)
def test_wrong_types_name_the_argument(call, words):
    if words is None:
        call()
        return
    with pytest.raises(TypeError, match=words):
        call()


def test_covers_checks_the_arity_of_each_example():
    with pytest.raises(TaskError, match=r"example \('a', 'b'\) has 2 values; p/1 takes 1"):
        THEORY.covers([("a", "b")], FactBase())


def test_modal_fit_on_a_file_name_says_to_read_it():
    from modal import ModalError, ModalModel

    with pytest.raises(ModalError, match="not the file name 'train.npz'.*Dataset.load"):
        ModalModel("ball.vy").fit("train.npz")


def test_a_string_example_is_not_a_tuple_of_its_characters():
    with pytest.raises(TaskError, match="an example is a tuple of values, not the string 'ab'"):
        Task(FactBase(), "p", 2, pos=["ab"])
    with pytest.raises(TaskError, match="not the string 'b'"):
        Task(FactBase(), "p", 1, pos=[("a",)], neg=["b"])


@pytest.mark.parametrize("label", ["no", "False", math.nan, 2, 0.0, None])
def test_interpretation_labels_are_bool_or_0_1(label):
    scenes = [([], ["b1"], True), ([], ["b1"], label)]
    with pytest.raises(TaskError, match=f"example 1 has the label {label!r}"):
        Task.from_interpretations("hit", 1, scenes)


@pytest.mark.parametrize("label", [False, 0, np.False_, np.int64(0)])
def test_false_labels_of_every_kind_make_negatives(label):
    task = Task.from_interpretations("hit", 1, [([], ["b1"], 1), ([], ["b1"], label)])
    assert task.neg == [(1, "b1")]


def test_arithmetic_in_a_theory_is_an_error_naming_the_clause(tmp_path, capsys):
    (tmp_path / "bk.pl").write_text("q(1).\nq(2).\n")
    (tmp_path / "exs.pl").write_text("pos(p(1,2)).\nneg(p(1,1)).\n")
    (tmp_path / "th.pl").write_text("p(A,C) :- q(A), C = A + 1.\n")
    assert main(["test", str(tmp_path / "th.pl"), str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert "th.pl: clause p(A,C) :- q(A), C = '+'(A,1).:" in err
    assert "take no arithmetic" in err and "KeyError" not in err
    with pytest.raises(FoilkitError, match="is not a variable or a constant"):
        Theory.from_text("p(A) :- q(A), r(B), A > B + 1.")


# -- model files ----------------------------------------------------------------------


@pytest.fixture(scope="module")
def saved_model(tmp_path_factory):
    from foilkit import Atom, Const
    from modal import ModalModel

    air = [Atom("ball", (Const("ball"),)), Atom("floor", (Const("floor"),))]
    touch = [*air, Atom("intersect", (Const("ball"), Const("floor")))]
    rng = np.random.default_rng(2)
    n = 400
    X = np.column_stack([rng.uniform(0, 1, n), rng.uniform(-1, 1, n)])
    touching = rng.uniform(size=n) < 0.4
    y = np.where(touching, -0.8 * X[:, 1], X[:, 1] - 0.1)
    facts = [touch if t else air for t in touching]
    model = ModalModel("ball.v").fit(X, y, facts=facts, feature_names=["ball.y", "ball.v"])
    path = tmp_path_factory.mktemp("model") / "model.json"
    model.save(path)
    return path


def _damaged(path, tmp_path, change):
    doc = json.loads(path.read_text())
    change(doc)
    out = tmp_path / "damaged.json"
    out.write_text(json.dumps(doc))
    return out


@pytest.mark.parametrize(
    "change, field",
    [
        (lambda d: d["modes"][0].update(intercept=math.nan), r"modes\[0\]\.intercept is not a "),
        (lambda d: d["modes"][1]["coef"].__setitem__(0, math.inf), r"modes\[1\]\.coef\[0\]"),
        (lambda d: d["classifier"]["pairs"][0].update(positive=42), r"pairs\[0\] is modes \(42"),
        (lambda d: d["classifier"].update(classes=d["classifier"]["classes"][:1]),
         r"classes \[0\] need 0 pairs, the file has 1"),
        (lambda d: d["classifier"].update(classes=[0, 42]), r"classes \[0, 42\]"),
    ],
    ids=["nan-intercept", "inf-coef", "pair-42", "truncated-classes", "class-42"],
)
def test_damaged_model_json_fails_on_load_naming_the_field(saved_model, tmp_path, change, field):
    from modal import ModalError, ModalModel

    assert len(json.loads(saved_model.read_text())["modes"]) == 2
    damaged = _damaged(saved_model, tmp_path, change)
    with pytest.raises(ModalError, match=field):
        ModalModel.load(damaged)
