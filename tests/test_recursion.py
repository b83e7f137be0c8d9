"""The termination guard: the theory's recursive literals share a lexicographic measure."""

from __future__ import annotations

import numpy as np

from foilkit.learning.recursion import SAME, Measure, call_orders, lexicographic

VALUES = np.arange(10, dtype=float)  # symbol id i is the number i


def orders(head_values, call_values, numeric=True):
    cols = [np.array(head_values), np.array(call_values)]
    return call_orders(cols, head=[0], call=[1], numbers=[VALUES if numeric else None])


def test_a_numeric_argument_must_be_smaller_on_every_binding():
    assert orders([5, 3], [4, 2]) == {0: None}
    assert orders([5, 3], [4, 3]) == {}


def test_other_types_need_acyclic_pairs():
    assert set(orders([1, 2], [2, 3], numeric=False)) == {0}
    assert orders([1, 2, 3], [2, 3, 1], numeric=False) == {}


def test_the_head_variable_at_its_own_position_is_the_same_not_smaller():
    cols = [np.array([5]), np.array([4])]
    assert call_orders(cols, head=[0, 1], call=[0, 1], numbers=[VALUES, VALUES]) == {
        0: SAME, 1: SAME,
    }
    assert not Measure().admits({0: SAME, 1: SAME})


def test_literals_that_decrease_different_arguments_alone_could_alternate_forever():
    # f(A,B) calls f(A-1, anything) and f(anything, B-1): (5,5) -> (4,9) -> (9,8) -> ...
    m = Measure()
    m.commit({0: None})
    assert not m.admits({1: None})
    assert m.admits({0: None, 1: None})


def test_a_lexicographic_measure_admits_calls_that_keep_an_argument():
    # f(A,B) calls f(anything, B-1) and f(A-1, B): (B, A) decreases lexicographically.
    m = Measure()
    m.commit({1: None})
    assert m.admits({0: None, 1: SAME})
    assert lexicographic([{1: None}, {0: None, 1: SAME}, {0: SAME, 1: None}])
    assert not lexicographic([{0: None, 1: SAME}, {0: SAME, 1: None}, {1: SAME}])


def test_pairs_accumulate_across_literals_and_must_stay_acyclic():
    m = Measure()
    m.commit(orders([3, 2], [2, 1], numeric=False))
    assert m.admits(orders([1], [0], numeric=False))  # 3 > 2 > 1 > 0
    assert not m.admits(orders([1], [3], numeric=False))  # 3 > 2 > 1 > 3


def test_a_copy_does_not_share_what_is_committed():
    m = Measure()
    trial = m.copy()
    trial.commit({0: None})
    assert m.admits({1: None})
    assert not trial.admits({1: None})
