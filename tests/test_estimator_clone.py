"""sklearn.base.clone on every estimator of the three packages (the `ml` extra)."""

import pytest
from sklearn.base import clone

from foilkit import FOIL
from modal import Dynamics, ModalModel, ModeClassifier, Segmenter

ESTIMATORS = [
    FOIL(max_body=3, negation="bound"),
    ModeClassifier(max_body=4, foil={"backups": 2}),
    ModalModel("ball.vy", min_mode_size=30),
    Segmenter(min_mode_size=30, feature_names=["a", "b"]),
    Dynamics(["ball.vx"], model_params={"sigma2": 1e-22}),
]


@pytest.mark.parametrize("estimator", ESTIMATORS, ids=lambda e: type(e).__name__)
def test_clone_gives_an_unfitted_copy_with_the_same_parameters(estimator):
    copy = clone(estimator)
    assert type(copy) is type(estimator) and copy is not estimator
    assert copy.get_params() == estimator.get_params()
    assert repr(copy) == repr(estimator)
    assert not [k for k in vars(copy) if k.endswith("_")]


@pytest.mark.parametrize("estimator", ESTIMATORS, ids=lambda e: type(e).__name__)
def test_repr_lists_the_parameters_that_differ_from_the_defaults(estimator):
    changed = {k: v for k, v in estimator.get_params(deep=False).items()
               if v != type(estimator)().get_params(deep=False)[k]}
    assert repr(estimator) == f"{type(estimator).__name__}(" + ", ".join(
        f"{k}={v!r}" for k, v in changed.items()) + ")"
