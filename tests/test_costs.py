"""The join order chosen by estimated sizes (foilkit/datalog/costs.py)."""

from foilkit.datalog.costs import Stats, order
from foilkit.datalog.safety import flatten
from foilkit.language.parser import parse_program


def rule(text):
    return flatten(parse_program(text).clauses[0], "")


def test_a_small_delta_goes_first_and_a_large_one_after_a_selective_join():
    r = rule("p(V,O) :- l(V,W), pt(W,P), h(P,O).")
    whole = [Stats(5_000, (5_000, 4_000)), Stats(900_000, (20_000, 5_000))]
    assert order(r, [*whole, Stats(50, (40, 50), delta=True)])[0] == 2
    assert order(r, [*whole, Stats(200_000, (5_000, 500), delta=True)]) == [0, 1, 2]


def test_no_cross_product_when_a_connected_order_exists():
    r = rule("p(X,Z) :- a(X,Y), b(Z), c(Y,Z).")
    stats = [Stats(1_000, (1_000, 1_000)), Stats(1_000, (1_000,)), Stats(1_000, (1_000, 1_000))]
    chosen = order(r, stats)
    assert chosen[:2] != [0, 1] and chosen[:2] != [1, 0]


def test_a_constant_makes_an_atom_selective():
    r = rule("q(X,Y,Z) :- r(X,Y), s(Y,Z), t(Z,7).")
    stats = [Stats(400_000, (100_000, 100_000))] * 2 + [Stats(200_000, (100_000, 100))]
    assert order(r, stats)[0] == 2


def test_long_bodies_are_ordered_greedily_and_completely():
    body = ", ".join(f"e{i}(X{i},X{i + 1})" for i in range(8))
    r = rule(f"p(X0,X8) :- {body}.")
    stats = [Stats(100 * (i + 1), (50, 50)) for i in range(8)]
    chosen = order(r, stats)
    assert sorted(chosen) == list(range(8)) and chosen[0] == 0
