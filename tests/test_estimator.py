"""The estimator convention (foilkit.estimator) on FOIL: parameters, repr, a fit that
keeps only its theory, predict and score."""

import pickle

import numpy as np
import pytest

from foilkit import FOIL, FactBase, FoilkitError, TaskError
from foilkit.estimator import Estimator
from foilkit.learning.task import Task


def _task(letters: str = "abcd") -> Task:
    bk = FactBase()
    bk.add_tuples("parent", [(f"{x}0", f"{x}1") for x in letters])
    bk.add_tuples("parent", [(f"{x}1", f"{x}2") for x in letters])
    neg = [(f"{x}0", f"{x}1") for x in letters]
    return Task(bk, "grandparent", 2, pos=[(f"{x}0", f"{x}2") for x in letters], neg=neg)


def test_params_round_trip_and_repr_shows_what_differs():
    model = FOIL(max_body=3, search="beam")
    params = model.get_params()
    assert params["max_body"] == 3 and params["min_accuracy"] == 0.8
    assert FOIL(**params).get_params() == params
    assert repr(model) == "FOIL(max_body=3, search='beam')"
    assert repr(FOIL()) == "FOIL()"
    assert model.set_params(seed=4, search="auto") is model
    assert repr(model) == "FOIL(max_body=3, seed=4)"


def test_an_unknown_parameter_names_the_class_and_the_choices():
    with pytest.raises(TaskError, match="FOIL has no parameter 'colour'; its parameters are "
                                        "max_body, max_vars"):
        FOIL().set_params(colour=1)


def test_a_fitted_foil_holds_its_theory_not_the_search():
    model = FOIL().fit(_task())
    assert {k for k in vars(model) if k.endswith("_")} == {
        "theory_", "n_examples_", "seconds_", "timed_out_"}
    assert not {k for k in vars(model) if k.startswith("_")}
    # Before the Covering held the search state, this pickled to 12-115 KB.
    assert len(pickle.dumps(model)) < len(pickle.dumps(model.theory_)) + 1000
    assert str(pickle.loads(pickle.dumps(model)).theory_) == str(model.theory_)


def test_predict_and_score_a_task_or_tuples():
    model = FOIL().fit(_task())
    test = _task("xyz")
    assert model.predict(test).tolist() == [True] * 3 + [False] * 3
    assert model.score(test) == 1.0
    covered = model.predict([("x0", "x2"), ("x0", "x1")], test.background)
    assert covered.dtype == bool and covered.tolist() == [True, False]
    assert np.array_equal(model.predict(test), model.theory_.covers_task(test)[0])


def test_predict_before_fit_and_with_a_task_and_a_background():
    with pytest.raises(FoilkitError, match="not fitted yet"):
        FOIL().predict(_task())
    model = FOIL().fit(_task())
    with pytest.raises(TypeError, match="a Task brings its own background"):
        model.predict(_task(), FactBase())


def test_nested_parameters_reach_an_inner_estimator():
    class Outer(Estimator):
        def __init__(self, *, inner: FOIL | None = None, k: int = 1) -> None:
            self.inner = inner
            self.k = k

    outer = Outer(inner=FOIL())
    assert outer.get_params()["inner__max_body"] is None
    outer.set_params(inner__max_body=2, k=3)
    assert outer.inner.max_body == 2 and repr(outer) == "Outer(inner=FOIL(max_body=2), k=3)"
    assert "inner__max_body" not in outer.get_params(deep=False)
