"""The termination guard: one argument decreases in every recursive literal of a theory."""

from __future__ import annotations

import numpy as np

from foilkit.recursion import Measure, call_orders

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


def test_a_head_variable_passed_at_its_own_position_never_decreases():
    cols = [np.array([5]), np.array([4])]
    assert call_orders(cols, head=[0, 1], call=[0, 1], numbers=[VALUES, VALUES]) == {}


def test_every_recursive_literal_must_decrease_at_one_shared_position():
    m = Measure()
    assert m.admits({0: None, 1: None}) == {0: None, 1: None}
    m.commit({0: None})
    # A second literal that only decreases the other argument could alternate with
    # the first forever: (5,5) -> (4,9) -> (9,8) -> (8,9) ...
    assert m.admits({1: None}) == {}
    assert m.admits({0: None, 1: None}) == {0: None}


def test_pairs_accumulate_across_literals_and_must_stay_acyclic():
    m = Measure()
    first = orders([3, 2], [2, 1], numeric=False)
    m.commit(first)
    assert m.admits(orders([1], [0], numeric=False))  # 3 > 2 > 1 > 0
    assert not m.admits(orders([1], [3], numeric=False))  # 3 > 2 > 1 > 3


def test_a_copy_does_not_share_what_is_committed():
    m = Measure()
    trial = m.copy()
    trial.commit({0: None})
    assert m.admits({1: None}) == {1: None}
    assert trial.admits({1: None}) == {}
