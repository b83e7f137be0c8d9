"""Memory bounds: small inputs that once made the learner ask numpy for a dense
array over a product of argument choices or domains (issue 13)."""

from __future__ import annotations

import itertools

import numpy as np

from foilkit import FOIL
from foilkit.learning.candidates import (
    _NEW,
    MAX_ARGUMENT_PRODUCT,
    MAX_LITERALS,
    _allowed_combos,
    relation_candidates,
)
from foilkit.learning.problem import Signature, build_problem
from foilkit.learning.task import parse_foil6


def _wide_task(arity: int) -> str:
    """A FOIL 6 file whose target has `arity` arguments of one small type (crx has 15):
    t holds where its first two arguments are equal."""
    rng = np.random.default_rng(0)
    rows = {tuple(rng.choice(["a", "b", "c"], size=arity)) for _ in range(60)}
    pos = [",".join(r) for r in sorted(rows) if r[0] == r[1]]
    neg = [",".join(r) for r in sorted(rows) if r[0] != r[1]]
    header = f"X: a, b, c.\n\nt({','.join(['X'] * arity)})\n"
    return header + "\n".join(pos) + "\n;\n" + "\n".join(neg) + "\n.\n"


def test_a_wide_recursive_target_learns_without_the_product_of_its_arguments():
    # The recursive literal t(...) over 12 arguments, each an existing variable or a
    # new one, is 13**12 argument tuples: once a dense meshgrid of 170 TiB.
    (task,) = parse_foil6(_wide_task(12))
    model = FOIL().fit(task)
    assert model.theory_.score(task)["accuracy"] == 1.0


def test_argument_products_over_the_limit_are_skipped_not_built():
    sig = Signature("t", 15, ("x",) * 15, (("out",) * 15,), False)
    options = tuple((0, 1, 2, _NEW) for _ in range(15))  # 4**15 > 10**7
    assert 4**15 > MAX_ARGUMENT_PRODUCT
    assert _allowed_combos(sig, options, 3, 20, 0, True) is None


def test_too_many_allowed_literals_are_skipped():
    sig = Signature("t", 7, ("x",) * 7, (("out",) * 7,), False)
    options = tuple(tuple(range(8)) + (_NEW,) for _ in range(7))  # over 8**7 allowed
    assert 9**7 <= MAX_ARGUMENT_PRODUCT and 8**7 > MAX_LITERALS
    assert _allowed_combos(sig, options, 8, 20, 0, False) is None


def test_chunked_enumeration_is_the_full_product_in_order():
    sig = Signature("p", 3, ("x", "x", "y"), (("in", "out", "out"),), False)
    options = ((0, 1, _NEW), (0, 1, _NEW), (2, _NEW))
    got = _allowed_combos(sig, options, 3, 5, 0, False)
    expected = [
        c for c in itertools.product(*options)
        if c[0] != _NEW and sum(v == _NEW for v in c) < 3 and 3 + sum(v == _NEW for v in c) <= 5
    ]
    assert got.tolist() == [list(c) for c in expected]


def test_the_candidates_of_a_wide_target_leave_out_only_the_recursive_literal():
    (task,) = parse_foil6(_wide_task(12).replace("t(X", "*b(X,X)\na,b\nb,c\n.\nt(X", 1))
    problem = build_problem(task, negatives="auto", max_negatives=100, recursion=True, seed=0)
    groups, n = relation_candidates(problem, list(problem.head_types), [], max_vars=22)
    names = {g.sig.name for g in groups}
    assert names == {"b"} and n > 0
    assert all(np.all(g.args[:, list(g.bound)] < 12) for g in groups)
